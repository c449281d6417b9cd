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
  if(sources AND TARGET procspace_${folder})
    add_executable(procspace_${folder}_tests ${sources})
    target_link_libraries(procspace_${folder}_tests PRIVATE procspace_test_common GTest::gtest_main
                          $<TARGET_NAME_IF_EXISTS:procspace::${folder}> fmt::fmt nlohmann_json::nlohmann_json)
    gtest_discover_tests(procspace_${folder}_tests DISCOVERY_TIMEOUT 60
                         WORKING_DIRECTORY ${PROJECT_BINARY_DIR} PROPERTIES LABELS ${folder})
  endif()
endforeach()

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
