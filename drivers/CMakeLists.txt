# pinhole_drivers: the hardware interfaces, the driver registry, and the real drivers.
add_library(pinhole_drivers
  src/camera_detector.cpp
  src/clock.cpp
  src/config_node.cpp
  src/device_error.cpp
  src/dye.cpp
  src/frame.cpp
  src/registry.cpp
  src/utf8_text.cpp
  src/value_printing.cpp
)
target_include_directories(pinhole_drivers PUBLIC include)
target_link_libraries(pinhole_drivers PUBLIC yaml-cpp fmt::fmt)
# Position-independent: the stack reader links it into the Python module (python/).
set_target_properties(pinhole_drivers PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Real drivers; tools/install-deps.sh installs what they need.
add_subdirectory(usb)
add_subdirectory(aravis)
add_subdirectory(v4l2)
