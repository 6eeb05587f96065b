#!/usr/bin/env bash
# Runs one scenario variant over a range of seeds (until `skein sweep` exists, issue 12) and prints
# the population counts (tools/sweeps/summarize.py). Outputs: OUT/s<seed>/ (summary.json, events).
#   tools/sweeps/seeds.sh SCENARIO VARIANT FROM TO OUT [--set key=value ...]
# e.g. tools/sweeps/seeds.sh scenarios/case3.yaml robust 1 1000 out/case3-robust
# VARIANT '-' runs the file as it is (no --variant: for a file without variants, e.g. case1.yaml).
# SKEIN (default build/app/skein) is the binary; the per-step CSVs are deleted to save disk.
set -euo pipefail
if [ $# -lt 5 ]; then
  sed -n 2,7p "$0" >&2
  exit 2
fi
file=$1; variant=$2; from=$3; to=$4; out=$5; shift 5
bin=${SKEIN:-build/app/skein}
vopt=(--variant "$variant")
[ "$variant" = "-" ] && vopt=()
[ -x "$bin" ] || { echo "seeds.sh: no skein at '$bin' (build it, or set SKEIN)" >&2; exit 2; }
mkdir -p "$out"
for s in $(seq "$from" "$to"); do
  rc=0
  "$bin" run "$file" "${vopt[@]}" --seed "$s" "$@" --out "$out/s$s" --overwrite \
      --quiet --no-render > "$out/s$s.log" 2>&1 || rc=$?
  # exit 1 = criteria not met (counted below); anything else is an error worth seeing
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then echo "seed $s: skein exited $rc (see $out/s$s.log)" >&2; fi
  rm -f "$out/s$s/trajectory.csv" "$out/s$s/commands.csv" "$out/s$s/disturbances.csv" "$out/s$s/solves.csv"
  if (( (s - from + 1) % 50 == 0 )); then echo "[seeds] $variant: $((s - from + 1)) of $((to - from + 1))" >&2; fi
done
python3 "$(dirname "$0")/summarize.py" "$out" "$from" "$to"
