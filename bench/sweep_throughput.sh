#!/usr/bin/env bash
# skein sweep's throughput (issue: overhead <= 5 % over back-to-back `skein run`, >= 1.8x with 2
# workers on 2 cores). Each repetition times, on the same N runs of one variant:
#   A  back-to-back `skein run` commands (exactly the argv the sweep gives its children)
#   B  `skein sweep --jobs 1`
#   C  `skein sweep --jobs 2`
# and prints runs/s of each, the medians over the repetitions, overhead = A/B - 1 and speed-up = B/C.
#   bench/sweep_throughput.sh [SKEIN] [SCENARIO] [VARIANT] [N] [REPS]
#   default: build/app/skein scenarios/case3.yaml robust 40 5 (VARIANT base: a file without variants)
set -euo pipefail
skein=${1:-build/app/skein}
file=${2:-scenarios/case3.yaml}
variant=${3:-robust}
n=${4:-40}
reps=${5:-5}
vflag=(--variant "$variant")
[ "$variant" = base ] && vflag=()   # a file without variants: `base` in the sweep, nothing for run
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
now() { date +%s.%N; }
calc() { awk "BEGIN { print $1 }"; }
declare -a A B C
for r in $(seq 1 "$reps"); do
  t0=$(now)
  for s in $(seq 1 "$n"); do
    "$skein" run "$file" "${vflag[@]}" --seed "$s" --out "$tmp/a/$s" --overwrite --quiet \
      --no-render --threads 1 > /dev/null
    rm -rf "$tmp/a/$s"
  done
  t1=$(now)
  "$skein" sweep "$file" --variants "$variant" --seeds "1..$n" --jobs 1 --quiet --no-plots \
    --keep-runs none --out "$tmp/b$r" > /dev/null
  t2=$(now)
  "$skein" sweep "$file" --variants "$variant" --seeds "1..$n" --jobs 2 --quiet --no-plots \
    --keep-runs none --out "$tmp/c$r" > /dev/null
  t3=$(now)
  cmp -s "$tmp/b$r/sweep.csv" "$tmp/c$r/sweep.csv" || { echo "sweep.csv differs between --jobs 1 and 2" >&2; exit 1; }
  A+=("$(calc "$n / ($t1 - $t0)")")
  B+=("$(calc "$n / ($t2 - $t1)")")
  C+=("$(calc "$n / ($t3 - $t2)")")
  printf 'rep %d: back-to-back %.3f runs/s, sweep --jobs 1 %.3f runs/s, --jobs 2 %.3f runs/s (load %s)\n' \
    "$r" "${A[-1]}" "${B[-1]}" "${C[-1]}" "$(cut -d' ' -f1 /proc/loadavg)"
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
ma=$(median "${A[@]}"); mb=$(median "${B[@]}"); mc=$(median "${C[@]}")
printf 'median over %d reps of %d runs (%s %s): back-to-back %.3f, sweep --jobs 1 %.3f, --jobs 2 %.3f runs/s\n' \
  "$reps" "$n" "$file" "$variant" "$ma" "$mb" "$mc"
printf 'sweep overhead over back-to-back runs: %+.1f %%; speed-up with 2 workers: %.2fx\n' \
  "$(calc "($ma / $mb - 1) * 100")" "$(calc "$mc / $mb")"
