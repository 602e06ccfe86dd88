# Time-lapse scans through the pinhole binary: a small series, a killed one recovered
# (seconds); the whole shipped example against truth (label slow).
pinhole_add_test(time_lapse_cli_tests
  SOURCES time_lapse_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json fmt::fmt
  LABELS integration)
add_dependencies(time_lapse_cli_tests pinhole)
target_include_directories(time_lapse_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(time_lapse_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")

pinhole_add_test(time_lapse_example_tests
  SOURCES time_lapse_example_test.cpp
  LIBS nlohmann_json::nlohmann_json fmt::fmt
  LABELS integration slow)
add_dependencies(time_lapse_example_tests pinhole)
target_include_directories(time_lapse_example_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(time_lapse_example_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")
