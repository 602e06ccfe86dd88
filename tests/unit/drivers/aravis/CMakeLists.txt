# The Aravis detector: against the in-process Fake camera, and against
# arv-fake-gv-camera-0.8 over GigE Vision in the test process's own network
# namespace (each ctest case is its own process, so its own namespace).
# The directory label reaches the gtest-discovered tests (a list through
# gtest_discover_tests' PROPERTIES keeps only its first element).
set_property(DIRECTORY PROPERTY LABELS drivers)
pkg_check_modules(ARAVIS_TEST REQUIRED IMPORTED_TARGET aravis-0.8)
find_program(ARV_FAKE_GV_CAMERA arv-fake-gv-camera-0.8 REQUIRED)

pinhole_add_test(drivers_aravis_fake_tests
  SOURCES aravis_fake_test.cpp
  LIBS pinhole_drivers PkgConfig::ARAVIS_TEST fmt::fmt
  LABELS unit drivers)
target_include_directories(drivers_aravis_fake_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)

pinhole_add_test(drivers_aravis_gv_tests
  SOURCES aravis_gv_test.cpp fake_gv_camera.cpp
  LIBS pinhole_drivers PkgConfig::ARAVIS_TEST fmt::fmt
  LABELS unit drivers)
