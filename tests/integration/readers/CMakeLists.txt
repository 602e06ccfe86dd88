# Our stacks in the readers people use (tifffile, ImageJ), and their stacks in ours.
pinhole_add_test(readers_integration_tests
  SOURCES readers_integration_test.cpp
  LIBS pinhole_storage nlohmann_json::nlohmann_json
  LABELS integration readers)
target_include_directories(readers_integration_tests PRIVATE
  ${PINHOLE_SOURCE_DIR}/tests/support ${PINHOLE_SOURCE_DIR}/tests/unit/acquisition/storage)
target_compile_definitions(readers_integration_tests PRIVATE PINHOLE_READERS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# gtest_discover_tests (CMake 3.25) flattens a LABELS list into separate
# arguments, so only the first label survives; set the whole list once the
# discovered tests exist (this file is included after the discovery script).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readers_labels.cmake
  "if(readers_integration_tests_TESTS)\n"
  "  set_tests_properties(\${readers_integration_tests_TESTS} PROPERTIES LABELS \"integration;readers\")\n"
  "endif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/readers_labels.cmake)
