# The V4L2 detector through its syscall seam against a device model.
set_property(DIRECTORY PROPERTY LABELS drivers)
pinhole_add_test(drivers_v4l2_tests
  SOURCES v4l2_detector_test.cpp
  LIBS pinhole_drivers
  LABELS unit drivers)
