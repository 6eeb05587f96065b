"""The Python binding's overhead (docs/benchmarks.md, "Python bindings"):

  (a) skein.run from Python against `skein run` on case 2, the same work both ways (load the
      scenario, run it, write the folder without figures), wall clock, median of --repeats,
      the two interleaved so that both see the same machine load; also the simulation loop
      alone (the summary's wall_time_s) and an in-memory skein.run (out=None);
  (b) a Python PD controller flying case 1 (3 vehicles, 0.1 s ticks) through the step API:
      real-time factor = simulated time / wall time of the whole Python loop.

    PYTHONPATH=build/python python3 bench/python_bench.py [--repeats 5] [--skein build/app/skein]
"""
import argparse
import json
import os
import pathlib
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import skein

REPO = pathlib.Path(__file__).resolve().parents[1]


def pd_controller(sim, state, target=np.array([25.0, 0.0]), slots=np.array([[0, 0], [0, -1.0], [0, -2.0]])):
    p, v = state.position[:, :2], state.velocity[:, :2]
    goal = np.vstack([target, p[0] + slots[1], p[0] + slots[2]])
    step = 0.8 * (goal - p) - 0.35 * v
    n = np.linalg.norm(step, axis=1, keepdims=True)
    return p + np.where(n > 1.5, step * 1.5 / np.maximum(n, 1e-12), step)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--skein", default=str(REPO / "build" / "app" / "skein"))
    a = ap.parse_args()
    os.chdir(REPO)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="skein_python_bench_"))
    cli_wall, cli_loop, cli_cpu, py_wall, py_loop, py_cpu, mem_wall = [], [], [], [], [], [], []
    cli_loop_cpu, py_loop_cpu = [], []

    def children_cpu():
        u = resource.getrusage(resource.RUSAGE_CHILDREN)
        return u.ru_utime + u.ru_stime

    skein.run(skein.Scenario.load("scenarios/case2.yaml"))  # warm: page cache, first numpy use
    for _ in range(a.repeats):
        t0, c0 = time.perf_counter(), children_cpu()
        subprocess.run([a.skein, "run", "scenarios/case2.yaml", "--no-render", "--quiet",
                        "--overwrite", "--out", str(tmp / "cli")], check=True,
                       stdout=subprocess.DEVNULL)
        cli_wall.append(time.perf_counter() - t0)
        cli_cpu.append(children_cpu() - c0)
        summary = json.loads((tmp / "cli" / "summary.json").read_text())
        cli_loop.append(summary["wall_time_s"])
        cli_loop_cpu.append(summary["cpu_time_s"])
        t0, c0 = time.perf_counter(), time.process_time()
        r = skein.run(skein.Scenario.load("scenarios/case2.yaml"), out=tmp / "py", overwrite=True,
                      render=False)
        py_wall.append(time.perf_counter() - t0)
        py_cpu.append(time.process_time() - c0)
        py_loop.append(r.summary["wall_time_s"])
        py_loop_cpu.append(r.summary["cpu_time_s"])
        t0 = time.perf_counter()
        skein.run(skein.Scenario.load("scenarios/case2.yaml"))
        mem_wall.append(time.perf_counter() - t0)
    med = statistics.median
    print(f"(a) case 2, median of {a.repeats}, wall clock:")
    print(f"    skein run (process: start, load, run, files)   {med(cli_wall):.3f} s wall, {med(cli_cpu):.3f} s CPU   (loop {med(cli_loop):.3f} s wall, {med(cli_loop_cpu):.3f} s CPU)")
    print(f"    skein.run(out=...) (load, run, files)           {med(py_wall):.3f} s wall, {med(py_cpu):.3f} s CPU   (loop {med(py_loop):.3f} s wall, {med(py_loop_cpu):.3f} s CPU)")
    print(f"    Python against the CLI: wall {100 * (med(py_wall) / med(cli_wall) - 1):+.1f} %, CPU "
          f"{100 * (med(py_cpu) / med(cli_cpu) - 1):+.1f} %; the simulation loop alone: wall "
          f"{100 * (med(py_loop) / med(cli_loop) - 1):+.1f} %, CPU {100 * (med(py_loop_cpu) / med(cli_loop_cpu) - 1):+.1f} %")
    print(f"    skein.run(out=None) (load, run, in memory)      {med(mem_wall):.3f} s")

    sc = skein.Scenario.load("scenarios/case1.yaml")
    rtf, rtf_cpu, per_tick = [], [], []
    for _ in range(a.repeats):
        sim = skein.Simulation(sc)
        t0, c0 = time.perf_counter(), time.process_time()
        while not sim.done:
            sim.set_commands(pd_controller(sim, sim.state()))
            sim.step()
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        rtf.append(sc.duration_s / wall)
        rtf_cpu.append(sc.duration_s / cpu)
        per_tick.append(wall / sc.ticks)
    print(f"(b) case 1 ({len(sc.vehicles)} vehicles, {sc.tick_s:g} s ticks, {sc.ticks} ticks) flown by a Python PD "
          f"controller through the step API, median of {a.repeats}:")
    print(f"    real-time factor {med(rtf):.0f}x wall, {med(rtf_cpu):.0f}x CPU   ({1e3 * med(per_tick):.3f} ms wall a tick: state, PD in numpy, set_commands, step)")
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}; python {sys.version.split()[0]}")


if __name__ == "__main__":
    main()
