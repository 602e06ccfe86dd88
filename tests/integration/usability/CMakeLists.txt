# What a new user meets at the terminal, through the pinhole and pinholed binaries:
# warnings, progress, plans checked against the instrument, defaults, the daemon's
# clients, ImageJ, metadata and the messages themselves.
pinhole_add_test(cli_usability_tests
  SOURCES teaching_messages_cli_test.cpp instrument_validation_cli_test.cpp
          terminal_warnings_cli_test.cpp silent_defaults_cli_test.cpp progress_cli_test.cpp
          daemon_clients_cli_test.cpp imagej_export_cli_test.cpp ome_metadata_cli_test.cpp
          every_subcommand_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json pinhole_daemon util
  LABELS integration)
add_dependencies(cli_usability_tests pinhole pinholed)
target_include_directories(cli_usability_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support
  ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_compile_definitions(cli_usability_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>"
  PINHOLED_BIN="$<TARGET_FILE:pinholed>")

# Every example plan through validate, scan --dry-run, scan and pinholed (about a minute of scanning).
pinhole_add_test(example_plans_tests
  SOURCES example_plans_everywhere_test.cpp
  LIBS nlohmann_json::nlohmann_json pinhole_daemon yaml-cpp
  LABELS integration slow)
add_dependencies(example_plans_tests pinhole pinholed)
target_include_directories(example_plans_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support
  ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
target_compile_definitions(example_plans_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>"
  PINHOLED_BIN="$<TARGET_FILE:pinholed>")
