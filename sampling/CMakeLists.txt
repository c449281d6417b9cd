procspace_add_library(sampling
  PUBLIC_DEPS procspace::features
  PRIVATE_DEPS procspace::storage fmt::fmt nlohmann_json::nlohmann_json)
# KDE baseline (sampling/kde): nanoflann for nearest neighbours, the landmark store on procspace::storage.
find_package(nanoflann REQUIRED)
target_link_libraries(procspace_sampling PRIVATE nanoflann::nanoflann)
# The C-tree drawing (src/ctree_plot.cpp): OpenCV's anti-aliased lines and text (core and imgproc only).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_link_libraries(procspace_sampling PRIVATE opencv_core opencv_imgproc)
