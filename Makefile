# quadtrack: `make demo` and `make test` work on a fresh Debian 12 machine (as root).
# Each target installs what is missing, configures and builds before it runs.

BUILD_DIR      ?= build
ASAN_BUILD_DIR ?= build-asan
JOBS           ?= $(shell nproc)
CMAKE_FLAGS    ?=
QUADTRACK      := $(BUILD_DIR)/bin/quadtrack

.PHONY: all deps build build-asan demo test test-release test-asan bench clean

all: build

deps:
	@bash scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > /dev/null
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# Sanitizer build: its own folder, optimised enough to keep the property tests quick. -O1
# and line tables only (-g1, enough for the sanitizers' stack traces): with -O2 -g this
# build took two thirds of `make test`'s 20-minute budget on 2 cores.
build-asan: deps
	@cmake -S . -B $(ASAN_BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQUADTRACK_SANITIZE=ON \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DQUADTRACK_BUILD_BENCH=OFF $(CMAKE_FLAGS) > /dev/null
	@cmake --build $(ASAN_BUILD_DIR) -j $(JOBS)

# The main job on the built-in scenario (paper_obstacles, the tag detector on rendered
# images): prints the summary; everything else is in runs/demo.
demo: build
	$(QUADTRACK) run --out runs/demo

test: test-release test-asan

test-release: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

test-asan: build-asan
	cd $(ASAN_BUILD_DIR) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS)

bench: build
	@for b in $(BUILD_DIR)/bench/bench_*; do \
	  echo "== $$b"; $$b --benchmark_repetitions=9 --benchmark_report_aggregates_only=true \
	    --benchmark_min_time=0.2 || exit 1; \
	done

clean:
	rm -rf $(BUILD_DIR) $(ASAN_BUILD_DIR)
