#!/usr/bin/env bash
# skein sweep's throughput (issue: overhead <= 5 % over back-to-back `skein run`, >= 1.8x with 2
# workers on 2 cores). Each repetition times, on the same N runs of one variant:
#   A  back-to-back `skein run` commands (exactly the argv the sweep gives its children)
#   B  `skein sweep --jobs 1`
#   C  `skein sweep --jobs 2`
# and prints, per phase, runs/s of wall time and CPU seconds per run (user + system, children
# included: on a shared machine CPU time is the steadier measure of overhead), then the medians over
# the repetitions: overhead = B/A - 1 (wall and CPU) and speed-up = wall B / wall C.
#   bench/sweep_throughput.sh [SKEIN] [SCENARIO] [VARIANT] [N] [REPS]
#   default: build/app/skein scenarios/case3.yaml robust 40 5 (VARIANT base: a file without variants)
set -euo pipefail
skein=$(realpath "${1:-build/app/skein}")
file=${2:-scenarios/case3.yaml}
variant=${3:-robust}
n=${4:-40}
reps=${5:-5}
vflag="--variant $variant"
[ "$variant" = base ] && vflag=""   # a file without variants: `base` in the sweep, nothing for run
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
calc() { awk "BEGIN { print $1 }"; }
# timed CMD...: runs CMD, leaves "wall cpu" (seconds) in $timed_out
timed() {
  /usr/bin/time -o "$tmp/t" -f "%e %U %S" "$@" > /dev/null
  timed_out=$(awk '{ print $1, $2 + $3 }' "$tmp/t")
}
declare -a AW AC BW BC CW CC
for r in $(seq 1 "$reps"); do
  timed bash -c "for s in \$(seq 1 $n); do '$skein' run '$file' $vflag --seed \$s --out '$tmp/a' \
    --overwrite --quiet --no-render --threads 1 > /dev/null; done"
  read -r aw ac <<< "$timed_out"
  timed "$skein" sweep "$file" --variants "$variant" --seeds "1..$n" --jobs 1 --quiet --no-plots \
    --keep-runs none --out "$tmp/b$r"
  read -r bw bc <<< "$timed_out"
  timed "$skein" sweep "$file" --variants "$variant" --seeds "1..$n" --jobs 2 --quiet --no-plots \
    --keep-runs none --out "$tmp/c$r"
  read -r cw cc <<< "$timed_out"
  cmp -s "$tmp/b$r/sweep.csv" "$tmp/c$r/sweep.csv" || { echo "sweep.csv differs between --jobs 1 and 2" >&2; exit 1; }
  AW+=("$aw"); AC+=("$ac"); BW+=("$bw"); BC+=("$bc"); CW+=("$cw"); CC+=("$cc")
  printf 'rep %d (load %s): back-to-back %.3f runs/s %.3f CPU s/run; sweep --jobs 1 %.3f runs/s %.3f CPU s/run; --jobs 2 %.3f runs/s %.3f CPU s/run\n' \
    "$r" "$(cut -d' ' -f1 /proc/loadavg)" "$(calc "$n / $aw")" "$(calc "$ac / $n")" \
    "$(calc "$n / $bw")" "$(calc "$bc / $n")" "$(calc "$n / $cw")" "$(calc "$cc / $n")"
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
aw=$(median "${AW[@]}"); ac=$(median "${AC[@]}"); bw=$(median "${BW[@]}"); bc=$(median "${BC[@]}")
cw=$(median "${CW[@]}")
printf 'medians over %d reps of %d runs (%s %s): wall back-to-back %.2f s, sweep --jobs 1 %.2f s, --jobs 2 %.2f s; CPU back-to-back %.2f s, sweep --jobs 1 %.2f s\n' \
  "$reps" "$n" "$file" "$variant" "$aw" "$bw" "$cw" "$ac" "$bc"
printf 'sweep overhead over back-to-back runs: wall %+.1f %%, CPU %+.1f %%; speed-up with 2 workers: %.2fx\n' \
  "$(calc "($bw / $aw - 1) * 100")" "$(calc "($bc / $ac - 1) * 100")" "$(calc "$bw / $cw")"
