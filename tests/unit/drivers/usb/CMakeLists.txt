# The APT stage: pure codec tests, and the real libusb against an FTDI + APT
# device model on libumockdev (the binary re-executes itself under umockdev-wrapper).
# The directory label reaches the gtest-discovered tests (a list through
# gtest_discover_tests' PROPERTIES keeps only its first element).
set_property(DIRECTORY PROPERTY LABELS drivers)
pkg_check_modules(UMOCKDEV REQUIRED IMPORTED_TARGET umockdev-1.0)
find_program(UMOCKDEV_WRAPPER umockdev-wrapper REQUIRED)

pinhole_add_test(drivers_usb_codec_tests
  SOURCES apt_codec_test.cpp
  LIBS pinhole_drivers
  LABELS unit drivers)

pinhole_add_test(drivers_usb_stage_tests
  SOURCES apt_stage_test.cpp ftdi_apt_model.cpp umockdev_reexec.cpp
  LIBS pinhole_drivers PkgConfig::UMOCKDEV fmt::fmt
  LABELS unit drivers)
