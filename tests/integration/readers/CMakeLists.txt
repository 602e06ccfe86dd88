# Our stacks in the readers people use (tifffile, ImageJ), and their stacks in ours.
pinhole_add_test(readers_integration_tests
  SOURCES readers_integration_test.cpp
  LIBS pinhole_storage nlohmann_json::nlohmann_json
  LABELS integration readers)
target_include_directories(readers_integration_tests PRIVATE
  ${PINHOLE_SOURCE_DIR}/tests/support ${PINHOLE_SOURCE_DIR}/tests/unit/acquisition/storage)
target_compile_definitions(readers_integration_tests PRIVATE PINHOLE_READERS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
