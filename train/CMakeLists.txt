# LibTorch stays PRIVATE: no public header of train/ includes torch (the explorer decodes with Eigen).
find_package(Torch REQUIRED)
procspace_add_library(train
  PUBLIC_DEPS procspace::sampling
  PRIVATE_DEPS ${TORCH_LIBRARIES} fmt::fmt nlohmann_json::nlohmann_json)
