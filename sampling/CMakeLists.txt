procspace_add_library(sampling
  PUBLIC_DEPS procspace::features
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
# KDE baseline (sampling/kde): nanoflann for nearest neighbours, SQLite for the landmark store.
find_package(nanoflann REQUIRED)
find_package(SQLite3 REQUIRED)
target_link_libraries(procspace_sampling PRIVATE nanoflann::nanoflann SQLite::SQLite3)
