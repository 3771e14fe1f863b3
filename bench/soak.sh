#!/usr/bin/env bash
# The soak of issue 23: one long closed-loop run on the VIO (bench/soak/soak_open_room.yaml,
# an hour of a looping route by default), its process's resident memory and simulated time
# sampled every few seconds, then the figures: peak RSS after the first minute against the
# RSS at one minute, wall and CPU time per simulated second over each tenth of the run, and
# the VIO's drift per minute (the flown estimate against the truth, from timeseries.csv).
# The CPU time (user + system, from /proc/PID/stat) is the figure to read on a shared
# machine: the wall time also counts what other processes took of the cores.
#   bench/soak.sh [--duration S] [--out DIR] [--binary PATH] [-- extra run arguments]
# Writes DIR/soak_samples.csv (wall_s, sim_s, rss_kb, cpu_s) and DIR/soak_report.txt.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
duration=3600
out="runs/soak-$(date -u +%Y%m%d-%H%M%S)"
binary="$here/../build/bin/quadtrack"
interval=5
extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --duration) duration="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --binary) binary="$2"; shift 2 ;;
    --interval) interval="$2"; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "soak.sh: unknown argument '$1' (expected --duration S, --out DIR, --binary PATH, --interval S, -- run args)" >&2; exit 2 ;;
  esac
done
[[ -x "$binary" ]] || { echo "soak.sh: $binary is not an executable (make build first, or --binary)" >&2; exit 2; }
mkdir -p "$out"
samples="$out/soak_samples.csv"
echo "wall_s,sim_s,rss_kb,cpu_s" > "$samples"
ticks_per_s=$(getconf CLK_TCK)

# As `quadtrack run` flies by default: the figures, run.mcap (about 0.9 GB an hour) and every
# file of the run output.
"$binary" run "$here/soak/soak_open_room.yaml" --duration "$duration" --out "$out/run" "${extra[@]}" \
  > "$out/run.log" 2>&1 &
pid=$!
start=$(date +%s.%N)
# The simulated time comes from summary.json, which the run rewrites every 5 s of it.
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  sim=$(grep -o '"sim_time_s": [0-9.e+-]*' "$out/run/summary.json" 2>/dev/null | awk '{print $2}' || true)
  # Fields 14 and 15 of /proc/PID/stat: user and system time in clock ticks; counted after
  # the command name's closing parenthesis, which may hold spaces.
  cpu=$(sed 's/.*) //' "/proc/$pid/stat" 2>/dev/null | awk -v hz="$ticks_per_s" '{ printf "%.2f", ($12 + $13) / hz }' || true)
  now=$(date +%s.%N)
  [[ -n "$rss" && -n "$sim" && -n "$cpu" ]] && awk -v a="$now" -v b="$start" -v s="$sim" -v r="$rss" -v c="$cpu" 'BEGIN { printf "%.2f,%s,%s,%s\n", a - b, s, r, c }' >> "$samples"
  sleep "$interval"
done
wait "$pid" || { echo "soak.sh: the run failed; see $out/run.log" >&2; tail -3 "$out/run.log" >&2; exit 1; }

python3 - "$samples" "$out/run/timeseries.csv" "$out/run/summary.json" > "$out/soak_report.txt" <<'EOF'
import csv, json, math, os, sys

samples = [(float(r["wall_s"]), float(r["sim_s"]), int(r["rss_kb"]), float(r["cpu_s"]))
           for r in csv.DictReader(open(sys.argv[1]))]
summary = json.load(open(sys.argv[3]))
sim_end = summary["sim_time_s"]
print(f"simulated {sim_end:.0f} s in {summary['wall_time_s']:.0f} s of wall time (real-time factor {summary['real_time_factor']:.2f})")

after_minute = [s for s in samples if s[1] >= 60.0]
if after_minute:
    at_minute = after_minute[0][2]
    peak = max(s[2] for s in after_minute)
    last = after_minute[-1][2]
    print(f"RSS at 1 min {at_minute / 1024:.1f} MiB, peak after it {peak / 1024:.1f} MiB "
          f"({100.0 * (peak - at_minute) / at_minute:+.1f} %), at the end {last / 1024:.1f} MiB")

# Wall and CPU time per simulated second over each tenth of the run (between samples).
def per_tenth(column):
    tenths = []
    for k in range(10):
        lo, hi = k * sim_end / 10, (k + 1) * sim_end / 10
        inside = [s for s in samples if lo <= s[1] <= hi]
        if len(inside) >= 2 and inside[-1][1] > inside[0][1]:
            tenths.append((inside[-1][column] - inside[0][column]) / (inside[-1][1] - inside[0][1]))
    return tenths
for column, name in ((0, "wall"), (3, "CPU")):
    tenths = per_tenth(column)
    if tenths:
        print(f"{name} s per simulated s, each tenth of the run: " + " ".join(f"{t:.3f}" for t in tenths))
        print(f"  last tenth / first tenth: {tenths[-1] / tenths[0]:.3f}, "
              f"max / min: {max(tenths) / min(tenths):.3f}")

# The VIO's drift: the flown estimate against the truth, per minute.
rows = csv.DictReader(open(sys.argv[2]))
errors = {}
for r in rows:
    t = float(r["t"])
    minute = int(t // 60)
    e = math.dist((float(r["uav_x"]), float(r["uav_y"]), float(r["uav_z"])),
                  (float(r["est_x"]), float(r["est_y"]), float(r["est_z"])))
    errors[minute] = e  # the last step of each minute
minutes = sorted(errors)
if minutes:
    print("position error of the flown estimate at the end of each minute, m: " +
          " ".join(f"{errors[m]:.3f}" for m in minutes))
    span = max(1, minutes[-1])
    print(f"  drift per minute (end minus first minute, over {span} min): {(errors[minutes[-1]] - errors[minutes[0]]) / span:+.4f} m/min")
vio = summary.get("vio", {})
if vio:
    print(f"VIO: ATE {vio['ate_rmse']:.3f} m ({vio['ate_percent_of_path']:.2f} % of {vio['path_length']:.0f} m), "
          f"{vio['resets']} resets, final drift {vio['final_drift']:.3f} m")
print(f"tracking error mean {summary['tracking_error_xy']['mean']:.3f} m, collisions {summary['collisions']}, "
      f"non-finite setpoints {summary.get('nonfinite_setpoints', 0)}")
run_folder = os.path.dirname(sys.argv[3])
sizes = {}
for folder, _, files in os.walk(run_folder):
    for name in files:
        path = os.path.join(folder, name)
        sizes[os.path.relpath(path, run_folder)] = os.path.getsize(path)
print(f"run output {sum(sizes.values()) / 2**20:.1f} MiB: " +
      ", ".join(f"{name} {size / 2**20:.1f}" for name, size in sorted(sizes.items()) if size >= 2**20))
EOF
cat "$out/soak_report.txt"
