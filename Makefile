# The README's two commands: `make demo` and `make test`. Each installs what is
# missing (tools/install-deps.sh), configures, builds, then runs.

BUILD      ?= build
ASAN_BUILD ?= build-asan
JOBS       ?= $(shell nproc)
CMAKE_ARGS ?=

.PHONY: all deps build demo test test-asan bench clean

all: build

deps:
	@tools/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DPINHOLE_WERROR=ON $(CMAKE_ARGS)
	cmake --build $(BUILD) -j$(JOBS)

# A simulated dual-pass (2 x 70 slices) scan of the report's 15 um bead, measured
# live; prints volume and area next to the ground truth.
demo: build
	$(BUILD)/bin/pinhole scan config/scans/bead-dual-pass.yaml --out out/demo

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS) --timeout 900

# The same suite under AddressSanitizer + UndefinedBehaviorSanitizer.
test-asan: deps
	cmake -S . -B $(ASAN_BUILD) -DPINHOLE_WERROR=ON -DPINHOLE_SANITIZE=ON $(CMAKE_ARGS)
	cmake --build $(ASAN_BUILD) -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure -j$(JOBS) --timeout 1800

# Speed is claimed only from here: Release build, Google Benchmark and the peers
# (VTK, scikit-image) side by side in one run; docs/performance.md reads it.
# Builds only the benchmarks and what they need (their stacks are rendered once
# into $(BENCH_BUILD)/tests/bench/data), not the test suite.
BENCH_BUILD ?= build-bench
bench: deps
	cmake -S . -B $(BENCH_BUILD) -DCMAKE_BUILD_TYPE=Release -DPINHOLE_BENCHMARKS=ON $(CMAKE_ARGS)
	cmake --build $(BENCH_BUILD) -j$(JOBS) --target pinhole_benchmarks
	tests/bench/run_benchmarks.sh $(BENCH_BUILD)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(BENCH_BUILD) out
