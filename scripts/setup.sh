#!/usr/bin/env bash
# Installs everything a fresh Debian 12 machine lacks to build, test and demo the stack.
# Idempotent: when every package is already installed it prints nothing and exits 0.
set -euo pipefail

PACKAGES=(
  # ROS 1 (Noetic-era) from Debian
  ros-core-dev ros-base-dev libroscpp-dev librosbag-dev librostest-dev
  libtf2-ros-dev libtf2-geometry-msgs-dev libtf2-eigen-dev
  ros-sensor-msgs ros-nav-msgs ros-geometry-msgs ros-std-srvs ros-message-generation
  ros-diagnostic-msgs libdiagnostic-updater-dev
  libdynamic-reconfigure-config-init-mutex-dev
  # nodelets: the stack in one process (launch/stack.launch nodelets:=true)
  libnodeletlib-dev libnodeletlib-tools pluginlib-dev
  python3-rostest python3-roslaunch python3-rosbag python3-rospy python3-rosnode python3-rostopic
  python3-catkin-pkg python3-rospkg catkin rosout
  python3-std-msgs python3-std-srvs python3-sensor-msgs python3-geometry-msgs python3-nav-msgs
  python3-diagnostic-msgs python3-tf2-msgs python3-tf2-ros python3-rosgraph-msgs python3-dynamic-reconfigure python3-rosservice python3-rosparam ros-rosgraph-msgs ros-std-msgs
  # libraries
  libeigen3-dev libgeographiclib-dev libboost-dev libboost-system-dev libboost-thread-dev
  libgtest-dev libgmock-dev libbenchmark-dev libyaml-cpp-dev
  # python tools for scripts and reports
  python3-h5py python3-numpy python3-matplotlib python3-yaml python3-ruamel.yaml
  # sanitizers, fuzzing, headless display for rviz screenshots
  clang libclang-rt-14-dev xvfb x11-apps imagemagick rviz
  # ground station: a real browser for its tests, a WebSocket client for its node tests
  chromium python3-websocket
  # a stepped clock for one process (test/faults/clock_step.test)
  faketime
  # MCU toolchain and emulator
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
  # build tools
  cmake g++ make pkg-config
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js and npm build the ground station's page (front-end libraries from the npm
# registry, pinned by a committed lock file); Debian's own nodejs/npm when none is there.
command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} missing Debian packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  echo "setup: done"
fi

# The ground station's front end: `npm ci` against its lock file and its build, only when
# the lock file changed since the last install (quiet otherwise).
here=$(cd "$(dirname "$0")" && pwd)
[ -x "$here/setup_web.sh" ] && "$here/setup_web.sh"
exit 0
