cmake_minimum_required(VERSION 3.25)
project(ProcSpace VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static libraries are also linked into the LibTorch plugin
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(PROCSPACE_WERROR "Treat warnings as errors (CI)" OFF)
option(PROCSPACE_BUILD_TESTS "Build the tests" ON)
option(PROCSPACE_BUILD_BENCH "Build the benchmarks" ON)
option(PROCSPACE_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; ASan + UBSan everywhere)" OFF)

add_compile_options(-Wall -Wextra)
if(PROCSPACE_WERROR)
  add_compile_options(-Werror)
endif()

# Fuzz build (scripts/fuzz): every library is instrumented for libFuzzer, ASan and UBSan (UBSan aborts).
if(PROCSPACE_FUZZ)
  set(procspace_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all)
  add_compile_options(-fsanitize=fuzzer-no-link ${procspace_sanitizers} -fno-omit-frame-pointer)
  add_link_options(${procspace_sanitizers})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLiteCpp REQUIRED)  # storage/; found here so that every folder sees the imported target
find_package(PkgConfig REQUIRED)

# procspace_add_library(<folder> SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...): procspace_<folder>, alias procspace::<folder>.
# Sources are <folder>/src/*.cpp.
function(procspace_add_library folder)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(procspace_${folder} STATIC ${sources})
  add_library(procspace::${folder} ALIAS procspace_${folder})
  target_include_directories(procspace_${folder} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(procspace_${folder} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# Dependencies run one way: models <- features <- sampling <- train <- study <- explorer, cli; storage (SQLite)
# sits on models, under sampling and study.
foreach(folder models storage features sampling train study explorer cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()

if(PROCSPACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PROCSPACE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PROCSPACE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
