#!/usr/bin/env bash
# Installs every Debian 12 package quadtrack needs to build, test and benchmark, and the
# npm packages its tests compare against and the replay page is bundled from (pinned by
# lock files under tests/ and src/viewer/web).
# Idempotent: packages already installed are skipped, and apt is not touched at all when
# nothing is missing. Run as root (or with sudo available).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config
  # libraries (design.md, Dependencies)
  libeigen3-dev libyaml-cpp-dev libfmt-dev libspdlog-dev libcli11-dev nlohmann-json3-dev
  # OpenCV 4.6 (libopencv-dev for its CMake package; the build links core, imgproc,
  # imgcodecs, video, features2d and calib3d only), AprilTag 3.3 and Ceres 2.1
  libopencv-dev libapriltag-dev libceres-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # Ipopt (with MUMPS): the reference QP solver of tests and benchmarks only, never linked into src/
  coinor-libipopt-dev
  # Node.js: runs node-mavlink and @mcap/core, the independent MAVLink and MCAP
  # implementations of the tests
  nodejs
  # ROS 1 bags (src/ros): Debian's rosbag library and the standard messages; python3-rosbag
  # is the independent reader and writer of the tests. zstd compresses run.mcap's chunks.
  librosbag-dev python3-rosbag libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev
  libtf2-msgs-dev libzstd-dev python3-sensor-msgs python3-geometry-msgs python3-nav-msgs
  # The ROS 1 node (src/ros/node_io): roscpp, message_filters, tf2_ros and the messages it
  # publishes; ros-core's rosmaster and roslaunch (and rosbag's play and record) run its tests
  # and launch file
  libroscpp-dev libmessage-filters-dev libtf2-ros-dev libvisualization-msgs-dev libdiagnostic-msgs-dev ros-core
  # RViz, for the README's screenshot under Xvfb (Mesa's software OpenGL; xvfb-run needs
  # xauth, only a Recommends of xvfb) taken with imagemagick's import
  rviz xvfb xauth imagemagick libgl1-mesa-dri libglx-mesa0
  # The replay page's tests drive Debian's Chromium headless (playwright-core, from npm,
  # downloads no browser)
  chromium
  # curl: the viewer's server tests fetch from it as any HTTP client would
  curl
)
# With --fuzz (make fuzz, make fuzz-smoke; fuzz/): Debian's clang 14 and its compiler-rt
# runtimes (libFuzzer, ASan, UBSan), a Recommends of clang-14 that --no-install-recommends
# below leaves out. Not for `make test`, which does not fuzz.
if [ "${1:-}" = "--fuzz" ]; then packages+=(clang libclang-rt-14-dev); fi

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

# npm comes with some builds of nodejs (NodeSource's) and as its own package in Debian's.
if ! command -v npm > /dev/null 2>&1; then missing+=(npm); fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The npm packages of the tests, at the versions of their lock files (npm ci installs
# exactly those; it runs again only when a lock file is newer than the installed tree).
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
for dir in "$root/tests/mavlink/node" "$root/tests/mcap/node" "$root/src/viewer/web"; do
  if [ -f "$dir/node_modules/.package-lock.json" ] && [ "$dir/node_modules/.package-lock.json" -nt "$dir/package-lock.json" ]; then
    echo "install-deps: npm packages of ${dir#"$root"/} present"
    continue
  fi
  echo "install-deps: npm ci in ${dir#"$root"/}"
  (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
done
