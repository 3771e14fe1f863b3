#!/usr/bin/env bash
# Issue 16's realism study: the VIO on the rendered 60 s excitation flight of a scenario with
# each knob of the simulated rig (`simulation:` section) at its default and at twice it, one
# at a time and all together. Renders a EuRoC dataset per variant (`quadtrack render`), runs
# `quadtrack vio --gt` on it, and prints the ATE (posyaw, % of the path) and the resets.
# Two variants run at a time (one per core). Long: each variant renders and tracks 1,800 pairs.
#
#   scripts/realism_study.sh [SCENARIO=paper_open_room] [OUT=runs/realism] [DURATION=60]
set -euo pipefail
scenario=${1:-paper_open_room}
out=${2:-runs/realism}
duration=${3:-60}
quadtrack=${QUADTRACK:-build/bin/quadtrack}
mkdir -p "$out"
# A scenario file, or a built-in one by name from the source tree's scenarios/ folder.
base=$scenario
[[ -f "$base" ]] || base="scenarios/$scenario.yaml"
[[ -f "$base" ]] || { echo "realism_study: no scenario file $scenario or $base" >&2; exit 2; }

# name | simulation section (YAML flow maps, appended to the scenario) [| VIO config for `quadtrack vio --config`]
variants=(
  "default|{}"
  "exposure_2x|{cameras: {exposure: 0.008}}"
  "noise_2x|{cameras: {noise: 4.0}}"
  "gain_variation_2x|{cameras: {gain_variation: 0.04}}"
  "vibration_2x|{imu: {vibration_acceleration: 2.6, vibration_angular_rate: 0.2}}"
  "imu_noise_2x|{imu: {gyroscope_noise_density: 4.88e-4, gyroscope_random_walk: 6.0e-5, accelerometer_noise_density: 2.94e-3, accelerometer_random_walk: 9.0e-3}}"
  "time_offset_2x_told|{cameras: {time_offset: 0.006}}"
  "time_offset_untold|{cameras: {time_offset_told: false}}"
  "time_offset_2x_untold|{cameras: {time_offset: 0.006, time_offset_told: false}}"
  "time_offset_2x_estimated|{cameras: {time_offset: 0.006, time_offset_told: false}}|{estimator: {estimate_time_offset: true}}"
  "baseline_2x|{cameras: {stereo_baseline: 0.10}}"
  "resolution_848|{cameras: {stereo_resolution: [848, 480]}}"
  "plain_floor|{scene: {plain: [floor]}}"
  "plain_floor_walls|{scene: {plain: [floor, walls]}}"
  "calibration_none|{calibration: {imu_scale: 0, imu_misalignment: 0, intrinsics: 0, extrinsic_rotation: 0, extrinsic_translation: 0}}"
  "calibration_2x|{calibration: {imu_scale: 0.004, imu_misalignment: 0.004, intrinsics: 1.0, extrinsic_rotation: 0.004, extrinsic_translation: 0.002}}"
  "all_2x|{calibration: {imu_scale: 0.004, imu_misalignment: 0.004, intrinsics: 1.0, extrinsic_rotation: 0.004, extrinsic_translation: 0.002}, cameras: {exposure: 0.008, noise: 4.0, gain_variation: 0.04, time_offset: 0.006}, imu: {vibration_acceleration: 2.6, vibration_angular_rate: 0.2, gyroscope_noise_density: 4.88e-4, gyroscope_random_walk: 6.0e-5, accelerometer_noise_density: 2.94e-3, accelerometer_random_walk: 9.0e-3}}"
)

run_variant() {
  local name section vio_config
  IFS='|' read -r name section vio_config <<< "$1"
  local dir="$out/$name"
  mkdir -p "$dir"
  { cat "$base"; printf 'simulation: %s\n' "$section"; } > "$dir/scenario.yaml"
  local config=()
  if [[ -n $vio_config ]]; then
    printf '%s\n' "$vio_config" > "$dir/vio.yaml"
    config=(--config "$dir/vio.yaml")
  fi
  "$quadtrack" render "$dir/scenario.yaml" --duration "$duration" --out "$dir/dataset" > "$dir/render.log" 2>&1 &&
    "$quadtrack" vio "$dir/dataset" --gt --out "$dir/vio.tum" "${config[@]}" > "$dir/vio.log" 2>&1 ||
    echo "$name: failed (see $dir)"
  rm -rf "$dir/dataset/mav0/cam0/data" "$dir/dataset/mav0/cam1/data"  # 3,600 images a variant
}

for ((i = 0; i < ${#variants[@]}; i += 2)); do
  for j in $i $((i + 1)); do
    [[ $j -lt ${#variants[@]} ]] || continue
    run_variant "${variants[$j]}" &
  done
  wait
done

printf '%-24s %10s %8s %8s %7s %10s\n' variant ate_m ate_% rot_deg resets p50_ms
for v in "${variants[@]}"; do
  name=${v%%|*}
  log="$out/$name/vio.log"
  [[ -f $log ]] || { echo "$name: no result"; continue; }
  python3 - "$name" "$log" <<'PY'
import re, sys
name, text = sys.argv[1], open(sys.argv[2]).read()
ate = re.search(r"ATE RMSE ([0-9.]+) m .*?, ([0-9.]+) % of it\), rotation RMSE ([0-9.]+) deg", text)
resets = re.search(r"(\d+) resets", text)
p50 = re.search(r"p50 ([0-9.]+) ms", text)
print(f"{name:<24} {ate.group(1) if ate else '-':>10} {ate.group(2) if ate else '-':>8} {ate.group(3) if ate else '-':>8} "
      f"{resets.group(1) if resets else '-':>7} {p50.group(1) if p50 else '-':>10}")
PY
done
