#!/usr/bin/env bash
# Cities of 5, 20, 50 and 200 box buildings (issue 26; docs/benchmarks.md "Cities"): does a run cost
# what its neighbourhood costs, not what the map holds? Each city is `skein generate city` at one
# building density (a block 40 m wide and 2.5 m long per building, at least 20 m; seed 7), flown
# by a V of five, nominal (the file as generated) and robust (`controller.robust.enabled=true`).
# The runs are interleaved, REPS rounds of every (city, controller), so a machine whose speed drifts
# slows them alike; the table gives, per city and controller, the medians over the rounds of the
# real-time factor and the solve p99 (summary.json), the solves' median, and the run's verdict
# (collisions, targets reached: the same in every round, the runs are deterministic).
#   bench/city_bench.sh [SKEIN] [REPS]      default: build/app/skein 3
set -euo pipefail
skein=$(realpath "${1:-build/app/skein}")
reps=${2:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
cities=(5 20 50 200)
for b in "${cities[@]}"; do
  length=$($py -c "print(max(20.0, 2.5 * $b))")
  "$skein" generate city --buildings "$b" --block-length-m "$length" --block-width-m 40 --seed 7 \
    --out "$tmp/city$b.yaml" >/dev/null
done
for r in $(seq "$reps"); do
  for b in "${cities[@]}"; do
    for c in nominal robust; do
      set_robust=()
      if [ "$c" = robust ]; then set_robust=(--set controller.robust.enabled=true); fi
      "$skein" run "$tmp/city$b.yaml" "${set_robust[@]}" --no-render --quiet --overwrite \
        --out "$tmp/run" >/dev/null
      $py - "$tmp/run/summary.json" "$b" "$c" >> "$tmp/rows.txt" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
s = d["solves"]
print(sys.argv[2], sys.argv[3], d["real_time_factor"], s["time_p99_s"] * 1e3, s["time_median_s"] * 1e3,
      s["count"], s["infeasible"], d["collisions"]["total"], int(d["all_targets_reached"]), d["sim_time_s"])
EOF
    done
  done
done
$py - "$tmp/rows.txt" <<'EOF'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
print("| buildings | controller | simulated (s) | real-time factor (median; every round) | solve p99 (ms) | solve median (ms) | solves | infeasible | collisions | targets reached |")
print("|---|---|---|---|---|---|---|---|---|---|")
keys = []
for r in rows:
    if (r[0], r[1]) not in keys: keys.append((r[0], r[1]))
for k in keys:
    rs = [r for r in rows if (r[0], r[1]) == k]
    rtf = [float(r[2]) for r in rs]
    print("| %s | %s | %s | **%.1f** (%s) | %.3f | %.3f | %s | %s | %s | %s |" % (
        k[0], k[1], rs[0][9], statistics.median(rtf), ", ".join("%.0f" % x for x in rtf),
        statistics.median(float(r[3]) for r in rs), statistics.median(float(r[4]) for r in rs),
        rs[0][5], rs[0][6], rs[0][7], "yes" if rs[0][8] == "1" else "no"))
EOF
