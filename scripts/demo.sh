#!/usr/bin/env bash
# The README's main job: installs what is missing, builds the `skein` tool (only that: the tests
# and benchmarks are scripts/test.sh's business), and runs the default scenario.
# Outputs go to out/<scenario>/ (override with SKEIN_OUT=dir); extra arguments go to `skein run`.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
"$here/scripts/setup.sh" skein
build_dir="${SKEIN_BUILD_DIR:-build}"
scenario="${SKEIN_SCENARIO:-scenarios/case1.yaml}"
name="$(basename "$scenario" .yaml)"
out="${SKEIN_OUT:-out/$name}"
"$build_dir/app/skein" run "$scenario" --out "$out" --overwrite --video "$@"
echo "[demo] outputs in $out: video.mp4, figure.png, summary.json, trajectory.csv, solves.csv, events.jsonl"
