# libFuzzer targets, one per parser (PROCSPACE_FUZZ, clang only; run with scripts/fuzz). Each fuzz_<name>.cpp
# is one executable bin/fuzz_<name>; its seeds are corpus/fuzz_<name>/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PROCSPACE_FUZZ needs clang (libFuzzer): CC=clang-14 CXX=clang++-14")
endif()

# The torch-free parsers: train's core library (bundle I/O, training data, options), and the study and session
# files compiled here: procspace_study links the rest of train and procspace_explorer Qt, which they do not need.
add_library(procspace_fuzz_loaders STATIC
  ${PROJECT_SOURCE_DIR}/study/src/study.cpp ${PROJECT_SOURCE_DIR}/study/src/study_db.cpp
  ${PROJECT_SOURCE_DIR}/explorer/src/session.cpp)
target_include_directories(procspace_fuzz_loaders PUBLIC
  ${PROJECT_SOURCE_DIR}/study/include ${PROJECT_SOURCE_DIR}/explorer/include)
target_link_libraries(procspace_fuzz_loaders PUBLIC procspace_train_core procspace::sampling procspace::storage
                      fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(procspace_fuzz_loaders PRIVATE
  PROCSPACE_BUNDLES_DIR="${PROJECT_SOURCE_DIR}/data/bundles")

file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${fuzz_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE procspace_fuzz_loaders)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()

# Writes the seeds that need the library to make (dataset, bundle, databases): make_seeds OUT_DIR.
add_executable(make_fuzz_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE procspace_fuzz_loaders)
set_target_properties(make_fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
