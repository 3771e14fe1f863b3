#!/usr/bin/env bash
# Writes the seed corpora fuzz/corpus/NAME (checked in; each a few kB to a few hundred kB)
# from the repository's own files and what quadtrack itself writes:
#   - scenarios/*.yaml and campaigns/*.yaml, `quadtrack generate`'s worlds;
#   - a short `quadtrack run` (run.mcap, TUM files, the replay page's files, images.csv and
#     the Kalibr files beside a --bag), `quadtrack render` (a EuRoC ASL folder), cut to their
#     first lines; a one-run campaign's campaign.csv;
#   - fuzz_seed_writer (seed_writer.cpp, built in the fuzz tree): PCD in its three encodings,
#     MAVLink streams and .tlog files of every message, MCAP files;
#   - the hand-written seeds below (faults files, VIO configurations, odd CSV and TUM lines);
#   - regression_* files, kept as they are: the inputs of the bugs the harnesses found.
# ../shared/data's EuRoC files are not copied (its README forbids it): scripts/fuzz.sh adds
# them, cut, to its work copies. Run from anywhere; QUADTRACK (build/bin/quadtrack) and
# FUZZ_BUILD_DIR (build-fuzz, configured by scripts/fuzz.sh) name the two trees.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
quadtrack="${QUADTRACK:-$root/build/bin/quadtrack}"
build="${FUZZ_BUILD_DIR:-build-fuzz}"
corpus="$root/fuzz/corpus"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

cmake --build "$build" --target fuzz_seed_writer > /dev/null
# Everything but the regression_* inputs (what a harness once found, kept as seeds).
find "$corpus" -type f ! -name 'regression_*' -delete 2> /dev/null || true
mkdir -p "$corpus"/{scenario,faults,vio_config,kalibr,euroc_dataset,euroc_groundtruth,tum,pcd,mavlink_frames,tlog,mcap,campaign_spec,campaign_csv,run_page}

# The files quadtrack writes.
"$quadtrack" run paper_open_room --odometry truth --target truth --duration 1 --no-plots --out "$tmp/run" > /dev/null
"$quadtrack" run paper_open_room --odometry truth --target tag --duration 1.5 --no-plots --no-mcap --record-images \
  --bag "$tmp/rig.bag" --out "$tmp/run_images" > /dev/null
"$quadtrack" render paper_open_room --duration 0.3 --out "$tmp/asl" > /dev/null
"$root/$build/fuzz/fuzz_seed_writer" "$tmp/seeds"

