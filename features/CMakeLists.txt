# OpenCV: core, imgproc, imgcodecs only (DESIGN.md: other modules pull Qt5 into our binaries).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
procspace_add_library(features
  PUBLIC_DEPS procspace::models
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs PkgConfig::OSMESA)
