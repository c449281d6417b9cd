find_package(benchmark REQUIRED)
# One benchmark program per bench/*_bench.cpp, linking every library.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${benches})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE procspace::models procspace::features procspace::sampling
                                        $<TARGET_NAME_IF_EXISTS:procspace::train> benchmark::benchmark fmt::fmt)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()

# The C-tree report tables (docs/BENCHMARKS.md, docs/RESULTS.md) recover the tests' random trees.
if(TARGET procspace_test_common)
  add_executable(ctree_report ctree_report.cpp)
  target_link_libraries(ctree_report PRIVATE procspace::features procspace::sampling procspace_test_common)
  set_target_properties(ctree_report PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()

# Study events logged per second, SQLite vs PostgreSQL (docs/BENCHMARKS.md); forks its writers.
if(TARGET procspace_study)
  add_executable(study_log_throughput study_log_throughput.cpp)
  target_link_libraries(study_log_throughput PRIVATE procspace::study procspace::storage CLI11::CLI11 fmt::fmt)
  set_target_properties(study_log_throughput PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
