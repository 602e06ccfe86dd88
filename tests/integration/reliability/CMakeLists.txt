# Reliability of the binaries: kill -9 anywhere + recover, disk full, daemon under faults.
pinhole_add_test(reliability_integration_tests
  SOURCES kill_anywhere_test.cpp disk_space_test.cpp daemon_fault_test.cpp
  LIBS pinhole_daemon pinhole_acquisition
  LABELS integration reliability)
add_dependencies(reliability_integration_tests pinholed pinhole)
target_include_directories(reliability_integration_tests PRIVATE
  ${CMAKE_SOURCE_DIR}/tests/support ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_compile_definitions(reliability_integration_tests PRIVATE PINHOLED_BIN="$<TARGET_FILE:pinholed>"
  PINHOLE_BIN="$<TARGET_FILE:pinhole>")

# The long ones (label slow, about 20 s together, run alone): pinholed under 200
# followers, 20 pollers and 100 half-open connections; kills at the named
# moments of a scan's start and finish, and of pinholed anywhere.
pinhole_add_test(reliability_slow_tests SERIAL
  SOURCES daemon_followers_load_test.cpp kill_at_the_finish_test.cpp
  LIBS pinhole_daemon pinhole_acquisition
  LABELS integration reliability slow)
add_dependencies(reliability_slow_tests pinholed pinhole)
target_include_directories(reliability_slow_tests PRIVATE
  ${CMAKE_SOURCE_DIR}/tests/support ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_compile_definitions(reliability_slow_tests PRIVATE PINHOLED_BIN="$<TARGET_FILE:pinholed>"
  PINHOLE_BIN="$<TARGET_FILE:pinhole>")
