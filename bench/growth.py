#!/usr/bin/python3
"""Growth figure (issue 26; docs/benchmarks.md "Cities and a thousand vehicles"): the wall time of
one controller tick (0.1 s of flight: its 40 physics steps, the ground truth, the solves, the logs)
against the number of vehicles (generated fleets of 10 ... 1000, 10 s) and against the number of
buildings (generated cities of 5 ... 200, the layout of bench/city_bench.sh), median of REPS runs
each, interleaved. Writes a PNG and prints the table.

    /usr/bin/python3 bench/growth.py [--skein build/app/skein] [--reps 3] [--threads 1]
                                     [--out docs/images/growth.png]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FLEETS = [10, 30, 100, 300, 1000]
CITIES = [5, 20, 50, 200]


def generate(skein, kind, n, path):
    if kind == "fleet":
        args = ["fleet", "--vehicles", str(n), "--duration-s", "10"]
    else:
        args = ["city", "--buildings", str(n), "--block-length-m", "40",
                "--block-width-m", str(max(20.0, 5.0 * n)), "--seed", "7"]
    subprocess.run([skein, "generate", *args, "--out", path, "--overwrite"], check=True,
                   stdout=subprocess.DEVNULL)


def run(skein, path, threads, out):
    subprocess.run([skein, "run", path, "--allow-long", "--threads", str(threads), "--no-render",
                    "--quiet", "--overwrite", "--out", out, "--set", "success.targets=[]"],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        d = json.load(f)
    ticks = d["sim_time_s"] / d["tick_s"]
    return 1e3 * d["wall_time_s"] / ticks, d["real_time_factor"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skein", default="build/app/skein")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default="docs/images/growth.png")
    a = ap.parse_args()
    skein = os.path.realpath(a.skein)
    tmp = tempfile.mkdtemp()
    cases = [("fleet", n) for n in FLEETS] + [("city", n) for n in CITIES]
    files = {}
    for kind, n in cases:
        files[(kind, n)] = os.path.join(tmp, f"{kind}{n}.yaml")
        generate(skein, kind, n, files[(kind, n)])
    ms = {c: [] for c in cases}
    rtf = {c: [] for c in cases}
    for r in range(a.reps):
        for c in cases:
            t, f = run(skein, files[c], a.threads, os.path.join(tmp, "run"))
            ms[c].append(t)
            rtf[c].append(f)
            print(f"round {r + 1}: {c[0]} {c[1]}: {t:.2f} ms per tick", file=sys.stderr)
    print("| scene | ms per tick (median; every round) | real-time factor (median) |")
    print("|---|---|---|")
    for c in cases:
        print(f"| {c[0]} of {c[1]} | **{statistics.median(ms[c]):.2f}** "
              f"({', '.join(f'{x:.2f}' for x in ms[c])}) | {statistics.median(rtf[c]):.1f} |")
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    xs = FLEETS
    ys = [statistics.median(ms[("fleet", n)]) for n in xs]
    ax[0].loglog(xs, ys, "o-", label="measured")
    ax[0].loglog(xs, [ys[0] * n / xs[0] for n in xs], "--", color="gray", label="linear in vehicles")
    ax[0].axhline(100.0, color="red", lw=0.8, label="real time (0.1 s a tick)")
    ax[0].set_xlabel("vehicles (generated fleets, formations of 10)")
    ax[0].set_ylabel("wall time per controller tick (ms)")
    ax[0].legend()
    ax[0].grid(True, which="both", alpha=0.3)
    xs = CITIES
    ys = [statistics.median(ms[("city", n)]) for n in xs]
    ax[1].semilogx(xs, ys, "o-", label="measured (5 vehicles)")
    ax[1].set_ylim(0, max(ys) * 1.3)
    ax[1].set_xlabel("buildings (generated cities, one density)")
    ax[1].set_ylabel("wall time per controller tick (ms)")
    ax[1].legend()
    ax[1].grid(True, which="both", alpha=0.3)
    fig.suptitle(f"Cost per tick, {a.threads} thread(s), median of {a.reps}")
    fig.tight_layout()
    os.makedirs(os.path.dirname(a.out) or ".", exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
