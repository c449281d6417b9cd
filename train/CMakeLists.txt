# procspace::train links no LibTorch: Debian's libtorch_cpu.so needs libopencv_highgui -> Qt5, and no Qt5 may
# enter an executable (DESIGN.md). The torch code is the MODULE procspace_torch (libprocspace_torch.so beside
# the executables in bin/), which src/torch_plugin.cpp dlopens the first time training is used.
find_package(Torch REQUIRED)

procspace_add_library(train
  PUBLIC_DEPS procspace::features procspace::sampling
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# Figures (src/plot.cpp) are drawn with PLplot's cairo drivers (memcairo for PNG, svgcairo for SVG).
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
# Sheet labels (src/latent_sheet.cpp): OpenCV's anti-aliased text (core and imgproc only).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_link_libraries(procspace_train PRIVATE PkgConfig::PLPLOT opencv_core opencv_imgproc)

# The plugin compiles the torch-free sources it calls itself instead of linking procspace_train, so that
# procspace_train can depend on it (a module may not be in a link cycle) and every program that links
# procspace::train gets the plugin built.
add_library(procspace_torch MODULE
  ${CMAKE_CURRENT_SOURCE_DIR}/torch/autoencoder_torch.cpp ${CMAKE_CURRENT_SOURCE_DIR}/torch/plugin_entry.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/train_options.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/bundle.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/training_data.cpp)
target_include_directories(procspace_torch PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(procspace_torch PRIVATE ${TORCH_LIBRARIES} procspace::features fmt::fmt
                      nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
set_target_properties(procspace_torch PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# The sanitizer build (PROCSPACE_FUZZ, clang 14) has no plugin: clang 14 cannot compile LibTorch 1.13's headers
# in C++20, and scripts/sanitize leaves out the tests that train.
if(PROCSPACE_FUZZ)
  set_target_properties(procspace_torch PROPERTIES EXCLUDE_FROM_ALL ON)
else()
  add_dependencies(procspace_train procspace_torch)
endif()
target_compile_definitions(procspace_train PRIVATE
  PROCSPACE_TORCH_PLUGIN_BUILD_PATH="$<TARGET_FILE:procspace_torch>")

# A plugin with a wrong ABI version, for the loader's stale-plugin test (tests/train/torch_plugin_test.cpp).
if(PROCSPACE_BUILD_TESTS)
  add_library(procspace_torch_stale MODULE ${PROJECT_SOURCE_DIR}/tests/train/stale_torch_plugin.cpp)
  target_include_directories(procspace_torch_stale PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                           ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(procspace_torch_stale PRIVATE procspace::features)
  set_target_properties(procspace_torch_stale PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/train)
  add_dependencies(procspace_train procspace_torch_stale)
endif()
