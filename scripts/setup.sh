#!/usr/bin/env bash
# Installs the Debian 12 packages Skein needs (idempotent: skips what is installed),
# then configures and builds the project in Release mode (the same as `cmake --preset release`).
#   scripts/setup.sh            install + configure + build everything (libraries, tool, tests, benchmarks)
#   scripts/setup.sh TARGET...  install + configure + build only these CMake targets
#                               (scripts/demo.sh builds just `skein`: a newcomer's first run
#                               should not wait for every test and benchmark)
#   SKEIN_BUILD_DIR=dir         build folder (default: build)
#   SKEIN_JOBS=n                parallel build jobs (default: nproc)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libbullet-dev libfcl-dev libccd-dev libqhull-dev libassimp-dev
  coinor-libclp-dev coinor-libcbc-dev coinor-libbonmin-dev
  libosmesa6-dev libpng-dev libfreetype-dev fonts-dejavu-core ffmpeg
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin
  pybind11-dev python3-dev python3-numpy python3-pytest
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[setup] installing ${#missing[@]} Debian packages: ${missing[*]}"
  sudo_cmd=""
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd="sudo"; fi
  $sudo_cmd apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "[setup] all ${#packages[@]} Debian packages already installed"
fi

build_dir="${SKEIN_BUILD_DIR:-build}"
jobs="${SKEIN_JOBS:-$(nproc)}"
echo "[setup] configuring $build_dir (Release)"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
echo "[setup] building ${*:-everything} with $jobs jobs"
cmake --build "$build_dir" -j "$jobs" "${targets[@]}"
