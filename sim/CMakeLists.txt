# pinhole_sim: the simulated confocal, a device family behind the driver interfaces.
add_library(pinhole_sim
  src/detector_model.cpp
  src/ellipsoid_blur.cpp
  src/faults.cpp
  src/optics.cpp
  src/plane_renderer.cpp
  src/quadrature.cpp
  src/register.cpp
  src/rng.cpp
  src/sim_clock.cpp
  src/sim_devices.cpp
  src/sim_world.cpp
  src/snapshot.cpp
  src/specimen.cpp
  src/time_course.cpp
  src/spectra.cpp
  src/stage_model.cpp
  src/truth.cpp
)
target_include_directories(pinhole_sim PUBLIC include)
target_link_libraries(pinhole_sim PUBLIC pinhole_drivers PRIVATE fmt::fmt)
