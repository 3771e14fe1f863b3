# quadtrack: `make demo` and `make test` work on a fresh Debian 12 machine (as root).
# Each target installs what is missing, configures and builds before it runs.

BUILD_DIR      ?= build
ASAN_BUILD_DIR ?= build-asan
TSAN_BUILD_DIR ?= build-tsan
FUZZ_BUILD_DIR ?= build-fuzz
JOBS           ?= $(shell nproc)
CMAKE_FLAGS    ?=
QUADTRACK      := $(BUILD_DIR)/bin/quadtrack
# ThreadSanitizer's suite (`make test-tsan`): common_tests, with the SerialWorker that runs the
# VIO (and the loop's other jobs) on its thread. The renderer's worker rows (sim_tests) take
# 81 s more: `make test-tsan TSAN_SUITES="sim_tests common_tests"` runs both. Neither is in
# `make test` any more (the budget); Renderer.SameInputsGiveIdenticalImagesForAnyThreadCount,
# in both of its trees, sees a race there only when it changes pixels.
TSAN_SUITES    ?= common_tests
empty          :=
space          := $(empty) $(empty)

.PHONY: all deps build build-tests build-asan build-tsan demo test check test-release test-asan test-tsan \
  ctest-release ctest-asan ctest-tsan bench fuzz fuzz-smoke clean

all: build

deps:
	@bash scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > /dev/null
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# The Release tree's suites and the program they run, without the benchmark programs
# (`make build` and `make bench` build those): what `make test` needs.
build-tests: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > /dev/null
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target quadtrack_tests

# Sanitizer builds: their own folders, optimised enough to keep the property tests quick. -O1
# and line tables only (-g1, enough for the sanitizers' stack traces): with -O2 -g this
# build took two thirds of `make test`'s 20-minute budget on 2 cores. No -DNDEBUG: the
# asserts of the code base fire here. Only what their suites run: no benchmarks, no Ipopt
# oracle, and for ThreadSanitizer only the suites that start threads.
SANITIZER_FLAGS := -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
  -DQUADTRACK_BUILD_BENCH=OFF -DQUADTRACK_BUILD_ORACLE=OFF

# What the sanitizer trees leave out (QUADTRACK_TEST_EXCLUDE: their ctest files never list
# it). ASan: five end-to-end flights of the command-line program (9-17 s each there, 74 s of
# the phase's CPU). What they run is under the sanitizers in process (TrackingLoop,
# VioInTheLoop, RunMcap, BagCli's other tests, the MAVLink link and offboard suites), the
# program's own code in CliTest.RunWrites and the other CLI tests; what they add, the
# flights' numbers through the program, the Release tree checks. And the VIO's own flight in
# the loop (15-20 s there): VioInTheLoop's five other tests run the same code (the VIO in the
# loop, its thread, latency, warm-up, loss) under ASan; what it adds is the flight's accuracy.
# Two more for the budget (issue 23's stop): the determinism of two faulted flights across
# --threads (11 s there; the flights' code runs under ASan in VioFaults and FaultsInTheLoop,
# and determinism is no memory property) and the fisheye VIO's flight (14 s; the equidistant
# model's code runs in PinholeCamera's and the renderer's suites there).
ASAN_EXCLUDED_TESTS := RunMcap.QuadtrackRunWritesRunMcapUnlessToldNotTo Fly.TracksThroughSitlAsWellAsInOneProcess \
  CliTest.VioFollowsARenderedFlightWithinHalfAPercentOfItsLength BagCli.ARunsBagHoldsItsSensorsAndEstimates \
  Sitl.EntersOffboardOnlyWithAStreamFliesTheSetpointAndHoldsWhenItStops VioInTheLoop.FliesTheOpenRoomOnItsOwnEstimate \
  CliTest.SameScenarioAndSeedGiveTheSameTimeSeriesWhateverTheThreads FisheyeVio.TracksAnEquidistantStereoPairAsWellAsARadtanOne
# TSan, when sim_tests is asked for: the renderer's two single-threaded pixel-identity
# properties (22 s each there, nothing for ThreadSanitizer to see; the other trees run them).
TSAN_EXCLUDED_TESTS := Renderer.TileShortcutsChangeNoPixel Renderer.CullingOutOfViewGeometryChangesNoPixel
cmake_list = "$(subst $(space),;,$(strip $(1)))"

