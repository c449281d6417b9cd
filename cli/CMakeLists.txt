# procspace_cli: every command (cli/<area>_commands.cpp), linked by the thin `procspace` executable and the tests.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(procspace_cli STATIC ${sources})
add_library(procspace::cli ALIAS procspace_cli)
target_include_directories(procspace_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(procspace_cli PUBLIC procspace::models procspace::features procspace::sampling
                                           $<TARGET_NAME_IF_EXISTS:procspace::train>
                                           $<TARGET_NAME_IF_EXISTS:procspace::study> CLI11::CLI11 fmt::fmt
                                           nlohmann_json::nlohmann_json)
add_executable(procspace ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(procspace PRIVATE procspace::cli)
set_target_properties(procspace PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
