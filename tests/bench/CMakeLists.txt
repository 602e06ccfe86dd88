# Google Benchmarks (speed is measured here; tests never assert on wall time).
# Built when tests/CMakeLists.txt adds this folder (add_subdirectory(bench)).
find_package(benchmark REQUIRED)

add_executable(sim_render_bench sim_render_bench.cpp)
target_link_libraries(sim_render_bench PRIVATE pinhole_sim benchmark::benchmark_main)
target_compile_definitions(sim_render_bench PRIVATE PINHOLE_SOURCE_DIR="${PINHOLE_SOURCE_DIR}")
