#!/usr/bin/env python3
"""Solve-time figures of whole `skein run`s (docs/benchmarks.md, 2026-12-16).

    bench/run_sweep.py [--skein build/app/skein] [--threads T] SCENARIO[:VARIANT] [--set k=v ...]
                       [--sweep key=v1,v2,...]

Runs the scenario headless once per value of the swept key (or once), then reads solves.csv,
events.jsonl and summary.json of each run and prints one row: solves, per-update solve time
(solve_time_s) median / p99 / max, update (build + solve) median / p99, nodes median / p99 /
max, infeasible and node-limit solves, candidate_used events (the shifted previous plan flown because the search found no
point), collisions, real-time factor. Times are wall clock inside the run (the machine's load
counts): measure on a quiet machine and repeat.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile


def quantile(v, q):
    if not v:
        return float("nan")
    v = sorted(v)
    return v[min(len(v) - 1, int(q * len(v)))]


def one_run(skein, scenario, variant, sets, threads, out):
    cmd = [skein, "run", scenario, "--no-render", "--quiet", "--overwrite", "--out", out,
           "--threads", str(threads)]
    if variant:
        cmd += ["--variant", variant]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed: %s\n%s%s" % (" ".join(cmd), r.stdout, r.stderr))
    solve, build, nodes = [], [], []
    with open(os.path.join(out, "solves.csv")) as f:
        for row in csv.DictReader(f):
            solve.append(float(row["solve_time_s"]))
            build.append(float(row["build_time_s"]))
            nodes.append(int(row["nodes"]))
    cand = 0
    with open(os.path.join(out, "events.jsonl")) as f:
        for line in f:
            if '"candidate_used"' in line:
                cand += 1
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    return solve, build, nodes, cand, summary


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario")
    ap.add_argument("--skein", default="build/app/skein")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--sweep", default="")
    a = ap.parse_args()
    scenario, _, variant = a.scenario.partition(":")
    values = [None]
    key = None
    if a.sweep:
        key, _, vals = a.sweep.partition("=")
        values = vals.split(",")
    print("| run | solves | solve p50 / p99 / max (ms) | update (build + solve) p50 / p99 (ms) "
          "| nodes p50 / p99 / max | infeasible / node limit | candidate used | collisions "
          "| success | RTF |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for v in values:
            sets = list(a.set) + ([key + "=" + v] if key else [])
            solve, build, nodes, cand, s = one_run(a.skein, scenario, variant, sets, a.threads,
                                                   os.path.join(tmp, "run"))
            label = os.path.basename(scenario) + (":" + variant if variant else "") + \
                (" " + key + "=" + v if key else "")
            upd = [a + b for a, b in zip(solve, build)]
            print("| %s | %d | %.3f / %.3f / %.3f | %.3f / %.3f | %d / %d / %d | %d / %d | %d "
                  "| %d | %s | %.1f |" % (
                      label, len(solve), 1e3 * quantile(solve, 0.5), 1e3 * quantile(solve, 0.99),
                      1e3 * max(solve), 1e3 * quantile(upd, 0.5), 1e3 * quantile(upd, 0.99),
                      quantile(nodes, 0.5), quantile(nodes, 0.99), max(nodes),
                      s["solves"]["infeasible"], s["solves"]["node_limit"], cand,
                      s["collisions"]["total"], s["success"], s["real_time_factor"]))
            sys.stdout.flush()


if __name__ == "__main__":
    main()
