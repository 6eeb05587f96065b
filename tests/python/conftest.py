"""Shared helpers for the Python package's tests: the repository, the `skein` tool to compare
against (SKEIN_EXECUTABLE, set by ctest; else build/app/skein), and running it."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SKEIN = os.environ.get("SKEIN_EXECUTABLE", str(REPO / "build" / "app" / "skein"))

# summary fields measured on the wall clock (or from it): never equal between two runs
TIMING = {"wall_time_s", "real_time_factor", "cpu_time_s", "real_time_factor_cpu"}
SOLVE_TIMING = {"time_median_s", "time_p99_s", "time_max_s"}


def cli(*args):
    """Runs `skein ARGS` in the repository; returns the CompletedProcess (text)."""
    return subprocess.run([SKEIN, *map(str, args)], cwd=REPO, capture_output=True, text=True)


def cli_run(out, *args):
    """`skein run ... --no-render --quiet --out OUT`; returns summary.json as a dict."""
    r = cli("run", *args, "--no-render", "--quiet", "--out", out)
    assert r.returncode == 0, r.stdout + r.stderr
    return json.loads((pathlib.Path(out) / "summary.json").read_text())


def cli_error(*args):
    """The message `skein ARGS` prints after 'skein: error: ' (it must exit 2)."""
    r = cli(*args)
    assert r.returncode == 2, r.stdout + r.stderr
    line = [ln for ln in r.stderr.splitlines() if ln.startswith("skein: error: ")]
    assert line, r.stderr
    return line[0][len("skein: error: "):]


def without_timing(summary, drop=()):
    s = {k: v for k, v in summary.items() if k not in TIMING and k not in drop}
    s["solves"] = {k: v for k, v in s["solves"].items() if k not in SOLVE_TIMING}
    return s


@pytest.fixture(autouse=True)
def in_repo(monkeypatch):
    # scenario paths as the CLI's tests give them (relative), so the messages match too
    monkeypatch.chdir(REPO)


def fly_into_the_triangle(sim, sc, ticks=80):
    """A hand-written PD on the leader's position command, towards the inside of case 1's
    triangle; returns the lowest FCL clearance of the leader to it at the tick boundaries."""
    start = np.array(sc.start_positions_m)[:, :2]
    aim = np.array([12.0, -1.0])  # inside the triangle
    lowest = np.inf
    while sim.tick < ticks:
        s = sim.state()
        u = start.copy()
        u[0] = s.position[0, :2] + 0.8 * (aim - s.position[0, :2]) - 0.3 * s.velocity[0, :2]
        sim.set_commands(u)
        sim.step()
        lowest = min(lowest, sim.clearances()["vehicle_obstacle_m"][0, 0])
    return lowest