# ctest's `cores` resource with JOBS slots: every test holds one but those waiting on real-time
# clocks (WAITING in tests/CMakeLists.txt), so ctest runs JOBS computing tests at once and the
# waiting ones beside them (-j twice JOBS) instead of holding a core idle.
write_ctest_resources = printf '{"version":{"major":1,"minor":0},"local":[{"cores":[{"id":"0","slots":%d}]}]}\n' \
  $(JOBS) > ctest_resources.json
ctest_parallel = --resource-spec-file ctest_resources.json -j $$(( 2 * $(JOBS) ))

build-asan: deps
	@cmake -S . -B $(ASAN_BUILD_DIR) $(SANITIZER_FLAGS) -DQUADTRACK_SANITIZE=address -DQUADTRACK_FUZZ_REPLAY=ON \
	  -DQUADTRACK_TEST_EXCLUDE=$(call cmake_list,$(ASAN_EXCLUDED_TESTS)) $(CMAKE_FLAGS) > /dev/null
	@cmake --build $(ASAN_BUILD_DIR) -j $(JOBS) --target quadtrack_tests

build-tsan: deps
	@cmake -S . -B $(TSAN_BUILD_DIR) $(SANITIZER_FLAGS) -DQUADTRACK_SANITIZE=thread \
	  -DQUADTRACK_TEST_SUITES=$(call cmake_list,$(TSAN_SUITES)) \
	  -DQUADTRACK_TEST_EXCLUDE=$(call cmake_list,$(TSAN_EXCLUDED_TESTS)) $(CMAKE_FLAGS) > /dev/null
	@cmake --build $(TSAN_BUILD_DIR) -j $(JOBS) --target $(addsuffix _ctests,$(TSAN_SUITES))

# The main job on the built-in scenario (paper_obstacles, the tag detector on rendered
# images): prints the summary; everything else is in runs/demo.
demo: build
	$(QUADTRACK) run --out runs/demo

# Everything CI runs: the Release suites, then the same under ASan+UBSan (scripts/test.sh:
# the ASan tree compiles at nice 19 beside the Release suites). The threaded suites under
# TSan (`make test-tsan`) left it for the 20-minute budget at issue 23's last stops (1173 s
# and 1224 s with them, of which TSan 22-24 s); run it when a change touches threads. The
# README's Test section gives the time of each phase.
test:
	@MAKE="$(MAKE)" ASAN_BUILD_DIR=$(ASAN_BUILD_DIR) bash scripts/test.sh

# The quick loop on a warm Release tree: every test but those labelled slow.
check: build
	cd $(BUILD_DIR) && $(write_ctest_resources) && ctest $(ctest_parallel) --output-on-failure -LE slow

# test-TREE builds the tree and runs its suites; ctest-TREE runs the suites of a built tree.
test-release: build-tests
	@$(MAKE) --no-print-directory ctest-release

ctest-release:
	cd $(BUILD_DIR) && $(write_ctest_resources) && ctest $(ctest_parallel) --output-on-failure

test-asan: build-asan
	@$(MAKE) --no-print-directory ctest-asan

ctest-asan:
	cd $(ASAN_BUILD_DIR) && $(write_ctest_resources) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest $(ctest_parallel) --output-on-failure

test-tsan: build-tsan
	@$(MAKE) --no-print-directory ctest-tsan

ctest-tsan:
	cd $(TSAN_BUILD_DIR) && $(write_ctest_resources) && TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
	  ctest $(ctest_parallel) --output-on-failure

bench: build
	@for b in $(BUILD_DIR)/bench/bench_*; do \
	  echo "== $$b"; $$b --benchmark_repetitions=9 --benchmark_report_aggregates_only=true \
	    --benchmark_min_time=0.2 || exit 1; \
	done

# libFuzzer (issue 23): the harnesses of fuzz/ in their own clang tree (FUZZ_BUILD_DIR), each
# run for FUZZ_SECONDS (default 60) on a copy of its seeds; fuzz-smoke runs each for 10 s.
# Findings go to FUZZ_BUILD_DIR/fuzz-out/NAME/ and fail the target (scripts/fuzz.sh).
fuzz:
	@bash scripts/install-deps.sh --fuzz
	@FUZZ_BUILD_DIR=$(FUZZ_BUILD_DIR) JOBS=$(JOBS) bash scripts/fuzz.sh

fuzz-smoke:
	@bash scripts/install-deps.sh --fuzz
	@FUZZ_BUILD_DIR=$(FUZZ_BUILD_DIR) JOBS=$(JOBS) FUZZ_SECONDS=10 bash scripts/fuzz.sh

clean:
	rm -rf $(BUILD_DIR) $(ASAN_BUILD_DIR) $(TSAN_BUILD_DIR) $(FUZZ_BUILD_DIR)
