#!/usr/bin/env bash
# Installs the Debian 12 packages hrisk needs to build, test and plot (pybind11-dev and
# python3-dev: the Python module; python3-pytest: its tests; ffmpeg: scripts/plot_replay.py).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends \
  g++ cmake ninja-build ccache pkg-config \
  libeigen3-dev libsuitesparse-dev libboost-dev \
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev libfmt-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  clang-14 libclang-rt-14-dev libomp-14-dev clang-format-14 \
  libxxhash-dev xxhash \
  petsc-dev libopenmpi-dev openmpi-bin \
  python3 python3-matplotlib python3-numpy python3-pytest python3-dev pybind11-dev ffmpeg
