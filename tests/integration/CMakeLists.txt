# Black-box tests of the pinhole binary, with tifffile and ImageJ as the real readers.
pinhole_add_test(scan_cli_tests
  SOURCES scan_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration
  ONCE_PER_SUITE DemoScan)
add_dependencies(scan_cli_tests pinhole)
target_include_directories(scan_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(scan_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>"
  PINHOLE_READERS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/readers")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/readers/CMakeLists.txt)
  add_subdirectory(readers)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/daemon/CMakeLists.txt)
  add_subdirectory(daemon)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/live_view/CMakeLists.txt)
  add_subdirectory(live_view)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/reliability/CMakeLists.txt)
  add_subdirectory(reliability)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/time_lapse/CMakeLists.txt)
  add_subdirectory(time_lapse)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/usability/CMakeLists.txt)
  add_subdirectory(usability)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/drivers/CMakeLists.txt)
  add_subdirectory(drivers)
endif()

# Meshes and threshold series through the pinhole binary, VTK's readers as the real readers.
pinhole_add_test(mesh_cli_tests
  SOURCES mesh_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration
  ONCE_PER_SUITE MeshScan)
add_dependencies(mesh_cli_tests pinhole)
target_include_directories(mesh_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(mesh_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")

# The report's segmentation methods (local operators, ellipse fit) through the pinhole binary.
pinhole_add_test(segmentation_cli_tests
  SOURCES segmentation_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration
  ONCE_PER_SUITE LocalOperatorScan)
add_dependencies(segmentation_cli_tests pinhole)
target_include_directories(segmentation_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(segmentation_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")

# Binary masks through the pinhole binary (--method binary-crofton, binary-faces).
pinhole_add_test(binary_measure_cli_tests
  SOURCES binary_measure_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json TIFF::TIFF
  LABELS integration)
add_dependencies(binary_measure_cli_tests pinhole)
target_include_directories(binary_measure_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(binary_measure_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")

# `pinhole measure --method dividing-cubes` through the pinhole binary.
pinhole_add_test(dividing_cli_tests
  SOURCES dividing_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration
  ONCE_PER_SUITE DividingCli)
add_dependencies(dividing_cli_tests pinhole)
target_include_directories(dividing_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(dividing_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")

# `pinhole measure` of the stacks `pinhole scan` wrote: the scan's numbers from the stack alone;
# and the figures the docs quote from those scans (documented_figures.cpp).
pinhole_add_test(remeasure_cli_tests
  SOURCES remeasure_example_plans_test.cpp remeasure_settings_test.cpp documented_figures.cpp
  LIBS pinhole_acquisition nlohmann_json::nlohmann_json
  LABELS integration
  ONCE_PER_SUITE QuickScan)
add_dependencies(remeasure_cli_tests pinhole)
target_include_directories(remeasure_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(remeasure_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")

# `pinhole measure --blur-sigma-um estimate` and `pinhole psf` through the pinhole binary.
pinhole_add_test(psf_cli_tests
  SOURCES psf_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json TIFF::TIFF pinhole_processing_test_support
  LABELS integration)
add_dependencies(psf_cli_tests pinhole)
target_include_directories(psf_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(psf_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")

# The bleed-through calibration and the measure command's corrections through the pinhole binary.
pinhole_add_test(calibrate_cli_tests
  SOURCES calibrate_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration)
add_dependencies(calibrate_cli_tests pinhole)
target_include_directories(calibrate_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(calibrate_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")

# `pinhole reproduce --quick`: the 1998 report's findings checked from the CSVs it writes.
pinhole_add_test(reproduce_cli_tests
  SOURCES reproduce_cli_test.cpp
  LABELS integration
  ONCE_PER_SUITE ReproduceCli)
add_dependencies(reproduce_cli_tests pinhole)
target_include_directories(reproduce_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(reproduce_cli_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")
