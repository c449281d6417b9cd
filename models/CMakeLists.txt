find_package(TinyGLTF REQUIRED)
procspace_add_library(models
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json  # json_read.hpp
  PRIVATE_DEPS fmt::fmt)
# tinygltf is used header-only (TINYGLTF_IMPLEMENTATION in src/mesh_io.cpp): its headers, not its shared library.
target_include_directories(procspace_models SYSTEM PRIVATE
                           $<TARGET_PROPERTY:TinyGLTF::TinyGLTF,INTERFACE_INCLUDE_DIRECTORIES>)
