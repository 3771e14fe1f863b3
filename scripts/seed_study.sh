#!/usr/bin/env bash
# Runs `quadtrack run` on one scenario over seeds 1..N and prints one line per seed and the
# medians: the acceptance studies of issue 6 (collisions, limits, tracking error over
# seeds), and with the VIO in the loop (the default odometry) its ATE in % of the path, its
# resets and its drift at the end. Long: a full-system run takes longer than its simulated time.
#
#   scripts/seed_study.sh SCENARIO [N=20] [OUT=runs/study-SCENARIO] [extra quadtrack run flags...]
set -euo pipefail
scenario=${1:?usage: scripts/seed_study.sh SCENARIO [N] [OUT] [flags...]}
count=${2:-20}
out=${3:-runs/study-${scenario}}
shift $(( $# < 3 ? $# : 3 ))
quadtrack=${QUADTRACK:-build/bin/quadtrack}
mkdir -p "$out"
for seed in $(seq 1 "$count"); do
  "$quadtrack" run "$scenario" --seed "$seed" --out "$out/seed$seed" --no-plots "$@" > "$out/seed$seed.log" 2>&1 || {
    echo "seed $seed: quadtrack exited with $? (see $out/seed$seed.log)"
  }
done
python3 - "$out" "$count" <<'PY'
import json, statistics, sys
out, count = sys.argv[1], int(sys.argv[2])
rows = []
for seed in range(1, count + 1):
    try:
        rows.append((seed, json.load(open(f"{out}/seed{seed}/summary.json"))))
    except (OSError, ValueError) as error:
        print(f"seed {seed}: no summary ({error})")
print(f"{'seed':>4} {'mean_err':>9} {'rms_err':>8} {'max_err':>8} {'coll':>5} {'min_clr':>8} {'max_v':>6} {'max_a':>6} {'set_v':>6} {'set_a':>6} {'visible':>8} {'fail':>5} {'rtf':>5} {'ate_%':>6} {'resets':>6} {'drift':>6}")
for seed, s in rows:
    e = s["tracking_error_xy"]
    v = s.get("vio")
    vio = f"{v['ate_percent_of_path']:6.2f} {v['resets']:6d} {v['final_drift']:6.3f}" if v else f"{'-':>6} {'-':>6} {'-':>6}"
    print(f"{seed:>4} {e['mean']:9.3f} {e['rms']:8.3f} {e['max']:8.3f} {s['collisions']:5d} {s['min_clearance']:8.3f} "
          f"{s['max_velocity_axis']:6.2f} {s['max_acceleration_axis']:6.2f} {s['setpoint']['max_velocity_axis']:6.2f} "
          f"{s['setpoint']['max_acceleration_axis']:6.2f} {s['target']['visible_fraction']:8.2f} "
          f"{s['planning']['failures']:5d} {s['real_time_factor']:5.2f} {vio}")
if rows:
    med = lambda key: statistics.median(key(s) for _, s in rows)
    print(f"median mean_err {med(lambda s: s['tracking_error_xy']['mean']):.3f} m, max over seeds of mean_err "
          f"{max(s['tracking_error_xy']['mean'] for _, s in rows):.3f} m, collisions total "
          f"{sum(s['collisions'] for _, s in rows)}, min clearance {min(s['min_clearance'] for _, s in rows):.3f} m, "
          f"real-time factor median {med(lambda s: s['real_time_factor']):.2f}")
    vio_rows = [s["vio"] for _, s in rows if "vio" in s]
    if vio_rows:
        print(f"vio: median ATE {statistics.median(v['ate_percent_of_path'] for v in vio_rows):.2f} % of the path "
              f"(max {max(v['ate_percent_of_path'] for v in vio_rows):.2f} %), resets total {sum(v['resets'] for v in vio_rows)}, "
              f"median drift at the end {statistics.median(v['final_drift'] for v in vio_rows):.3f} m")
PY
