pinhole_add_test(acquisition_unit_tests
  SOURCES scan_plan_test.cpp frame_bus_test.cpp engine_test.cpp config_kind_test.cpp
          scan_runner_test.cpp fault_matrix_test.cpp frame_averaging_test.cpp plan_keys_doc_test.cpp
          plan_bounds_test.cpp plan_teaching_messages_test.cpp instrument_check_test.cpp
  LIBS pinhole_acquisition
  LABELS unit acquisition)
target_include_directories(acquisition_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)

# Live numbers of whole simulated scans: provisional levels, final numbers to the bit.
pinhole_add_test(acquisition_live_tests
  SOURCES live_measurement_test.cpp
  LIBS pinhole_acquisition
  LABELS unit acquisition)
target_include_directories(acquisition_live_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)

# Plans (relative grids, lists of scans) and truth matching, parsed and run on the simulator.
pinhole_add_test(acquisition_plan_tests
  SOURCES plan_series_test.cpp relative_focus_test.cpp truth_matching_test.cpp scan_series_test.cpp
          compartment_scan_test.cpp chondron_plan_test.cpp dividing_plan_test.cpp
          chondron_corrections_plan_test.cpp time_lapse_plan_test.cpp
  LIBS pinhole_acquisition
  LABELS unit acquisition)
add_dependencies(acquisition_plan_tests pinhole)
target_include_directories(acquisition_plan_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_compile_definitions(acquisition_plan_tests PRIVATE PINHOLE_BIN="$<TARGET_FILE:pinhole>")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/storage/CMakeLists.txt)
  add_subdirectory(storage)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/daemon/CMakeLists.txt)
  add_subdirectory(daemon)
endif()

# What a report says of its settings: the record a stack keeps, and the PSF from optics.
pinhole_add_test(acquisition_report_tests
  SOURCES report/recorded_settings_test.cpp report/psf_from_optics_test.cpp report/channel_psf_test.cpp
  LIBS pinhole_acquisition
  LABELS unit acquisition)

# Chondron volumes with bleed-through and bleaching on, corrected and raw, against truth (about 40 s).
pinhole_add_test(acquisition_chondron_correction_accuracy_test
  SOURCES chondron_correction_accuracy_test.cpp
  LIBS pinhole_acquisition
  LABELS accuracy acquisition)
target_include_directories(acquisition_chondron_correction_accuracy_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
