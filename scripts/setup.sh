#!/usr/bin/env bash
# Installs the Debian packages sonar_nn_mapping needs (only those missing) and builds the
# package with colcon into build/, install/ and log/ at the repository root. Idempotent.
set -eo pipefail
case "${1:-}" in
  -h|--help)
    cat <<EOF
Usage: scripts/setup.sh
Installs the Debian packages the package needs (only the missing ones; apt-get needs root
or sudo) and builds it with colcon into build/, install/ and log/ at the repository root.
Environment: SONAR_NN_COLCON_ARGS, extra arguments for colcon's --cmake-args.
EOF
    exit 0 ;;
  ?*) echo "setup.sh: takes no arguments (see --help)" >&2; exit 2 ;;
esac

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

PACKAGES=(
  # toolchain and build
  g++ cmake pkg-config git
  # fuzzing (scripts/fuzz.sh): clang with libFuzzer and the sanitizers
  clang libclang-rt-14-dev
  colcon python3-colcon-ros python3-colcon-cmake python3-colcon-bash python3-colcon-test-result
  # libraries
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libopencv-dev libbenchmark-dev
  libgtest-dev googletest
  # MRPT
  libmrpt-dev mrpt-apps libmrpt-ros1bridge-dev
  # ROS 1
  catkin ros-core-dev libroscpp-dev rosbash python3-roslaunch python3-rostest librostest-dev
  ros-sensor-msgs ros-nav-msgs libtf2-ros-dev libtf2-geometry-msgs-dev librosbag-dev libtf2-msgs-dev
  python3-rosbag
  python3-rostopic python3-rosservice python3-sensor-msgs python3-nav-msgs python3-geometry-msgs
  libmap-msgs-dev python3-map-msgs libstd-srvs-dev python3-rospy python3-tf2-ros
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} missing Debian packages: ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} Debian packages already installed"
fi

# catkin needs the system Python with catkin_pkg, not a pyenv one earlier on PATH.
export PATH="/usr/bin:$PATH"
export MAKEFLAGS="${MAKEFLAGS:--j2}"
echo "setup: building with colcon (build/, install/, log/)"
colcon build --base-paths "$ROOT" --build-base "$ROOT/build" --install-base "$ROOT/install" \
  --cmake-args -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release \
  ${SONAR_NN_COLCON_ARGS:-}
echo "setup: done; run tools with scripts/sonar_nn or after 'source install/setup.bash'"
