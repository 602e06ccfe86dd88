# The V4L2 detector through its syscall seam against a device model.
set_property(DIRECTORY PROPERTY LABELS drivers)
pinhole_add_test(drivers_v4l2_tests
  SOURCES v4l2_detector_test.cpp
  LIBS pinhole_drivers
  LABELS unit drivers)
target_include_directories(drivers_v4l2_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)

# The same model as an LD_PRELOAD library, for black-box tests of real programs
# (the pinhole binary, v4l2-ctl). Never sanitized: it is loaded into programs
# that are not (v4l2-ctl), and ahead of the sanitizer runtime into those that are.
add_library(pinhole_fake_v4l2 MODULE fake_v4l2_preload.cpp)
target_include_directories(pinhole_fake_v4l2 PRIVATE ${CMAKE_SOURCE_DIR}/drivers/include)
target_link_libraries(pinhole_fake_v4l2 PRIVATE ${CMAKE_DL_LIBS} yaml-cpp)
target_compile_options(pinhole_fake_v4l2 PRIVATE -fno-sanitize=all)
target_link_options(pinhole_fake_v4l2 PRIVATE -fno-sanitize=all)
