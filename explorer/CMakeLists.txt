# The Qt6 explorer: a library of view models, workers and widgets, and a thin procspace-explorer executable.
find_package(Qt6 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets)
procspace_add_library(explorer
  PUBLIC_DEPS procspace::train procspace::sampling procspace::study Qt6::Core Qt6::Gui Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets
  PRIVATE_DEPS procspace::features fmt::fmt nlohmann_json::nlohmann_json)
# AUTOMOC finds Q_OBJECT in the public headers only when they are part of the target.
file(GLOB explorer_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/procspace/explorer/*.hpp)
target_sources(procspace_explorer PRIVATE ${explorer_headers})
set_target_properties(procspace_explorer PROPERTIES AUTOMOC ON)
target_compile_definitions(procspace_explorer PRIVATE
  PROCSPACE_DEFAULT_BUNDLE="${PROJECT_SOURCE_DIR}/data/bundles/containers")

add_executable(procspace-explorer main.cpp)
target_link_libraries(procspace-explorer PRIVATE procspace::explorer)
set_target_properties(procspace-explorer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
