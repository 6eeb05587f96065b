#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, and runs the default test suite
# (labels unit, integration, render; the "slow" label is left out unless SKEIN_SLOW=1).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
"$here/scripts/setup.sh"
build_dir="${SKEIN_BUILD_DIR:-build}"
jobs="${SKEIN_JOBS:-$(nproc)}"
exclude=(-LE slow)
if [ "${SKEIN_SLOW:-0}" = "1" ]; then exclude=(); fi
echo "[test] running ctest ${exclude[*]} in $build_dir"
ctest --test-dir "$build_dir" "${exclude[@]}" --output-on-failure --timeout 900 -j "$jobs"
