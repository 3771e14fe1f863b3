#!/usr/bin/env bash
# The libFuzzer harnesses of fuzz/ (issue 23): builds the tree build-fuzz (clang, -O1 -g,
# QUADTRACK_FUZZ=ON: every library with libFuzzer's coverage instrumentation, ASan and UBSan),
# then runs each harness for FUZZ_SECONDS on a copy of its seeds fuzz/corpus/NAME (the seeds
# in the repository are never written to) and prints, per harness, the inputs it ran, its
# final coverage (libFuzzer's cov: and ft: of its last stats line), its peak RSS and what it
# found. Exits non-zero when a harness found a crash, a leak, a timeout or ran out of memory:
# the input and the log are in build-fuzz/fuzz-out/NAME/ (reproduce with
# build-fuzz/fuzz/fuzz_NAME FILE). Its coverage over time, from the log every
# FUZZ_SAMPLE_SECONDS, is in build-fuzz/fuzz-out/NAME/coverage.tsv.
#
#   scripts/fuzz.sh [NAME...]     the named harnesses (default: every fuzz/corpus/NAME)
#
# Environment: FUZZ_SECONDS (60; `make fuzz-smoke` runs 10), FUZZ_JOBS (harnesses at once,
# default 1), FUZZ_SAMPLE_SECONDS (60), FUZZ_BUILD_DIR (build-fuzz), JOBS (compile jobs,
# default nproc), FUZZ_BUILD=0 (use the tree as it is), QUADTRACK_DATA_DIR (../shared/data:
# its EuRoC files, cut to their first 200 lines, join the work copies of the EuRoC seeds; they
# may not be copied into the repository).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
seconds="${FUZZ_SECONDS:-60}"
fuzz_jobs="${FUZZ_JOBS:-1}"
sample_seconds="${FUZZ_SAMPLE_SECONDS:-60}"
row_format='%-18s %12s %8s %7s %8s %8s %s\n'  # a harness's summary line, and the header's
build="${FUZZ_BUILD_DIR:-build-fuzz}"
jobs="${JOBS:-$(nproc)}"
data_dir="${QUADTRACK_DATA_DIR:-$root/../shared/data}"

# The longest input of each harness: 64 kB for the text formats and the MAVLink streams, 1 MB
# for PCD and MCAP.
declare -A max_len=(
  [scenario]=65536 [faults]=65536 [vio_config]=65536 [kalibr]=65536 [euroc_dataset]=65536
  [euroc_groundtruth]=65536 [tum]=65536 [pcd]=1048576 [mavlink_frames]=65536 [tlog]=65536
  [mcap]=1048576 [campaign_spec]=65536 [campaign_csv]=65536 [run_page]=65536
)

if [ $# -gt 0 ]; then
  names=("$@")
else
  names=()
  for dir in fuzz/corpus/*/; do names+=("$(basename "$dir")"); done
fi
for name in "${names[@]}"; do
  if [ -z "${max_len[$name]:-}" ]; then echo "fuzz: no harness '$name' (expected one of ${!max_len[*]})" >&2; exit 2; fi
done

if [ "${FUZZ_BUILD:-1}" != 0 ]; then
  if ! command -v clang++ > /dev/null; then echo "fuzz: clang++ not found: run scripts/install-deps.sh --fuzz" >&2; exit 2; fi
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" \
    -DQUADTRACK_FUZZ=ON -DQUADTRACK_BUILD_TESTS=OFF -DQUADTRACK_BUILD_BENCH=OFF -DQUADTRACK_BUILD_ORACLE=OFF > /dev/null
  cmake --build "$build" -j "$jobs" --target fuzzers
fi

# Seeds of ../shared/data for the work copy of harness $1's corpus $2 (EuRoC's own files, cut).
shared_seeds() {
  local name="$1" corpus="$2" file k
  [ -d "$data_dir" ] || return 0
  case "$name" in
    euroc_groundtruth)
      for file in "$data_dir"/euroc_*/mav0/state_groundtruth_estimate0/data.csv; do
        [ -f "$file" ] && head -n 200 "$file" > "$corpus/shared_$(basename "$(dirname "$(dirname "$(dirname "$file")")")").csv"
      done ;;
    euroc_dataset)  # the first byte picks the file: 0 cam0/sensor.yaml, 1 cam0/data.csv, 2 imu0/sensor.yaml, 3 imu0/data.csv
      k=0
      for file in "$data_dir"/euroc_*/mav0/cam0/sensor.yaml "$data_dir"/euroc_*/mav0/cam0/data.csv \
                  "$data_dir"/euroc_*/mav0/imu0/sensor.yaml "$data_dir"/euroc_*/mav0/imu0/data.csv; do
        [ -f "$file" ] || continue
        case "$file" in */cam0/sensor.yaml) printf '\x00' ;; */cam0/data.csv) printf '\x01' ;;
                        */imu0/sensor.yaml) printf '\x02' ;; *) printf '\x03' ;; esac > "$corpus/shared_$k"
        head -n 200 "$file" >> "$corpus/shared_$k"
        k=$((k + 1))
      done ;;
  esac
}

