find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB common_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp)
add_library(procspace_test_common STATIC ${common_sources})
target_include_directories(procspace_test_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(procspace_test_common PUBLIC procspace::models GTest::gtest fmt::fmt)
target_compile_definitions(procspace_test_common PUBLIC
  PROCSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PROCSPACE_BINARY_DIR="${PROJECT_BINARY_DIR}")

# One test binary per library folder: tests/<folder>/*_test.cpp -> procspace_<folder>_tests.
foreach(folder models features sampling train explorer cli)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  if(sources AND (TARGET procspace_${folder} OR folder STREQUAL "cli"))
    add_executable(procspace_${folder}_tests ${sources})
    target_link_libraries(procspace_${folder}_tests PRIVATE procspace_test_common GTest::gtest_main
                          $<TARGET_NAME_IF_EXISTS:procspace::${folder}> fmt::fmt nlohmann_json::nlohmann_json)
    gtest_discover_tests(procspace_${folder}_tests DISCOVERY_TIMEOUT 60
                         WORKING_DIRECTORY ${PROJECT_BINARY_DIR} PROPERTIES LABELS ${folder})
  endif()
endforeach()
