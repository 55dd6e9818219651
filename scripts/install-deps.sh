#!/usr/bin/env bash
# Installs the Debian 12 packages crease builds with (idempotent; root or sudo).
set -euo pipefail
pkgs=(cmake g++ make pkg-config libpcl-dev libeigen3-dev libopencv-dev libyaml-cpp-dev libboost-dev
      libboost-filesystem-dev nlohmann-json3-dev libgtest-dev libbullet-dev libnanoflann-dev libbenchmark-dev
      clang libclang-rt-14-dev
      # ROS 1 (plugins/ros1, robots/baxter_ros): roscpp, rosbag, the messages, gencpp for the
      # Baxter SDK's messages, and rosmaster/rosbag for the tests. A build without them skips ROS.
      libroscpp-dev librosbag-dev libsensor-msgs-dev libgeometry-msgs-dev libstd-msgs-dev python3-gencpp
      python3-genmsg ros-core python3-rosbag)
missing=()
for p in "${pkgs[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if [ ${#missing[@]} -eq 0 ]; then echo "install-deps: all ${#pkgs[@]} packages present"; exit 0; fi
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
