# Two libraries, because Debian's libtorch_cpu.so itself links libopencv_highgui (-> Qt5): anything that links
# LibTorch loads Qt5. The explorer (Qt6) links only procspace::train_bundle (Bundle I/O, torch-free decode,
# plots); procspace::train adds training (LibTorch, PRIVATE), evaluation and Dataset input.
find_package(Torch REQUIRED)
set(bundle_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/bundle.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/training_data.cpp
                   ${CMAKE_CURRENT_SOURCE_DIR}/src/plot.cpp)
add_library(procspace_train_bundle STATIC ${bundle_sources})
add_library(procspace::train_bundle ALIAS procspace_train_bundle)
target_include_directories(procspace_train_bundle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(procspace_train_bundle PUBLIC procspace::features PRIVATE fmt::fmt nlohmann_json::nlohmann_json)

procspace_add_library(train
  PUBLIC_DEPS procspace::train_bundle procspace::sampling
  PRIVATE_DEPS ${TORCH_LIBRARIES} fmt::fmt nlohmann_json::nlohmann_json)
get_target_property(train_sources procspace_train SOURCES)
list(REMOVE_ITEM train_sources ${bundle_sources})
set_property(TARGET procspace_train PROPERTY SOURCES ${train_sources})
