# procspace::train links no LibTorch: Debian's libtorch_cpu.so needs libopencv_highgui -> Qt5, and no Qt5 may
# enter an executable (DESIGN.md). The torch code is the MODULE procspace_torch (libprocspace_torch.so beside
# the executables in bin/), which src/torch_plugin.cpp dlopens the first time training is used.
find_package(Torch REQUIRED)

# The torch-free code both sides need (bundle I/O, inference, training data, options): one static library,
# position independent (CMAKE_POSITION_INDEPENDENT_CODE), linked by procspace_train and by the plugin.
file(GLOB core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp)
add_library(procspace_train_core STATIC ${core_sources})
target_include_directories(procspace_train_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(procspace_train_core PUBLIC procspace::features PRIVATE fmt::fmt nlohmann_json::nlohmann_json)

procspace_add_library(train
  PUBLIC_DEPS procspace_train_core procspace::features procspace::sampling
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# Figures (src/plot.cpp) are drawn with PLplot's cairo drivers (memcairo for PNG, svgcairo for SVG).
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
# Sheet labels (src/latent_sheet.cpp): OpenCV's anti-aliased text (core and imgproc only).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_link_libraries(procspace_train PRIVATE PkgConfig::PLPLOT opencv_core opencv_imgproc)

# A module may not be in a link cycle, so the plugin links the core, not procspace_train; every program that
# links procspace::train gets the plugin built.
add_library(procspace_torch MODULE ${CMAKE_CURRENT_SOURCE_DIR}/torch/autoencoder_torch.cpp
                                   ${CMAKE_CURRENT_SOURCE_DIR}/torch/plugin_entry.cpp)
target_include_directories(procspace_torch PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(procspace_torch PRIVATE ${TORCH_LIBRARIES} procspace_train_core fmt::fmt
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
