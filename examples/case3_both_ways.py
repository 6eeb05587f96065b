"""Case 3 both ways, robust and nominal controller, one table: python3 examples/case3_both_ways.py [SEED]"""
import sys

import skein

seed = int(sys.argv[1]) if len(sys.argv) > 1 else None
print(f"{'variant':<9}{'collisions':>11}{'min clearance v-o':>19}{'infeasible':>11}  targets reached at")
case3 = skein.scenarios.path("case3")  # the package's own file: runs from any folder, installed or not
for variant in skein.Scenario.variants_of(case3):
    s = skein.run(skein.Scenario.load(case3, variant=variant, seed=seed)).summary
    reached = ", ".join("missed" if t["reached_s"] is None else f"{t['reached_s']:.2f} s"
                        for t in s["targets"])
    c = s["min_clearance"]
    clear = ("" if c["vehicle_obstacle_exact"] else "> ") + f"{c['vehicle_obstacle_m']:.3f} m"
    print(f"{variant:<9}{s['collisions']['total']:>11}{clear:>19}"
          f"{s['solves']['infeasible']:>11}  {reached}   (seed {s['seed']}, hash {s['trajectory_hash']})")
