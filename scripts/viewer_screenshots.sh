#!/usr/bin/env bash
# The viewer's screenshots in docs/images/ (docs/viewer.md): runs the browser test (ctest label
# browser, tests/view/browser_check.cc), which writes them into <build>/browser/screenshots/, and
# copies them here. Nothing is drawn by hand.
#   scripts/viewer_screenshots.sh              build, run the test, copy (SKEIN_BUILD_DIR=dir: another build)
#   scripts/viewer_screenshots.sh --copy-only  copy the screenshots of the test's last run
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
build_dir="${SKEIN_BUILD_DIR:-build}"
if [ "${1:-}" != "--copy-only" ]; then
  cmake --build "$build_dir" -j2 --target skein view_browser_test
  ctest --test-dir "$build_dir" -L browser --output-on-failure
fi
shots="$build_dir/browser/screenshots"
mkdir -p docs/images
for f in viewer_case2_t1 viewer_case2_t2 viewer_case2_t3 viewer_case6_3d viewer_case3_nominal_crash \
         sweep_dashboard viewer_fleet100; do
  cp "$shots/$f.png" "docs/images/$f.png"
  echo "[screenshots] docs/images/$f.png"
done
