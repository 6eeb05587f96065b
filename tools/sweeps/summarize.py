#!/usr/bin/env python3
"""Population counts of a seed sweep (tools/sweeps/seeds.sh): runs with an FCL collision, with an
infeasible solve, with a missed target; target times; solve times. Usage: summarize.py OUT FROM TO"""
import json
import os
import statistics as st
import sys


def main():
    out, a, b = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    col = inf = miss = missing = cand = 0
    t = []  # per run, the reach times of its targets
    med, p99, worst, pen = [], [], [], 0.0
    for s in range(a, b + 1):
        p = os.path.join(out, f"s{s}", "summary.json")
        if not os.path.exists(p):
            missing += 1
            continue
        j = json.load(open(p))
        nc, ni = j["collisions"]["total"], j["solves"]["infeasible"]
        pen = max(pen, j["collisions"]["max_penetration_m"])
        med.append(j["solves"]["time_median_s"])
        p99.append(j["solves"]["time_p99_s"])
        r = [x.get("reached_s") for x in j.get("targets", [])]
        ev = os.path.join(out, f"s{s}", "events.jsonl")
        if os.path.exists(ev):
            cand += open(ev).read().count('"candidate_used"')
        col += nc > 0
        inf += ni > 0
        miss += any(x is None for x in r)
        if r and all(x is not None for x in r):
            t.append(r)
        if nc or ni or any(x is None for x in r):
            worst.append((s, nc, ni, r))
    n = b - a + 1 - missing
    print(f"{n} runs (seeds {a}-{b}{', %d without a summary' % missing if missing else ''}): "
          f"{col} with an FCL collision, {inf} with an infeasible solve, {miss} missed a target; "
          f"worst penetration {pen:.3f} m; candidate_used events {cand}")
    for k in range(len(t[0]) if t else 0):
        v = [x[k] for x in t]
        print(f"  target {k + 1}: reached median {st.median(v):.3f} s, max {max(v):.3f} s")
    if med:
        print(f"  solve time: median of the runs' medians {st.median(med) * 1e3:.3f} ms, "
              f"median of their p99 {st.median(p99) * 1e3:.3f} ms, worst p99 {max(p99) * 1e3:.2f} ms")
    for w in worst[:10]:
        print("  not clean: seed %d (%d collisions, %d infeasible, targets %s)" % w)


if __name__ == "__main__":
    main()
