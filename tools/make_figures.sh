#!/usr/bin/env bash
# Regenerates the six cases' figures in docs/images/ (docs/results.md shows them):
#   case1, case2, case6: the run's figure.png (case 6 also figure_3d.png and figure_side.png);
#   case3, case4, case5: the compare.png overlay of the file's variants.
#   tools/make_figures.sh [SKEIN]          (default build/app/skein; outputs in out/figures/)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
skein=${1:-build/app/skein}
out=out/figures
mkdir -p "$out" docs/images
for c in 1 2 6; do
  "$skein" run "scenarios/case$c.yaml" --quiet --overwrite --out "$out/case$c" > /dev/null
  cp "$out/case$c/figure.png" "docs/images/case$c.png"
done
cp "$out/case6/figure_3d.png" docs/images/case6_3d.png
cp "$out/case6/figure_side.png" docs/images/case6_side.png
for c in 3 4 5; do
  "$skein" compare "scenarios/case$c.yaml" --quiet --overwrite --out "$out/compare-case$c" > /dev/null
  cp "$out/compare-case$c/compare.png" "docs/images/case$c.png"
done
echo "docs/images/case{1..6}.png, case6_3d.png, case6_side.png regenerated (runs in $out/)"
