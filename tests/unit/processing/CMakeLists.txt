# Unit tests of the measurer (processing/). Labels: unit, processing.
# The directory label reaches the gtest-discovered tests too (a list passed
# through gtest_discover_tests' PROPERTIES keeps only its first element).
set_property(DIRECTORY PROPERTY LABELS processing)
add_library(pinhole_processing_test_support STATIC support/phantom.cpp support/shapes.cpp
  support/family_cases.cpp)
target_include_directories(pinhole_processing_test_support PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR} ${PINHOLE_SOURCE_DIR}/processing)
target_link_libraries(pinhole_processing_test_support PUBLIC pinhole_processing)

foreach(component case_table slab_polygonizer slice_labels streaming_measurer estimate_iso
                  measure_settings measure_accuracy prefilter edge_curvature slice_smoother
                  surface_mesh iso_series slice_median_3d streaming_memory slice_mask
                  parallel_measure flat_map step_contrast object_level slice_store
                  buffer_reserve worker_pool binary_area binary_area_sweep dividing_cubes dividing_cubes_octree
                  dividing_cubes_accuracy psf_estimate correction_limits shapes
                  channel_corrections)
  pinhole_add_test(processing_${component}_test
    SOURCES ${component}_test.cpp
    LIBS pinhole_processing_test_support
    LABELS unit processing)
endforeach()

# The 8-bit classification's SSE2 baseline, on a machine whose AVX2 kernel
# the tests above use (PINHOLE_NO_AVX2: processing/measure/slice_mask.cpp).
add_test(NAME SliceMask.Sse2BaselineWithoutAvx2 COMMAND processing_slice_mask_test)
set_tests_properties(SliceMask.Sse2BaselineWithoutAvx2 PROPERTIES ENVIRONMENT PINHOLE_NO_AVX2=1
                     LABELS "unit;processing")

# Worst-case sweeps over seeded phantoms (labels accuracy, slow): accuracy/.
add_subdirectory(accuracy)

# The report's segmentation methods on OpenCV (processing/segmentation/).
foreach(component local_operator local_operator_accuracy ellipse_fit_sections ellipse_fit_spline
                  ellipse_fit_measurer)
  pinhole_add_test(processing_${component}_test
    SOURCES ${component}_test.cpp
    LIBS pinhole_processing_test_support pinhole_segmentation
    LABELS unit processing)
endforeach()
