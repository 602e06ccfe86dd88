# Google Benchmarks (speed is measured here; tests never assert on wall time).
# Built when tests/CMakeLists.txt adds this folder (add_subdirectory(bench)), by
# `make bench`, which builds the target pinhole_benchmarks and runs
# run_benchmarks.sh.
find_package(benchmark REQUIRED)

# The input stacks, rendered once by `pinhole simulate` and cached here. They
# depend on their plan files only, not on the pinhole binary, so rebuilding the
# code does not re-render them; delete this folder to render them anew.
set(PINHOLE_BENCH_DATA ${CMAKE_CURRENT_BINARY_DIR}/data)
set(bench_plans ${CMAKE_CURRENT_SOURCE_DIR}/plans)
set(bench_stacks)
function(pinhole_bench_stack name specimen plan)
  set(out ${PINHOLE_BENCH_DATA}/${name}.ome.tif)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PINHOLE_BENCH_DATA}
    COMMAND pinhole simulate ${specimen} --plan ${plan} --out ${out}
    DEPENDS ${specimen} ${plan} ${ARGN}
    COMMENT "Rendering the benchmark stack ${name} on the simulator (once)"
    VERBATIM)
  set(bench_stacks ${bench_stacks} ${out} PARENT_SCOPE)
endfunction()
set(bead ${PINHOLE_SOURCE_DIR}/config/specimens/bead.yaml)
pinhole_bench_stack(bead-140 ${bead} ${PINHOLE_SOURCE_DIR}/config/scans/bead-dual-pass.yaml)
pinhole_bench_stack(bead-70 ${bead} ${bench_plans}/bead-70.yaml)
pinhole_bench_stack(bead-1000 ${bead} ${bench_plans}/bead-1000.yaml)
pinhole_bench_stack(objects-2048 ${bench_plans}/objects-2048.yaml
                    ${bench_plans}/objects-2048-16bit.yaml ${bench_plans}/sim-2048.yaml)
add_custom_target(bench_data DEPENDS ${bench_stacks})

# Reading the cached stacks into memory, shared by the measurer benchmarks.
add_library(pinhole_bench_stack STATIC bench_stack.cpp)
target_link_libraries(pinhole_bench_stack PUBLIC pinhole_acquisition)
target_compile_definitions(pinhole_bench_stack PUBLIC PINHOLE_BENCH_DATA="${PINHOLE_BENCH_DATA}"
                                                      PINHOLE_SOURCE_DIR="${PINHOLE_SOURCE_DIR}")

add_executable(sim_render_bench sim_render_bench.cpp)
target_link_libraries(sim_render_bench PRIVATE pinhole_sim benchmark::benchmark_main)
target_compile_definitions(sim_render_bench PRIVATE PINHOLE_SOURCE_DIR="${PINHOLE_SOURCE_DIR}")

add_executable(measurer_throughput_bench measurer_throughput_bench.cpp)
add_executable(dividing_cubes_bench dividing_cubes_bench.cpp)
add_executable(slice_latency_bench slice_latency_bench.cpp)
# Its own global operator new/delete: only this binary counts allocations.
add_executable(measurer_memory_bench measurer_memory_bench.cpp counting_allocator.cpp)
add_executable(engine_overhead_bench engine_overhead_bench.cpp)
# A time-lapse's overhead and heap per point (its own counting operator new/delete).
add_executable(time_lapse_bench time_lapse_bench.cpp counting_allocator.cpp)
# The binary measurer on the bead's mask, against marching cubes on it.
add_executable(binary_measure_bench binary_measure_bench.cpp)
# Google Benchmark's main, after the heap policy pinhole and pinholed start with.
add_library(pinhole_bench_main STATIC bench_main.cpp)
target_link_libraries(pinhole_bench_main PUBLIC pinhole_processing benchmark::benchmark)
foreach(b measurer_throughput_bench dividing_cubes_bench slice_latency_bench measurer_memory_bench
          engine_overhead_bench time_lapse_bench binary_measure_bench)
  target_link_libraries(${b} PRIVATE pinhole_bench_stack pinhole_bench_main)
endforeach()

# pinhole's timer for compare_peers.py (plain main: one JSON line out).
add_executable(measure_timer measure_timer.cpp)
target_link_libraries(measure_timer PRIVATE pinhole_bench_stack)

# The report's segmentation methods on OpenCV: the local operators on the bead
# stack, pinhole's 3x3 median against cv::medianBlur, libpng's simplified API
# against cv::imencode for the daemon's preview PNG.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(local_operator_bench local_operator_bench.cpp)
target_link_libraries(local_operator_bench PRIVATE pinhole_segmentation opencv_core)
add_executable(median_3x3_bench median_3x3_bench.cpp)
target_link_libraries(median_3x3_bench PRIVATE opencv_core opencv_imgproc)
add_executable(frame_png_bench frame_png_bench.cpp)
find_package(PNG REQUIRED)  # the libpng baseline of frame_png_bench
target_link_libraries(frame_png_bench PRIVATE pinhole_daemon opencv_core opencv_imgcodecs PNG::PNG)
foreach(b local_operator_bench median_3x3_bench frame_png_bench)
  target_link_libraries(${b} PRIVATE pinhole_bench_stack pinhole_bench_main)
endforeach()

add_custom_target(pinhole_benchmarks DEPENDS bench_data)
add_dependencies(pinhole_benchmarks sim_render_bench measurer_throughput_bench dividing_cubes_bench
                 slice_latency_bench measurer_memory_bench engine_overhead_bench time_lapse_bench measure_timer
                 binary_measure_bench
                 local_operator_bench median_3x3_bench frame_png_bench)
# The Python module, for compare_python.py (docs/python.md).
if(TARGET pinhole_python_module)
  add_dependencies(pinhole_benchmarks pinhole_python_module pinhole)
endif()
