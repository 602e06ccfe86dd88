# Worst-case accuracy sweeps: prints the table of docs/measurement.md.
# Labels: accuracy (on the test), slow and processing (directory labels: a
# list passed through gtest_discover_tests' PROPERTIES keeps only its first element).
set_property(DIRECTORY PROPERTY LABELS processing slow)
pinhole_add_test(processing_measure_accuracy_sweep_test
  SOURCES ../measure_accuracy_sweep_test.cpp
  LIBS pinhole_processing_test_support
  LABELS accuracy)
# The dividing-cubes tables of docs/measurement.md ("Dividing cubes").
pinhole_add_test(processing_dividing_cubes_study_test
  SOURCES ../dividing_cubes_study_test.cpp
  LIBS pinhole_processing_test_support
  LABELS accuracy)
# The PSF estimate against the phantoms' blur, and what it does to volume and
# area (docs/measurement.md, "PSF from the data").
pinhole_add_test(processing_psf_estimate_sweep_test
  SOURCES ../psf_estimate_sweep_test.cpp
  LIBS pinhole_processing_test_support
  LABELS accuracy)
# Not a test: per-case diagnosis of the photon-limited ellipsoid row
# (docs/measurement.md, Accuracy), run by hand.
add_executable(processing_measure_accuracy_diagnosis ../measure_accuracy_diagnosis.cpp)
target_link_libraries(processing_measure_accuracy_diagnosis PRIVATE pinhole_processing_test_support)
# Not a test: how much the blurred rim could tell about the contrast, on the
# same row (docs/measurement.md, Accuracy), run by hand.
add_executable(processing_measure_rim_information_diagnosis ../measure_rim_information_diagnosis.cpp)
target_link_libraries(processing_measure_rim_information_diagnosis PRIVATE pinhole_processing_test_support)
# Not a test: each correction of the step contrast on its own (noise-free
# curvature, noise share on large objects), run by hand.
add_executable(processing_measure_step_contrast_diagnosis ../measure_step_contrast_diagnosis.cpp)
target_link_libraries(processing_measure_step_contrast_diagnosis PRIVATE pinhole_processing_test_support)
# Not a test: does the photon-limited fields row's miss come from the one
# level a field shares? Each object in its field and cropped alone, run by hand.
add_executable(processing_measure_fields_diagnosis ../measure_fields_diagnosis.cpp)
target_link_libraries(processing_measure_fields_diagnosis PRIVATE pinhole_processing_test_support)
# The default pipeline beyond ellipsoids: tori, overlapping balls, small
# balls, fields, few photons, the PSF given and estimated (docs/measurement.md,
# "Beyond ellipsoids").
pinhole_add_test(processing_accuracy_families_sweep_test
  SOURCES ../accuracy_families_sweep_test.cpp
  LIBS pinhole_processing_test_support
  LABELS accuracy)
