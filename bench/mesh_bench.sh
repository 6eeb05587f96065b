#!/usr/bin/env bash
# Large meshes (issue 24; docs/benchmarks.md "Large meshes"). For convex spheres of 1 k, 10 k,
# 100 k and 1 M triangles and a 100 k-triangle torus (non-convex, one body: as the default flies it,
# 32 convex pieces that contain it, and as `pieces: hull`), each in place
# of case 6's cube1 (scale 2: a ~2 m ellipsoid), REPS times each:
#   check  `skein check` wall time and peak memory (max RSS of skein or its mesh reader process)
#   run    `skein run --no-render`: wall time, real-time factor, solve p99
# and the same run with the original cube, then the medians. The meshes come from
# tools/meshes/make_meshes.py (deterministic; numpy + scipy).
#   bench/mesh_bench.sh [SKEIN] [REPS]      default: build/app/skein 3
set -euo pipefail
skein=$(realpath "${1:-build/app/skein}")
reps=${2:-3}
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
for f in 1000 10000 100000 1000000; do $py "$root/tools/meshes/make_meshes.py" sphere $f "$tmp/sphere$f.stl" >/dev/null; done
$py "$root/tools/meshes/make_meshes.py" torus 100000 "$tmp/torus100000.stl" >/dev/null
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
printf '| mesh | triangles | check wall (s) | check peak memory (MB) | run wall (s) | real-time factor | solve p99 (ms) |\n|---|---|---|---|---|---|---|\n'
for row in cube sphere1000 sphere10000 sphere100000 sphere1000000 torus100000 torus100000:hull; do
  m=${row%%:*}
  set_mesh=()
  tris="12"
  if [ "$m" != cube ]; then
    set_mesh=(--set "obstacles.0.mesh=$tmp/$m.stl")
    tris=$(( ( $(stat -c %s "$tmp/$m.stl") - 84 ) / 50 ))
  fi
  # the torus twice: as the default flies it (no exact decomposition within max_pieces 32: 32
  # convex pieces that contain it, docs/geometry.md "Approximate decomposition") and as its hull
  if [ "$row" = torus100000:hull ]; then set_mesh+=(--set obstacles.0.pieces=hull); fi
  cw=() cm=() rw=() rt=() p99=()
  for _ in $(seq "$reps"); do
    /usr/bin/time -f "%e %M" -o "$tmp/t" "$skein" check "$root/scenarios/case6.yaml" "${set_mesh[@]}" >/dev/null
    read -r w k < "$tmp/t"; cw+=("$w"); cm+=("$(( k / 1024 ))")
    /usr/bin/time -f "%e %M" -o "$tmp/t" "$skein" run "$root/scenarios/case6.yaml" "${set_mesh[@]}" \
      --no-render --quiet --overwrite --out "$tmp/out" > "$tmp/run.txt"
    read -r w k < "$tmp/t"; rw+=("$w")
    rt+=("$(grep -oE '\(([0-9.]+)x real time' "$tmp/run.txt" | grep -oE '[0-9.]+')")
    p99+=("$(grep -oE 'p99 [0-9.]+ ms' "$tmp/run.txt" | awk '{print $2}')")
  done
  printf '| %s | %s | %s | %s | %s | %s | %s |\n' "$row" "$tris" \
    "$(printf '%s\n' "${cw[@]}" | median)" "$(printf '%s\n' "${cm[@]}" | median)" \
    "$(printf '%s\n' "${rw[@]}" | median)" "$(printf '%s\n' "${rt[@]}" | median)" \
    "$(printf '%s\n' "${p99[@]}" | median)"
done
