# Worst-case accuracy sweeps: prints the table of docs/measurement.md.
# Labels: accuracy (on the test), slow and processing (directory labels: a
# list passed through gtest_discover_tests' PROPERTIES keeps only its first element).
set_property(DIRECTORY PROPERTY LABELS processing slow)
pinhole_add_test(processing_measure_accuracy_sweep_test
  SOURCES measure_accuracy_sweep_test.cpp
  LIBS pinhole_processing_test_support
  LABELS accuracy)
# The dividing-cubes tables of docs/measurement.md ("Dividing cubes").
pinhole_add_test(processing_dividing_cubes_study_test
  SOURCES dividing_cubes_study_test.cpp
  LIBS pinhole_processing_test_support
  LABELS accuracy)
# The PSF estimate against the phantoms' blur, and what it does to volume and
# area (docs/measurement.md, "PSF from the data").
pinhole_add_test(processing_psf_estimate_sweep_test
  SOURCES psf_estimate_sweep_test.cpp
  LIBS pinhole_processing_test_support
  LABELS accuracy)
# The default pipeline beyond ellipsoids: tori, overlapping balls, small
# balls, fields, few photons, the PSF given and estimated (docs/measurement.md,
# "Beyond ellipsoids").
pinhole_add_test(processing_accuracy_families_sweep_test
  SOURCES accuracy_families_sweep_test.cpp
  LIBS pinhole_processing_test_support
  LABELS accuracy)
# The default pipeline on objects whose interiors clip (docs/measurement.md,
# "Clipped objects").
pinhole_add_test(processing_clipped_accuracy_sweep_test
  SOURCES clipped_accuracy_sweep_test.cpp
  LIBS pinhole_processing_test_support
  LABELS accuracy)
