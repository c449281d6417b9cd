procspace_add_library(sampling
  PUBLIC_DEPS procspace::features
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
