# pinholed end to end: real daemon processes on ephemeral loopback ports, real HTTP clients.
pinhole_add_test(daemon_integration_tests
  SOURCES daemon_api_test.cpp daemon_bad_request_test.cpp daemon_security_test.cpp daemon_lifecycle_test.cpp
          daemon_load_test.cpp daemon_cli_test.cpp daemon_history_test.cpp
          daemon_series_test.cpp daemon_unix_socket_test.cpp daemon_hostile_client_test.cpp
          daemon_submission_test.cpp daemon_time_lapse_test.cpp
  LIBS pinhole_daemon pinhole_acquisition
  LABELS integration daemon)
add_dependencies(daemon_integration_tests pinholed pinhole)
target_include_directories(daemon_integration_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(daemon_integration_tests PRIVATE PINHOLED_BIN="$<TARGET_FILE:pinholed>"
  PINHOLE_BIN="$<TARGET_FILE:pinhole>")
