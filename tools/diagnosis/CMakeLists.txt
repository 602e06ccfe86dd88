# Hand-run diagnosis programs of the measurer's accuracy (docs/measurement.md
# names each where it explains a figure). Not tests: they print per-case
# breakdowns. Built with the tests, whose phantoms they use, so that they
# keep compiling.
foreach(name measure_accuracy_diagnosis measure_rim_information_diagnosis
             measure_step_contrast_diagnosis measure_fields_diagnosis)
  add_executable(processing_${name} ${name}.cpp)
  target_link_libraries(processing_${name} PRIVATE pinhole_processing_test_support)
endforeach()
