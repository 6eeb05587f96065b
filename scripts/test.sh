#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, and runs the whole test suite
# (labels unit, integration, render, install, python, wheel, browser and slow: about a minute of
# tests on 2 cores today; `install` installs the build into build/install-test/ and builds
# tests/consumer/ against it; `wheel` packs build/ as a wheel and runs an example from it in a
# fresh venv; `browser` opens viewers in headless Chromium).
# SKEIN_QUICK=1 leaves out the "slow" label (the 100 000-pose FCL and long MIQP campaigns).
# CI=true (set by .ci/run) builds with -Werror (SKEIN_WERROR=ON, cmake/skein.cmake), unless
# SKEIN_WERROR says otherwise: a warning of gcc in any of our files fails CI.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
if [ "${CI:-}" = "true" ]; then export SKEIN_WERROR="${SKEIN_WERROR:-ON}"; fi
# the test-only packages too (chromium for the browser test)
SKEIN_TEST_PACKAGES=1 "$here/scripts/setup.sh"
build_dir="${SKEIN_BUILD_DIR:-build}"
jobs="${SKEIN_JOBS:-$(nproc)}"
exclude=()
if [ "${SKEIN_QUICK:-0}" = "1" ]; then exclude=(-LE slow); fi
echo "[test] running ctest ${exclude[*]} in $build_dir"
ctest --test-dir "$build_dir" "${exclude[@]}" --output-on-failure --timeout 900 -j "$jobs"
