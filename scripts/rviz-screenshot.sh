#!/usr/bin/env bash
# A screenshot of RViz showing quadtrack_node on a run's bag, under Xvfb (no display needed):
#   scripts/rviz-screenshot.sh SCENARIO RUN.bag OUT.png [SECONDS]
# RUN.bag is `quadtrack run SCENARIO --bag RUN.bag`'s (its Kalibr files beside it); the shot
# is taken SECONDS (default 8) after the bag starts playing. Uses the roslaunch package that
# the build makes in build/ros/quadtrack (launch/quadtrack.launch and quadtrack.rviz), its own
# master on a free port and its own ROS_HOME; everything it starts is stopped at the end.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 SCENARIO RUN.bag OUT.png [SECONDS]" >&2
  exit 2
fi
scenario=$1
bag=$(realpath "$2")
out=$(realpath -m "$3")
seconds=${4:-8}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
name=$(basename "$bag" .bag)
dir=$(dirname "$bag")
for file in "$bag" "$dir/camchain-imucam-$name.yaml" "$dir/imu-$name.yaml" "$root/build/bin/quadtrack_node"; do
  [ -e "$file" ] || { echo "$0: $file: not found" >&2; exit 2; }
done

ROS_HOME=$(mktemp -d)
export ROS_HOME ROS_LOG_DIR="$ROS_HOME/log" ROS_IP=127.0.0.1 ROS_PACKAGE_PATH="$root/build/ros"
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port"
display=$((100 + port % 100))
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  sleep 2
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done
  rm -rf "$ROS_HOME"
}
trap cleanup EXIT

Xvfb ":$display" -screen 0 1280x800x24 -nolisten tcp > "$ROS_HOME/xvfb.log" 2>&1 &
pids+=($!)
export DISPLAY=":$display"
sleep 1
roslaunch -p "$port" quadtrack quadtrack.launch scenario:="$scenario" calib:="$dir/camchain-imucam-$name.yaml" \
  imu_calib:="$dir/imu-$name.yaml" bag:="$bag" exit_after_bag:=false rviz:=true \
  cam0:=/cam0/image_raw cam1:=/cam1/image_raw imu:=/imu0 color:=/tag_camera/image_raw > "$ROS_HOME/launch.log" 2>&1 &
pids=("$!" "${pids[@]}")
# RViz, the node and the player take a few seconds to come up; play waits 1 s more.
sleep $((seconds + 6))
import -window root "$out"
echo "rviz screenshot: $out"
