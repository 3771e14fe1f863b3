#!/usr/bin/env bash
# `make test`: the Release suites, then the ASan+UBSan suites, each tree built before its
# suites run (`make test-tsan` runs the ThreadSanitizer tree's: it left `make test` for the
# 20-minute budget, see the Makefile). The ASan tree compiles at nice 19
# while the suites before it run: the suites leave core time idle (the ones waiting on
# real-time clocks, the last tests alone), and nice 19 takes little more than that (the
# suites took 8-11 % longer for the compilers' share of the caches, and the builds got
# about a minute of CPU). A failed background build is reported when the suites beside it
# end. A background build's output goes to
# TREE/build.log, printed if it fails. Prints each phase's wall time at the end.
#   MAKE=make bash scripts/test.sh   (the Makefile's test target runs it)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
make_cmd="${MAKE:-make}"
asan_dir="${ASAN_BUILD_DIR:-build-asan}"
timings=()
background_pid=""

# Runs "$@" as the phase named $1 and records its wall time.
phase() {
  local name="$1" start=$SECONDS
  shift
  "$@"
  timings+=("$name $((SECONDS - start)) s")
}

# Starts `make TARGET` at nice 19 in the background, its output in LOG, in a session of its
# own (setsid) so that the trap below can stop its compilers with it: without job control
# (this script's), the background child leads no process group, so setsid does not fork and
# $! is the session's leader. A new session is a new
# scheduling group where the kernel groups by session (sched_autogroup_enabled): the groups
# then share the cores equally whatever their processes' nice, which took the Release suites
# from 187 s to 357 s and starved the real-time node test. So the session's group gets nice 19
# too (/proc/self/autogroup; ignored where there is none).
start_build() {
  local target="$1" log="$2"
  mkdir -p "$(dirname "$log")"
  setsid bash -c '{ echo 19 > /proc/self/autogroup; } 2> /dev/null; exec nice -n 19 "$@"' background-build \
    "$make_cmd" --no-print-directory "$target" > "$log" 2>&1 &
  background_pid=$!
}

# Waits for the background build; on failure prints its log and exits.
finish_build() {
  local target="$1" log="$2" status=0
  wait "$background_pid" || status=$?
  background_pid=""
  if [ "$status" -ne 0 ]; then
    echo "make test: $target failed (its log, $log):" >&2
    cat "$log" >&2
    exit "$status"
  fi
  tail -n 1 "$log"
}

# A failing phase must not leave a compiler running behind it.
trap '[ -n "$background_pid" ] && kill -- "-$background_pid" 2> /dev/null; true' EXIT

phase "Release build" "$make_cmd" --no-print-directory build-tests
start_build build-asan "$asan_dir/build.log"
phase "Release suites (ASan tree building beside them)" "$make_cmd" --no-print-directory ctest-release
phase "ASan build (the rest of it)" finish_build build-asan "$asan_dir/build.log"
phase "ASan suites" "$make_cmd" --no-print-directory ctest-asan
printf 'make test: %s\n' "${timings[@]}"