# scenario: the repository's scenarios, generated worlds, one with every fault.
cp scenarios/*.yaml "$corpus/scenario/"
for kind in forest walls aisles room; do "$quadtrack" generate "$kind" --seed 3 --out "$corpus/scenario/generated_$kind.yaml" > /dev/null; done
faults_all='faults:
  camera: {drop_probability: 0.1, blackouts: [[12.0, 13.5]]}
  imu: {gaps: [[20.0, 20.3]], outlier_probability: 0.001}
  tag: {false_detection_rate: 0.05, occlusions: [[5.0, 7.0]]}
  vio: {resets: [15.0]}
  clock: {jitter_ms: 2.0}'
{ cat scenarios/paper_open_room.yaml; echo "$faults_all"; } > "$corpus/scenario/paper_open_room_faults.yaml"

# faults: `run --faults` files.
echo "$faults_all" > "$corpus/faults/all.yaml"
printf 'faults:\n  camera:\n    drop_probability: 0.1\n    blackouts:\n      - [12.0, 13.5]\n      - [20, 21]\n' > "$corpus/faults/camera.yaml"
printf 'faults: {imu: {gaps: [[20.0, 20.3]], outlier_probability: 0.001}}\n' > "$corpus/faults/imu.yaml"
printf 'faults: {tag: {false_detection_rate: 0.05, occlusions: [[5.0, 7.0]]}}\n' > "$corpus/faults/tag.yaml"
printf 'faults: {vio: {resets: [15.0, 30]}, clock: {jitter_ms: 2.0}}\n' > "$corpus/faults/vio_clock.yaml"
printf 'faults: {}\n' > "$corpus/faults/empty.yaml"

# vio_config: every key, the suite's, the smallest.
cat > "$corpus/vio_config/every_key.yaml" <<'YAML'
tracker:
  max_features: 150
  min_distance_px: 20
  quality_level: 0.01
  klt_window_px: 21
  pyramid_levels: 3
  stereo_pyramid_levels: 3
  klt_max_iterations: 30
  klt_epsilon_px: 0.01
  max_back_track_error_px: 1.0
  ransac_threshold_px: 1.0
  ransac_confidence: 0.99
  max_stereo_epipolar_error_px: 2.0
  border_px: 10
estimator:
  window_size: 10
  pixel_sigma_px: 1.5
  huber_threshold: 1.0
  max_iterations: 10
  max_solver_time_s: 0.05
  num_threads: 1
  keyframe_parallax_px: 10
  max_keyframe_interval_s: 0.5
  min_keyframe_tracked_ratio: 0.5
  min_depth_m: 0.1
  max_depth_m: 40
  outlier_threshold: 5.0
  use_right_camera_in_other_frames: true
  estimate_time_offset: true
  max_time_offset_correction_s: 0.02
  gravity_m_s2: 9.81
  min_tracked_landmarks: 10
  max_gyro_bias_rad_s: 0.1
  max_accel_bias_m_s2: 1.0
  max_speed_m_s: 10
  max_prediction_jump_m: 1.0
imu_noise:
  gyroscope_noise_density: 0.00024
  accelerometer_noise_density: 0.00147
  gyroscope_random_walk: 3.0e-05
  accelerometer_random_walk: 0.0045
dataset_noise_inflation: 10
camera_time_offset: 0.001
YAML
printf 'tracker:\n  max_features: 200\nestimator:\n  window_size: 8\n  huber_threshold: 2.0\n  estimate_time_offset: true\n  max_time_offset_correction_s: 0.02\nimu_noise:\n  accelerometer_noise_density: 0.01\n' \
  > "$corpus/vio_config/suite.yaml"
printf 'estimator: {window_size: 8}\n' > "$corpus/vio_config/small.yaml"

# kalibr: the camchain and imu.yaml beside a run's bag, and the flat imu.yaml layout.
cp "$tmp/camchain-imucam-rig.yaml" "$corpus/kalibr/camchain-imucam.yaml"
cp "$tmp/imu-rig.yaml" "$corpus/kalibr/imu.yaml"
sed -n '/^cam0:/,/^cam1:/p' "$tmp/camchain-imucam-rig.yaml" | sed '$d; s/cam_overlaps: \[1\]/cam_overlaps: []/' > "$corpus/kalibr/camchain-cam0.yaml"
sed -n 's/^  //p' "$tmp/imu-rig.yaml" | grep -v '^imu0' > "$corpus/kalibr/imu-flat.yaml"
sed 's/distortion_model: radtan/distortion_model: equidistant/' "$corpus/kalibr/camchain-cam0.yaml" > "$corpus/kalibr/camchain-equidistant.yaml"

# euroc_dataset: the first byte picks the file (0 cam0/sensor.yaml, 1 cam0/data.csv,
# 2 imu0/sensor.yaml, 3 imu0/data.csv; fuzz_euroc_dataset.cpp).
mav0="$tmp/asl/mav0"
{ printf '\x00'; cat "$mav0/cam0/sensor.yaml"; } > "$corpus/euroc_dataset/cam0_sensor.yaml"
{ printf '\x00'; sed 's/radial-tangential/equidistant/' "$mav0/cam1/sensor.yaml"; } > "$corpus/euroc_dataset/cam1_sensor_equidistant.yaml"
{ printf '\x01'; cat "$mav0/cam0/data.csv"; } > "$corpus/euroc_dataset/cam0_data.csv"
{ printf '\x02'; cat "$mav0/imu0/sensor.yaml"; } > "$corpus/euroc_dataset/imu0_sensor.yaml"
{ printf '\x03'; head -n 30 "$mav0/imu0/data.csv"; } > "$corpus/euroc_dataset/imu0_data.csv"

# euroc_groundtruth
head -n 40 "$mav0/state_groundtruth_estimate0/data.csv" > "$corpus/euroc_groundtruth/render.csv"
head -n 1 "$mav0/state_groundtruth_estimate0/data.csv" > "$corpus/euroc_groundtruth/header_only.csv"
printf '1403715273262142976, 0.878612,2.142470,0.947262,0.060514,-0.828459,-0.058956,-0.553641,0.009474,-0.014009,-0.002145,-0.002229,0.020700,0.076350,-0.012492,0.547666,0.069073\r\n' \
  > "$corpus/euroc_groundtruth/spaces_crlf.csv"

# tum: a run's trajectories, comments, a repeated stamp.
head -n 60 "$tmp/run/uav_truth.tum" > "$corpus/tum/uav_truth.tum"
cp "$tmp/run/target_estimate.tum" "$corpus/tum/target_estimate.tum"
printf '# t x y z qx qy qz qw\n\n1.0 0 0 1 0 0 0 1\n1.0 0 0 1.1 0 0 0 1\n1.5 1e-3 -2 3 0 0 0.7071068 0.7071068\n' > "$corpus/tum/repeated_stamp.tum"

# pcd, mavlink_frames, tlog, mcap: our writers'; mcap also a run's run.mcap.
for name in pcd mavlink_frames tlog mcap; do cp "$tmp/seeds/$name"/* "$corpus/$name/"; done
cp "$tmp/run/run.mcap" "$corpus/mcap/run.mcap"
printf '# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3 4278190080\nnan 0 0 0\n' \
  > "$corpus/pcd/ascii_rgb_nan.pcd"

# campaign_spec: the repository's campaigns, and one with every key.
cp campaigns/*.yaml "$corpus/campaign_spec/"
cat > "$corpus/campaign_spec/every_key.yaml" <<'YAML'
name: every_key
time_limit: 60
plots: true
replays: false
worlds:
  - generate: {kind: forest, first_seed: 1, count: 2, speed: [0.2, 1.5], height: [0.8, 2.0]}
  - generate: {kind: room, first_seed: 7, count: 1}
  - scenario: paper_open_room
seeds: [1, 2]
variants:
  - name: truth
    args: [--target, truth, --odometry, truth]
  - name: other
    binary: ../build-before/bin/quadtrack
faults:
  - name: none
  - name: camera
    faults: {camera: {drop_probability: 0.1, blackouts: [[12.0, 13.5]]}}
YAML

# campaign_csv: a one-run campaign's table, and quoting.
cat > "$tmp/one.yaml" <<'YAML'
name: one
worlds:
  - scenario: paper_open_room
variants:
  - name: quick
    args: [--duration, "0.5", --odometry, truth, --target, truth, --no-mcap]
YAML
"$quadtrack" campaign "$tmp/one.yaml" --out "$tmp/campaign" > /dev/null 2>&1 || true
cp "$tmp/campaign/campaign.csv" "$corpus/campaign_csv/campaign.csv"
printf 'id,status,wall_s,"a ""quoted"" key"\r\nrun-1,ok,1.5,"x,\ny"\nrun-2,failed,,\n"unterminated,\n' > "$corpus/campaign_csv/quoting.csv"

# run_page: the first byte picks the file (0 world.json, 1 summary.json, 2 timeseries.csv,
# 3 events.csv, 4 trajectories.jsonl, 5 uav_truth.tum, 6 images.csv; fuzz_run_page.cpp).
run="$tmp/run_images"
{ printf '\x00'; cat "$run/world.json"; } > "$corpus/run_page/world.json"
{ printf '\x01'; cat "$run/summary.json"; } > "$corpus/run_page/summary.json"
{ printf '\x02'; head -n 20 "$run/timeseries.csv"; } > "$corpus/run_page/timeseries.csv"
{ printf '\x03'; cat "$run/events.csv"; } > "$corpus/run_page/events.csv"
{ printf '\x04'; head -n 3 "$run/trajectories.jsonl"; } > "$corpus/run_page/trajectories.jsonl"
{ printf '\x05'; head -n 20 "$run/uav_truth.tum"; } > "$corpus/run_page/uav_truth.tum"
{ printf '\x06'; echo 't,file'; echo '0.5,a.jpg'; echo '1.0,a.jpg'; } > "$corpus/run_page/images.csv"

# Dictionaries (libFuzzer's -dict, scripts/fuzz.sh passes fuzz/dictionaries/NAME.dict): the
# keys and words each reader compares against, taken from its source (yaml-cpp is not
# instrumented, so libFuzzer cannot learn a YAML key from the comparisons), with YAML's
# syntax and numbers at the edges of their types.
dictionaries="$root/fuzz/dictionaries"
rm -rf "$dictionaries"
mkdir -p "$dictionaries"
yaml_syntax=('": "' '"- "' '"["' '"]"' '"{"' '"}"' '", "' '"---"' '"..."' '"&a "' '"*a"' '"!!str "' '"!!binary "' '"? "'
             '"|\x0a"' '"\x0a  "' '"\x0a- "' '"<<: "' '"null"' '"~"' '"true"' '"false"' '".nan"' '".inf"' '"-.inf"'
             '"0x7fffffffffffffff"' '"2147483648"' '"4294967296"' '"4611686018427387904"' '"9223372036854775807"'
             '"-9223372036854775808"' '"18446744073709551616"'
             '"1e308"' '"1e309"' '"4.9e-324"' '"-0.0"' '"%YAML 1.2\x0a---\x0a"' '"%YAML:1.0\x0a"')
number_words=('"nan"' '"-nan"' '"inf"' '"-inf"' '"1e308"' '"1e309"' '"4.9e-324"' '"-0"' '"+"' '"2147483648"' '"1e10"'
              '"4611686018427387904"' '"9223372036854775807"'
              '"9223372036854775808"' '"-9223372036854775809"' '"18446744073709551615"' '"0x10"' '","' '" "' '"\x0d\x0a"' '"#"')
# The quoted words of source files, as dictionary entries.
words_of() { grep -ohE '"[A-Za-z_][A-Za-z0-9_.-]*"' "$@" | sort -u; }
yaml_dict() { local out="$1"; shift; { printf '%s\n' "${yaml_syntax[@]}"; words_of "$@"; } > "$dictionaries/$out.dict"; }
yaml_dict scenario src/scenario/scenario.cpp
yaml_dict faults src/scenario/scenario.cpp
yaml_dict vio_config src/vio/vio_config.cpp
yaml_dict kalibr src/vio/kalibr_calibration.cpp
yaml_dict campaign_spec src/campaign/campaign_spec.cpp src/scenario/scenario.cpp src/worldgen/world_generator.cpp
printf '%s\n' "${number_words[@]}" > "$dictionaries/tum.dict"
printf '%s\n' "${number_words[@]}" > "$dictionaries/euroc_groundtruth.dict"
{ printf '%s\n' "${yaml_syntax[@]}" "${number_words[@]}"; words_of src/vio/euroc_dataset.cpp; } > "$dictionaries/euroc_dataset.dict"
{ printf '%s\n' "${number_words[@]}"; words_of src/map/pcd_io.cpp; printf '%s\n' '"I"' '"U"' '"F"' '"\x0aDATA "'; } > "$dictionaries/pcd.dict"
{ printf '%s\n' '"\x89MCAP0\x0d\x0a"' '"zstd"' '"lz4"' '"jsonschema"' '"json"' '"ros1msg"' '"cdr"' '"protobuf"' '"\x28\xb5\x2f\xfd"'
  for op in 01 02 03 04 05 06 07 08 09 0a 0b 0c 0d 0e 0f 10; do printf '"\\x%s"\n' "$op"; done; } > "$dictionaries/mcap.dict"
{ printf '%s\n' '"{"' '"}"' '"["' '"]"' '"\x22:"' '"null"' '"true"' '"1e308"' '"-1e999"' '"\x0a"' '"t,file"' '".jpg"' '"#"'
  words_of src/viewer/run_page.cpp; } > "$dictionaries/run_page.dict"
{ printf '%s\n' '","' '"\x22"' '"\x22\x22"' '"\x0d\x0a"' '"ok"' '"failed"' '"nan"' '"1e308"'; words_of src/viewer/campaign_page.cpp; } \
  > "$dictionaries/campaign_csv.dict"

du -sh "$corpus"/* | sort -k2
