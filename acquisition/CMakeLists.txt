# pinhole_acquisition: plans, the engine, sinks, storage, and the executables.
add_library(pinhole_acquisition
  storage/placeholder.cpp
)
target_include_directories(pinhole_acquisition PUBLIC include)
target_link_libraries(pinhole_acquisition PUBLIC pinhole_processing pinhole_drivers pinhole_sim
  nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt TIFF::TIFF Threads::Threads)
