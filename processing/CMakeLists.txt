# The marching-cubes case table's rules (measure/case_table.cpp), and its
# data made from them by a generator run at build time, so that nothing is
# built at start-up (it was 0.8 ms of a measurer's first call).
add_library(pinhole_case_rules OBJECT measure/case_table.cpp)
target_include_directories(pinhole_case_rules PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(pinhole_case_rules PRIVATE -ffp-contract=off)  # as the library's (below)
add_executable(pinhole_case_table_generator
  measure/case_table_generator.cpp $<TARGET_OBJECTS:pinhole_case_rules>)
target_include_directories(pinhole_case_table_generator PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set(PINHOLE_CASE_TABLE_DATA ${CMAKE_CURRENT_BINARY_DIR}/generated/case_table_data.cpp)
add_custom_command(OUTPUT ${PINHOLE_CASE_TABLE_DATA}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND pinhole_case_table_generator ${PINHOLE_CASE_TABLE_DATA}
  DEPENDS pinhole_case_table_generator
  COMMENT "Generating the marching-cubes case table"
  VERBATIM)

# pinhole_processing: slices in, measurements out. Depends on nothing of ours.
add_library(pinhole_processing
  $<TARGET_OBJECTS:pinhole_case_rules>
  ${PINHOLE_CASE_TABLE_DATA}
  binary/binary_measurer.cpp
  channels/bleach_normalisation.cpp
  channels/bleed_through_fit.cpp
  channels/channel_levels.cpp
  channels/spectral_unmixing.cpp
  binary/bit_slice.cpp
  binary/crofton_weights.cpp
  binary/mask_surface.cpp
  binary/spherical_voronoi.cpp
  dividing/cube_octree.cpp
  dividing/cube_pieces.cpp
  dividing/dividing_cubes_measurer.cpp
  dividing/dividing_cubes_settings.cpp
  dividing/object_results.cpp
  dividing/slab_sweep.cpp
  measure/iso_series.cpp
  measure/measure_settings.cpp
  measure/object_measurement.cpp
  measure/slice_labels.cpp
  measure/slice_mask.cpp
  measure/blur_correction.cpp
  measure/clip_offset.cpp
  measure/clipped_rims.cpp
  measure/correction_limits.cpp
  measure/level_resolution.cpp
  measure/live_smoothing.cpp
  measure/measurer_input_check.cpp
  measure/object_assembly.cpp
  measure/object_levels.cpp
  measure/measure_workers.cpp
  measure/parallel_scheduler.cpp
  measure/prefilter_3d.cpp
  measure/slab_measurement.cpp
  measure/slice_intake.cpp
  measure/slice_preparation.cpp
  measure/streaming_measurer.cpp
  runtime/worker_pool.cpp
  runtime/heap_policy.cpp
  runtime/spill_store.cpp
  mesh/mesh_files.cpp
  psf/curved_edge.cpp
  psf/edge_fit.cpp
  psf/edge_profiles.cpp
  psf/psf_estimate.cpp
  psf/smoothed_stack.cpp
  mesh/surface_mesh.cpp
  threshold/censored_step_fit.cpp
  threshold/estimate_iso.cpp
  threshold/neighbourhood_counts.cpp
  threshold/step_contrast.cpp
  filters/median_3x3.cpp
  filters/prefilter_names.cpp
  filters/slice_median_3d.cpp
  filters/slice_smoother.cpp
  tracking/min_cost_assignment.cpp
  tracking/object_tracker.cpp
)
add_library(pinhole::processing ALIAS pinhole_processing)
target_include_directories(pinhole_processing
  # Installed: the include directory (cmake/PinholeInstall.cmake).
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  # Internal headers (measure/...), for the unit tests of the stages.
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(pinhole_processing PUBLIC cxx_std_20)
target_link_libraries(pinhole_processing PRIVATE Threads::Threads)
# No fused multiply-add contraction: the measurer's bits must not depend on
# which vector width the CPU dispatch picks (filters/slice_smoother.cpp) or on
# the target's FMA.
target_compile_options(pinhole_processing PRIVATE -ffp-contract=off)
# Position-independent, so that shared objects (the Python module, a
# consumer's plugin) can link the static library; without semantic
# interposition the compiler inlines across the library's own functions as
# in a plain static build.
set_target_properties(pinhole_processing pinhole_case_rules PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(pinhole_processing PRIVATE -fno-semantic-interposition)
target_compile_options(pinhole_case_rules PRIVATE -fno-semantic-interposition)

# The report's segmentation methods, on OpenCV: segmentation/CMakeLists.txt.
add_subdirectory(segmentation)
