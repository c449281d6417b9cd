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