# The figures of the last stats line of libFuzzer's log $1 (executions, cov, ft, rss in MB),
# tab-separated; nothing before its first. A last line without its newline is one libFuzzer is
# still writing (it prints a stats line in pieces): left out.
last_stats() {
  local log="$1" partial=0 stats
  [ -z "$(tail -c 1 "$log")" ] || partial=1
  stats="$(head -n "-$partial" "$log" | tac | grep -m 1 -E '^#[0-9]+.*cov:' || true)"
  if [[ "$stats" =~ ^#([0-9]+)[^c]*cov:\ ([0-9]+)\ ft:\ ([0-9]+)\ .*rss:\ ([0-9]+)Mb ]]; then
    printf '%s\t%s\t%s\t%s\n' "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}" "${BASH_REMATCH[3]}" "${BASH_REMATCH[4]}"
  fi
}

# Appends, every $4 s while process $1 runs, the last stats of its log $2 to the table $3: how
# coverage grew, which the final line alone does not say.
sample_coverage() {
  local pid="$1" log="$2" table="$3" every="$4" begun=$SECONDS next="$4" stats
  printf 'seconds\texecutions\tcov\tft\trss_mb\n' > "$table"
  while kill -0 "$pid" 2> /dev/null; do
    sleep 1
    [ $((SECONDS - begun)) -ge "$next" ] || continue
    stats="$(last_stats "$log")"
    [ -n "$stats" ] && printf '%s\t%s\n' "$((SECONDS - begun))" "$stats" >> "$table"
    next=$((next + every))
  done
}

# Runs harness $1 and writes its summary line to its output folder's result file.
run_one() {
  local name="$1" work="$build/fuzz-work/$1" out="$build/fuzz-out/$1" status=0 scratch
  # The harness's scratch files (fuzz_support.hpp, under TMPDIR) in memory when /dev/shm is
  # there: ext4 flushes a file rewritten after a truncation on close, which made a harness
  # that reads a file 3 times slower on disk.
  scratch="$root/$work/tmp"
  if [ -d /dev/shm ] && [ -w /dev/shm ]; then scratch="/dev/shm/quadtrack-fuzz-$name-$$"; fi
  rm -rf "$work" "$out" "$scratch"
  mkdir -p "$work/corpus" "$scratch" "$out"
  cp fuzz/corpus/"$name"/* "$work/corpus/"
  shared_seeds "$name" "$work/corpus"
  local args=(-max_total_time="$seconds" -rss_limit_mb=2048 -max_len="${max_len[$name]}" -timeout=10
              -artifact_prefix="$out/" -print_final_stats=1)
  [ -f "fuzz/dictionaries/$name.dict" ] && args+=(-dict="fuzz/dictionaries/$name.dict")
  TMPDIR="$scratch" UBSAN_OPTIONS=print_stacktrace=1 \
    "$build/fuzz/fuzz_$name" "${args[@]}" "$work/corpus" > "$out/fuzz.log" 2>&1 &
  local harness=$!
  sample_coverage "$harness" "$out/fuzz.log" "$out/coverage.tsv" "$sample_seconds" &
  local sampler=$!
  wait "$harness" || status=$?
  wait "$sampler" || true
  rm -rf "$scratch"
  local execs cov ft rate rss findings
  IFS=$'\t' read -r execs cov ft _ <<< "$(last_stats "$out/fuzz.log")" || true
  execs="$(grep -oP 'stat::number_of_executed_units:\s*\K[0-9]+' "$out/fuzz.log" || echo "${execs:-?}")"
  rate="$(grep -oP 'stat::average_exec_per_sec:\s*\K[0-9]+' "$out/fuzz.log" || echo '?')"
  rss="$(grep -oP 'stat::peak_rss_mb:\s*\K[0-9]+' "$out/fuzz.log" || echo '?')"
  findings="$(find "$out" -maxdepth 1 \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)"
  if [ "$status" -ne 0 ] && [ "$findings" -eq 0 ]; then findings="exit $status"; fi
  printf "$row_format" "$name" "${execs:-?}" "$rate" "${cov:-?}" "${ft:-?}" "$rss" "$findings" > "$out/result"
}

start=$SECONDS
for name in "${names[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$fuzz_jobs" ]; do wait -n || true; done
  echo "fuzz: $name for ${seconds} s"
  run_one "$name" &
done
wait

printf "$row_format" harness executions exec/s cov ft rss_mb findings
failed=0
for name in "${names[@]}"; do
  cat "$build/fuzz-out/$name/result"
  if [ "$(awk '{print $7}' "$build/fuzz-out/$name/result")" != 0 ]; then
    failed=1
    echo "  -> $build/fuzz-out/$name/ (fuzz.log and the input)"
  fi
done
echo "fuzz: ${#names[@]} harnesses, ${seconds} s each, $((SECONDS - start)) s"
exit $failed
