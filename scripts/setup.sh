#!/usr/bin/env bash
# Installs the Debian 12 packages Skein needs (idempotent: skips what is installed),
# then configures and builds the project in Release mode (the same as `cmake --preset release`).
#   scripts/setup.sh            install + configure + build everything (libraries, tool, tests, benchmarks)
#   scripts/setup.sh TARGET...  install + configure + build only these CMake targets
#                               (scripts/demo.sh builds just `skein`: a newcomer's first run
#                               should not wait for every test and benchmark)
#   SKEIN_BUILD_DIR=dir         build folder (default: build)
#   SKEIN_JOBS=n                parallel build jobs (default: nproc)
#   SKEIN_TEST_PACKAGES=1       also the packages only the test suite needs (scripts/test.sh sets
#                               it): chromium, for the viewer's browser test (ctest label browser)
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
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  # the wheel (docs/python.md "Installing as a wheel"; ctest label wheel): python3 -m build
  # --no-isolation with Debian's setuptools and wheel, and a venv with pip to install it into
  python3-build python3-setuptools python3-wheel python3-venv
  libjs-three
)
# libjs-three: three.js r111, built into skein for viewer.html (view/CMakeLists.txt)
# test-only (not for scripts/demo.sh: a newcomer's first run needs no browser): headless Chromium
# opens the viewer in the `browser` tests (tests/view/browser_check.cc)
if [ "${SKEIN_TEST_PACKAGES:-0}" = "1" ]; then
  packages+=(chromium)
fi

missing=()
for p in "${packages[@]}"; do
  if ! [[ $(dpkg-query -W -f='${Status}' "$p" 2>/dev/null) == "install ok installed" ]]; then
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

# `import skein` from anywhere (docs/python.md): a skein.pth file in the user's site folder of the
# interpreter the package is built for (and of the python3 on PATH, when that is the same Python
# version) points at $build_dir/python. No root needed, nothing copied: the package is the build's,
# so a rebuild is seen at once, and the last scripts/setup.sh run decides which build is imported.
# SKEIN_PYTHON_PTH=0 leaves the file alone (then use PYTHONPATH=$build_dir/python).
if grep -q '^SKEIN_PYTHON_PACKAGE:INTERNAL=ON' "$build_dir/CMakeCache.txt" 2>/dev/null \
    && [ "${SKEIN_PYTHON_PTH:-1}" != "0" ]; then
  pkg_dir="$(cd "$build_dir" && pwd)/python"
  built_for="$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' "$build_dir/CMakeCache.txt")"
  version="$("$built_for" -c 'import sys; print(sys.version_info[:2])' 2>/dev/null || true)"
  for py in "$built_for" python3; do
    command -v "$py" >/dev/null || continue
    [ "$("$py" -c 'import sys; print(sys.version_info[:2])' 2>/dev/null)" = "$version" ] || continue
    site="$("$py" -c 'import site; print(site.getusersitepackages() if site.ENABLE_USER_SITE else "")' 2>/dev/null || true)"
    [ -n "$site" ] || continue
    case " ${written:-} " in *" $site "*) continue ;; esac
    written="${written:-} $site"
    # never fatal: a read-only home costs the convenience, not the build
    if mkdir -p "$site" 2>/dev/null && echo "$pkg_dir" > "$site/skein.pth" 2>/dev/null; then
      echo "[setup] python: import skein ($py) -> $pkg_dir, by $site/skein.pth"
    else
      echo "[setup] python: could not write $site/skein.pth; use PYTHONPATH=$pkg_dir"
    fi
  done
fi
