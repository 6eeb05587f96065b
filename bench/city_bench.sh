#!/usr/bin/env bash
# Cities of 5, 20, 50 and 200 box buildings (issue 26; docs/benchmarks.md "Cities and a thousand
# vehicles"): does a run cost what its neighbourhood costs, not what the map holds? Each city is
# `skein generate city` (seed 7) with a block 40 m long and 5 m wide per building (at least 20 m):
# the V of five crosses the same 40 m at the same density of buildings in every city, and the map
# grows sideways, away from it. Flown nominal (the file as generated) and robust
# (`controller.robust.enabled=true`). The runs are interleaved, REPS rounds of every (binary,
# city, controller), so a machine whose speed drifts slows them alike; the table gives the medians
# over the rounds of the real-time factor and the solve p99 (summary.json), the solves' median, and
# the run's verdict (the same in every round: the runs are deterministic).
#   bench/city_bench.sh [SKEIN[,SKEIN...]] [REPS]      default: build/app/skein 3
# Several binaries (comma-separated) are interleaved too: a before/after on the same minutes.
set -euo pipefail
IFS=, read -r -a bins <<< "${1:-build/app/skein}"
for k in "${!bins[@]}"; do bins[$k]=$(realpath "${bins[$k]}"); done
reps=${2:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
cities=(5 20 50 200)
for b in "${cities[@]}"; do
  width=$($py -c "print(max(20.0, 5.0 * $b))")
  "${bins[0]}" generate city --buildings "$b" --block-length-m 40 --block-width-m "$width" --seed 7 \
    --out "$tmp/city$b.yaml" >/dev/null
done
for r in $(seq "$reps"); do
  for k in "${!bins[@]}"; do
    for b in "${cities[@]}"; do
      for c in nominal robust; do
        set_robust=()
        if [ "$c" = robust ]; then set_robust=(--set controller.robust.enabled=true); fi
        "${bins[$k]}" run "$tmp/city$b.yaml" "${set_robust[@]}" --no-render --quiet --overwrite \
          --out "$tmp/run" >/dev/null
        $py - "$tmp/run/summary.json" "$k" "$b" "$c" >> "$tmp/rows.txt" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
s = d["solves"]
print(sys.argv[2], sys.argv[3], sys.argv[4], d["real_time_factor"], s["time_p99_s"] * 1e3,
      s["time_median_s"] * 1e3, s["count"], s["infeasible"], d["collisions"]["total"],
      int(d["all_targets_reached"]), d["trajectory_hash"])
EOF
      done
    done
  done
done
$py - "$tmp/rows.txt" "${bins[@]}" <<'EOF'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
bins = sys.argv[2:]
print("| binary | buildings | controller | real-time factor (median; every round) | solve p99 (ms) | solve median (ms) | solves | infeasible | collisions | targets reached | hash |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
keys = []
for r in rows:
    if tuple(r[:3]) not in keys: keys.append(tuple(r[:3]))
for k in keys:
    rs = [r for r in rows if tuple(r[:3]) == k]
    rtf = [float(r[3]) for r in rs]
    print("| %s | %s | %s | **%.1f** (%s) | %.3f | %.3f | %s | %s | %s | %s | %s |" % (
        bins[int(k[0])], k[1], k[2], statistics.median(rtf), ", ".join("%.0f" % x for x in rtf),
        statistics.median(float(r[4]) for r in rs), statistics.median(float(r[5]) for r in rs),
        rs[0][6], rs[0][7], rs[0][8], "yes" if rs[0][9] == "1" else "no", rs[0][10]))
EOF
