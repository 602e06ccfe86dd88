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
