# The README's two commands: `make demo` and `make test`. Each installs what is
# missing (tools/install-deps.sh), configures, builds, then runs.

BUILD      ?= build
ASAN_BUILD ?= build-asan
JOBS       ?= $(shell nproc)
CMAKE_ARGS ?=

.PHONY: all deps build demo test test-asan tsan-build test-tsan fuzz-build fuzz bench install deb clean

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
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS) --timeout 900 --output-junit ctest-junit.xml

# The same suite under AddressSanitizer + UndefinedBehaviorSanitizer, built with
# clang so that the same build holds the libFuzzer targets (make fuzz). The
# accuracy sweeps run their first cases only (PINHOLE_SWEEP_QUICK): every
# row's code path, while the bounds, which need every case, are checked by
# `make test`.
ASAN_CONFIGURE = CC=clang CXX=clang++ cmake -S . -B $(ASAN_BUILD) -DPINHOLE_WERROR=ON -DPINHOLE_SANITIZE=ON \
  -DPINHOLE_FUZZ=ON $(CMAKE_ARGS)
test-asan: deps
	$(ASAN_CONFIGURE)
	cmake --build $(ASAN_BUILD) -j$(JOBS)
	PINHOLE_SWEEP_QUICK=1 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tools/lsan-suppressions.txt:print_suppressions=0 \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure -j$(JOBS) --timeout 1800 --output-junit ctest-junit.xml

# The engine, frame bus, storage and daemon tests under ThreadSanitizer (the
# threaded parts: sink workers, the scan queue, HTTP handlers, event followers).
TSAN_BUILD ?= build-tsan
TSAN_TESTS ?= unit/acquisition/acquisition_unit_tests unit/acquisition/daemon/daemon_unit_tests \
  integration/daemon/daemon_integration_tests integration/reliability/reliability_integration_tests \
  unit/processing/processing_parallel_measure_test unit/processing/processing_worker_pool_test \
  unit/processing/processing_buffer_reserve_test
tsan-build: deps
	cmake -S . -B $(TSAN_BUILD) -DPINHOLE_WERROR=ON -DPINHOLE_TSAN=ON $(CMAKE_ARGS)
	cmake --build $(TSAN_BUILD) -j$(JOBS) --target $(notdir $(TSAN_TESTS)) pinhole pinholed
# The binaries themselves, not a ctest label selection: the labels also select
# tests of binaries this build does not make.
test-tsan: tsan-build
	set -e; for t in $(TSAN_TESTS); do \
	  (cd $(TSAN_BUILD)/tests/$$(dirname $$t) && \
	   TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" ./$$(basename $$t) --gtest_filter='-*Aravis*:*V4l2*:*Apt*'); \
	done

# libFuzzer (clang, ASan + UBSan): every target for FUZZ_SECONDS from its seed
# corpus (tests/fuzz/corpus/NAME) and regression inputs (tests/fuzz/regressions/NAME).
# The targets are built in the sanitizer build (after make test-asan, nothing is
# left to build). New inputs collect in $(ASAN_BUILD)/corpus/NAME, crashes in
# $(ASAN_BUILD)/crashes/.
FUZZ_BUILD   = $(ASAN_BUILD)
FUZZ_SECONDS ?= 60
FUZZERS      ?= fuzz_plan_yaml fuzz_hardware_yaml fuzz_stack_reader fuzz_api_request fuzz_apt_reply fuzz_measurer
fuzz-build: deps
	$(ASAN_CONFIGURE)
	cmake --build $(FUZZ_BUILD) -j$(JOBS) --target fuzzers
fuzz: fuzz-build
	@set -e; mkdir -p $(FUZZ_BUILD)/crashes; for f in $(FUZZERS); do \
	  mkdir -p $(FUZZ_BUILD)/corpus/$$f; \
	  regress=""; if [ -d tests/fuzz/regressions/$$f ]; then regress=tests/fuzz/regressions/$$f; fi; \
	  echo "== $$f for $(FUZZ_SECONDS) s"; \
	  $(FUZZ_BUILD)/tests/fuzz/$$f -max_total_time=$(FUZZ_SECONDS) -timeout=20 -rss_limit_mb=2048 \
	    -print_final_stats=1 -artifact_prefix=$(FUZZ_BUILD)/crashes/$$f- \
	    $(FUZZ_BUILD)/corpus/$$f tests/fuzz/corpus/$$f $$regress; \
	done

# Speed is claimed only from here: Release build, Google Benchmark and the peers
# (VTK, scikit-image) side by side in one run; docs/performance.md reads it.
# Builds only the benchmarks and what they need (their stacks are rendered once
# into $(BENCH_BUILD)/tests/bench/data), not the test suite.
BENCH_BUILD ?= build-bench
bench: deps
	cmake -S . -B $(BENCH_BUILD) -DCMAKE_BUILD_TYPE=Release -DPINHOLE_BENCHMARKS=ON $(CMAKE_ARGS)
	cmake --build $(BENCH_BUILD) -j$(JOBS) --target pinhole_benchmarks
	tests/bench/run_benchmarks.sh $(BENCH_BUILD)

# Installs under PREFIX (docs/install.md); DESTDIR=DIR stages it there instead.
# The prefix is configured, not only given to the install step: the systemd
# unit and the daemon's profile name the installed paths.
PREFIX ?= /usr/local
install: deps
	cmake -S . -B $(BUILD) -DPINHOLE_WERROR=ON -DCMAKE_INSTALL_PREFIX=$(PREFIX) $(CMAKE_ARGS)
	cmake --build $(BUILD) -j$(JOBS)
	cmake --install $(BUILD)

# The Debian package of a Release build for /usr: $(DEB_BUILD)/pinhole_VERSION_ARCH.deb.
DEB_BUILD ?= build-deb
deb: deps
	cmake -S . -B $(DEB_BUILD) -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr -DBUILD_TESTING=OFF \
	  -DPINHOLE_WERROR=ON $(CMAKE_ARGS)
	cmake --build $(DEB_BUILD) -j$(JOBS)
	cd $(DEB_BUILD) && cpack -G DEB

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(BENCH_BUILD) $(TSAN_BUILD) $(DEB_BUILD) out
