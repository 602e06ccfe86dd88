#!/usr/bin/env bash
# Runs every benchmark of tests/bench and compare_peers.py, printing their
# tables; `make bench` calls it after building the target pinhole_benchmarks.
#   tests/bench/run_benchmarks.sh [BUILD_DIR]      (default build-bench)
# REPS=N sets Google Benchmark's repetitions (default 3; the 2048 stack: 1). Output is also kept in
# BUILD_DIR/bench-results/. The machine and its load are printed first and
# last: on a shared machine, rerun before quoting wall times.
set -euo pipefail

build=${1:-build-bench}
reps=${REPS:-3}
bench=$build/tests/bench
src=$(cd "$(dirname "$0")" && pwd)
results=$build/bench-results
mkdir -p "$results"

machine() {
  echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores online;" \
       "load average $(cut -d' ' -f1-3 /proc/loadavg); $(date -u '+%Y-%m-%d %H:%M UTC')"
}

run() {  # name, then the command
  local name=$1
  shift
  echo
  echo "== $name: $*"
  "$@" 2>&1 | tee "$results/$name.txt"
}

gb=(--benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true
    --benchmark_counters_tabular=true)

machine | tee "$results/machine.txt"
run sim_render "$bench/sim_render_bench" "${gb[@]}"
run measurer_throughput "$bench/measurer_throughput_bench" "${gb[@]}" --benchmark_filter=bead-140
run dividing_cubes "$bench/dividing_cubes_bench" "${gb[@]}"
# One repetition of each 2048 x 2048 x 100 run: each takes from seconds to minutes.
run measurer_throughput_2048 "$bench/measurer_throughput_bench" --benchmark_counters_tabular=true \
  --benchmark_filter=objects-2048
run slice_latency "$bench/slice_latency_bench" --benchmark_repetitions=1 --benchmark_counters_tabular=true
run measurer_memory "$bench/measurer_memory_bench" --benchmark_counters_tabular=true
run engine_overhead "$bench/engine_overhead_bench" "${gb[@]}"
run time_lapse "$bench/time_lapse_bench" --benchmark_counters_tabular=true
run binary_measure "$bench/binary_measure_bench" "${gb[@]}"
# The report's segmentation methods on OpenCV (docs/measurement.md, "Segmentation").
run local_operator "$bench/local_operator_bench" "${gb[@]}"
run median_3x3 "$bench/median_3x3_bench" "${gb[@]}"
run frame_png "$bench/frame_png_bench" "${gb[@]}"
# The report's bead and its ground truth (config/specimens/bead.yaml): with
# each slice copied by push(), then handed over shared, as the engine and
# `pinhole measure` do and as the peers read the array in place (the
# figure docs/performance.md quotes).
run compare_peers /usr/bin/python3 "$src/compare_peers.py" "$bench/data/bead-140.ome.tif" \
  --measure-timer "$bench/measure_timer" --truth 1767.15 706.86 --json "$results/compare_peers.json"
run compare_peers_shared /usr/bin/python3 "$src/compare_peers.py" "$bench/data/bead-140.ome.tif" \
  --measure-timer "$bench/measure_timer" --intake shared --truth 1767.15 706.86 \
  --json "$results/compare_peers_shared.json"
# The Python module against the C++ measurer, scikit-image and VTK in one
# interpreter (docs/python.md), when the build has the module.
if [ -d "$build/python/pinhole" ]; then
  run compare_python env PYTHONPATH="$build/python" /usr/bin/python3 "$src/compare_python.py" \
    "$bench/data/bead-140.ome.tif" --measure-timer "$bench/measure_timer" --cli "$build/bin/pinhole" \
    --json "$results/compare_python.json"
fi
echo
machine | tee -a "$results/machine.txt"
