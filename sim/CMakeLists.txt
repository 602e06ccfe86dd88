# pinhole_sim: the simulated confocal, a device family behind the driver interfaces.
add_library(pinhole_sim
  src/placeholder.cpp
)
target_include_directories(pinhole_sim PUBLIC include)
target_link_libraries(pinhole_sim PUBLIC pinhole_drivers)
