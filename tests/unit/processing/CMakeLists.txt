# Unit tests of the measurer (processing/), one folder per folder of
# processing/. Labels: unit, processing. The directory label reaches the
# gtest-discovered tests too (a list passed through gtest_discover_tests'
# PROPERTIES keeps only its first element).
set_property(DIRECTORY PROPERTY LABELS processing)
add_library(pinhole_processing_test_support STATIC support/phantom.cpp support/shapes.cpp
  support/family_cases.cpp)
target_include_directories(pinhole_processing_test_support PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR} ${PINHOLE_SOURCE_DIR}/processing)
target_link_libraries(pinhole_processing_test_support PUBLIC pinhole_processing)

# folder/name: the test processing_<name>_test from folder/<name>_test.cpp.
foreach(test measure/case_table measure/slab_polygonizer measure/slice_labels
             measure/streaming_measurer measure/measure_settings measure/measure_accuracy
             measure/edge_curvature measure/iso_series measure/streaming_memory measure/slice_mask
             measure/parallel_measure measure/object_level measure/correction_limits
             threshold/estimate_iso threshold/step_contrast threshold/censored_step_fit
             measure/clip_offset measure/clipped_rims
             filters/prefilter filters/slice_smoother filters/slice_median_3d
             mesh/surface_mesh
             runtime/flat_map runtime/slice_store runtime/buffer_reserve runtime/worker_pool
             binary/binary_area binary/binary_area_sweep
             dividing/dividing_cubes dividing/dividing_cubes_octree dividing/dividing_cubes_accuracy
             psf/psf_estimate
             channels/channel_corrections
             tracking/min_cost_assignment tracking/object_tracker
             support/shapes)
  get_filename_component(name ${test} NAME)
  pinhole_add_test(processing_${name}_test
    SOURCES ${test}_test.cpp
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
foreach(name local_operator local_operator_accuracy ellipse_fit_sections ellipse_fit_spline
             ellipse_fit_measurer)
  pinhole_add_test(processing_${name}_test
    SOURCES segmentation/${name}_test.cpp
    LIBS pinhole_processing_test_support pinhole_segmentation
    LABELS unit processing)
endforeach()
