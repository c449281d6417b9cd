find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB common_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp)
add_library(procspace_test_common STATIC ${common_sources})
target_include_directories(procspace_test_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(procspace_test_common PUBLIC procspace::models GTest::gtest fmt::fmt)
target_compile_definitions(procspace_test_common PUBLIC
  PROCSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PROCSPACE_BINARY_DIR="${PROJECT_BINARY_DIR}")

# One test binary per library folder: tests/<folder>/*_test.cpp -> procspace_<folder>_tests.
foreach(folder models storage features sampling train study explorer cli)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  list(FILTER sources EXCLUDE REGEX "/features/qt_coexistence_test\\.cpp$")  # built alone below, with Qt6
  list(FILTER sources EXCLUDE REGEX "_pg_test\\.cpp$")  # against a PostgreSQL server, built below
  list(FILTER sources EXCLUDE REGEX "/cli/slurm_pipeline_test\\.cpp$")  # built alone below, on a Slurm cluster
  if(sources AND TARGET procspace_${folder})
    add_executable(procspace_${folder}_tests ${sources})
    target_link_libraries(procspace_${folder}_tests PRIVATE procspace_test_common GTest::gtest_main
                          $<TARGET_NAME_IF_EXISTS:procspace::${folder}> fmt::fmt nlohmann_json::nlohmann_json)
    gtest_discover_tests(procspace_${folder}_tests DISCOVERY_TIMEOUT 60
                         WORKING_DIRECTORY ${PROJECT_BINARY_DIR} PROPERTIES LABELS ${folder})
  endif()
endforeach()

# Against a real PostgreSQL 15 server: the fixture `postgres` starts a throw-away cluster
# (tests/support/pg_cluster) before them and stops it after; they run one at a time (one test restarts it).
file(GLOB pg_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*_pg_test.cpp)
if(pg_sources AND TARGET procspace_study)
  set(pg_state ${PROJECT_BINARY_DIR}/test_out/postgres)
  set(pg_cluster ${CMAKE_CURRENT_SOURCE_DIR}/support/pg_cluster)
  add_executable(procspace_postgres_tests ${pg_sources})
  target_include_directories(procspace_postgres_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support
                                                             ${CMAKE_CURRENT_SOURCE_DIR}/study)
  target_compile_definitions(procspace_postgres_tests PRIVATE PROCSPACE_PG_STATE="${pg_state}"
                                                              PROCSPACE_PG_CLUSTER="${pg_cluster}")
  target_link_libraries(procspace_postgres_tests PRIVATE procspace_test_common GTest::gtest_main
                        procspace::study procspace::sampling procspace::storage fmt::fmt nlohmann_json::nlohmann_json)
  add_test(NAME postgres.start COMMAND ${pg_cluster} start ${pg_state})
  add_test(NAME postgres.stop COMMAND ${pg_cluster} stop ${pg_state})
  set_tests_properties(postgres.start PROPERTIES FIXTURES_SETUP postgres LABELS postgres)
  set_tests_properties(postgres.stop PROPERTIES FIXTURES_CLEANUP postgres LABELS postgres)
  gtest_discover_tests(procspace_postgres_tests DISCOVERY_TIMEOUT 60 WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
                       PROPERTIES LABELS postgres FIXTURES_REQUIRED postgres RESOURCE_LOCK postgres)
  if(TARGET procspace)
    add_dependencies(procspace_postgres_tests procspace)  # the CLI test runs it
  endif()
endif()

# The renderer beside Qt6 Gui/OpenGL, which load glvnd's libOpenGL/libGL (DESIGN.md, last section).
find_package(Qt6 QUIET COMPONENTS Gui OpenGL)
if(TARGET procspace_features AND Qt6Gui_FOUND AND Qt6OpenGL_FOUND)
  add_executable(procspace_features_qt_tests ${CMAKE_CURRENT_SOURCE_DIR}/features/qt_coexistence_test.cpp)
  target_link_libraries(procspace_features_qt_tests PRIVATE Qt6::Gui Qt6::OpenGL procspace::features
                        procspace_test_common GTest::gtest_main ${CMAKE_DL_LIBS})
  gtest_discover_tests(procspace_features_qt_tests DISCOVERY_TIMEOUT 60
                       WORKING_DIRECTORY ${PROJECT_BINARY_DIR} PROPERTIES LABELS features)
endif()

# The explorer's screenshot test runs the real procspace-explorer binary.
if(TARGET procspace_explorer_tests AND TARGET procspace-explorer)
  add_dependencies(procspace_explorer_tests procspace-explorer)
endif()

# A plugin with a wrong ABI version, for the loader's stale-plugin test (train/torch_plugin_test.cpp).
if(TARGET procspace_train_tests)
  add_library(procspace_torch_stale MODULE ${CMAKE_CURRENT_SOURCE_DIR}/train/stale_torch_plugin.cpp)
  target_include_directories(procspace_torch_stale PRIVATE ${PROJECT_SOURCE_DIR}/train/src)
  target_link_libraries(procspace_torch_stale PRIVATE procspace_train_core)
  set_target_properties(procspace_torch_stale PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/train)
  add_dependencies(procspace_train_tests procspace_torch_stale)
endif()

# The CLI tests run the real procspace binary.
if(TARGET procspace_cli_tests AND TARGET procspace)
  add_dependencies(procspace_cli_tests procspace)
endif()

# The Slurm executor's test runs on a single-node cluster that a fixture starts and stops (scripts/local-slurm).
if(TARGET procspace)
  add_executable(procspace_slurm_tests ${CMAKE_CURRENT_SOURCE_DIR}/cli/slurm_pipeline_test.cpp)
  target_link_libraries(procspace_slurm_tests PRIVATE procspace_test_common GTest::gtest_main)
  add_dependencies(procspace_slurm_tests procspace)
  set(slurm_cluster ${PROJECT_BINARY_DIR}/slurm-cluster)
  add_test(NAME SlurmCluster.Start COMMAND ${PROJECT_SOURCE_DIR}/scripts/local-slurm start ${slurm_cluster})
  add_test(NAME SlurmCluster.Stop COMMAND ${PROJECT_SOURCE_DIR}/scripts/local-slurm stop ${slurm_cluster})
  add_test(NAME SlurmPipeline COMMAND procspace_slurm_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(SlurmCluster.Start PROPERTIES FIXTURES_SETUP slurm LABELS cli TIMEOUT 120)
  set_tests_properties(SlurmCluster.Stop PROPERTIES FIXTURES_CLEANUP slurm LABELS cli)
  set_tests_properties(SlurmPipeline PROPERTIES FIXTURES_REQUIRED slurm LABELS cli TIMEOUT 600
                       ENVIRONMENT SLURM_CONF=${slurm_cluster}/slurm.conf)
endif()
