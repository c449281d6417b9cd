find_package(TinyGLTF REQUIRED)
procspace_add_library(models
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
