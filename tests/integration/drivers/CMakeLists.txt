# The pinhole binary on rigs with real drivers: an Aravis camera with the
# simulated stage and light path (Fake camera in process; GigE Vision fake camera
# in this test process's own network namespace).
set_property(DIRECTORY PROPERTY LABELS drivers)
pkg_check_modules(ARAVIS_IT REQUIRED IMPORTED_TARGET aravis-0.8)

pinhole_add_test(drivers_camera_scan_tests
  SOURCES camera_scan_test.cpp ${CMAKE_SOURCE_DIR}/tests/unit/drivers/aravis/fake_gv_camera.cpp
  LIBS PkgConfig::ARAVIS_IT nlohmann_json::nlohmann_json
  LABELS integration drivers)
add_dependencies(drivers_camera_scan_tests pinhole)
target_include_directories(drivers_camera_scan_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support
  ${CMAKE_SOURCE_DIR}/tests/unit/drivers/aravis)
target_compile_definitions(drivers_camera_scan_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>"
  DRIVERS_IT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# The APT stage through the pinhole binary: this process serves the FTDI + APT
# device model (libumockdev) to the child's libusb.
pkg_check_modules(UMOCKDEV_IT REQUIRED IMPORTED_TARGET umockdev-1.0)
set(usb_model_dir ${CMAKE_SOURCE_DIR}/tests/unit/drivers/usb)
pinhole_add_test(drivers_apt_cli_tests
  SOURCES apt_scan_test.cpp ${usb_model_dir}/ftdi_apt_model.cpp ${usb_model_dir}/umockdev_reexec.cpp
  LIBS PkgConfig::UMOCKDEV_IT nlohmann_json::nlohmann_json fmt::fmt
  LABELS integration drivers)
add_dependencies(drivers_apt_cli_tests pinhole)
target_include_directories(drivers_apt_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support ${usb_model_dir})
target_compile_definitions(drivers_apt_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>"
  DRIVERS_IT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# V4L2 black-box: the pinhole binary and v4l2-ctl against the device model that
# the preload shim (tests/unit/drivers/v4l2) serves as /dev/video0.
find_program(V4L2_CTL v4l2-ctl REQUIRED)
find_program(UMOCKDEV_RUN umockdev-run REQUIRED)
pinhole_add_test(drivers_v4l2_cli_tests
  SOURCES v4l2_shim_test.cpp
  LIBS pinhole_drivers nlohmann_json::nlohmann_json
  LABELS integration drivers)
add_dependencies(drivers_v4l2_cli_tests pinhole pinhole_fake_v4l2)
target_include_directories(drivers_v4l2_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support
  ${CMAKE_SOURCE_DIR}/tests/unit/drivers/v4l2)
target_compile_definitions(drivers_v4l2_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>"
  DRIVERS_IT_DIR="${CMAKE_CURRENT_SOURCE_DIR}" FAKE_V4L2_SHIM="$<TARGET_FILE:pinhole_fake_v4l2>")

# pinhole validate of profiles naming real hardware (no device is opened).
pinhole_add_test(drivers_validate_tests
  SOURCES validate_profiles_test.cpp
  LABELS integration drivers)
add_dependencies(drivers_validate_tests pinhole)
target_include_directories(drivers_validate_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(drivers_validate_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")
