"""skein.run is `skein run`: the same trajectory hash and summary, the same files, and the logs
as arrays equal to the CSVs."""

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import skein
from conftest import cli_run, without_timing


@pytest.mark.parametrize("args", [("scenarios/case2.yaml",),
                                  ("scenarios/case3.yaml", "--variant", "robust", "--seed", "5")])
def test_in_memory_run_is_the_cli_run(tmp_path, args):
    ref = cli_run(tmp_path / "cli", *args)
    variant = args[2] if len(args) > 2 else None
    seed = int(args[4]) if len(args) > 4 else None
    r = skein.run(skein.Scenario.load(args[0], variant=variant, seed=seed))
    assert r.out_dir is None
    assert r.trajectory_hash == ref["trajectory_hash"]
    assert without_timing(r.summary) == without_timing(ref)


def test_run_into_a_folder_writes_the_cli_files(tmp_path):
    args = ("scenarios/case3.yaml", "--variant", "nominal", "--seed", "7")
    cli_run(tmp_path / "cli", *args)
    sc = skein.Scenario.load("scenarios/case3.yaml", variant="nominal", seed=7)
    r = skein.run(sc, out=tmp_path / "py", render=False)
    assert r.out_dir == tmp_path / "py"
    # byte for byte, except solves.csv (solve times are wall clock)
    for f in ("trajectory.csv", "commands.csv", "disturbances.csv", "events.jsonl", "scenario.txt",
              "clearances.csv"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    assert json.loads((tmp_path / "py" / "summary.json").read_text()) == r.summary


def test_logs_are_arrays_equal_to_the_csv_files(tmp_path):
    sc = skein.Scenario.load("scenarios/case3.yaml", variant="robust", seed=3)
    r = skein.run(sc, out=tmp_path / "o", render=False)
    n = len(sc.vehicles)
    traj = np.loadtxt(tmp_path / "o" / "trajectory.csv", delimiter=",", skiprows=1,
                      usecols=range(4, 17))
    assert r.trajectory.state.shape == (len(traj) // n, n, 13)
    assert np.array_equal(r.trajectory.state.reshape(-1, 13), traj)  # %.17g round-trips
    assert np.array_equal(r.trajectory.position, r.trajectory.state[:, :, 0:3])
    assert r.trajectory.position.base is not None, "a view, not a copy"
    assert r.trajectory.step[-1] == sc.total_steps
    cmds = np.loadtxt(tmp_path / "o" / "commands.csv", delimiter=",", skiprows=1,
                      usecols=(0, 2, 4, 5, 6), ndmin=2)
    assert np.array_equal(r.commands["tick"], cmds[:, 0])
    assert np.array_equal(r.commands["vehicle"], cmds[:, 1])
    assert np.array_equal(r.commands["command_m"], cmds[:, 2:5])
    kicks = np.loadtxt(tmp_path / "o" / "disturbances.csv", delimiter=",", skiprows=1,
                       usecols=(0, 2, 4, 5, 6), ndmin=2)
    assert len(kicks) > 0
    assert np.array_equal(r.kicks["kick_m"], kicks[:, 2:5])
    events = [json.loads(line) for line in (tmp_path / "o" / "events.jsonl").read_text().splitlines()]
    assert r.events == events
    assert len(r.solves["tick"]) == r.summary["solves"]["count"] == len(r.solves["status"])
    assert set(r.solves["status"]) <= {"optimal", "node_limit", "node_limit_no_feasible",
                                       "infeasible", "error"}


def test_scenario_fields_and_check():
    sc = skein.Scenario.load("scenarios/case1.yaml", overrides={"controller.horizon": 4})
    assert sc.name == "case1" and sc.dims == 2 and sc.vehicles == ["leader", "wingman1", "wingman2"]
    assert sc.overrides == ["controller.horizon=4"]
    assert sc.ticks == 200 and sc.tick_s == pytest.approx(0.1)
    assert sc.targets[0]["vehicle"] == "leader"
    assert "OK: scenarios/case1.yaml and its 0 variant(s) are valid" in sc.check()
    assert "case3" in repr(skein.Scenario.load("scenarios/case3.yaml", variant="robust"))
    assert skein.Scenario.variants_of("scenarios/case3.yaml") == ["robust", "nominal"]


def test_the_gil_is_released_while_a_run_goes_on():
    sc = skein.Scenario.load("scenarios/case3.yaml", variant="robust", seed=2)
    done = threading.Event()
    wall = {}

    def work():
        t0 = time.perf_counter()
        skein.run(sc)
        wall["s"] = time.perf_counter() - t0
        done.set()

    t = threading.Thread(target=work)
    last, gap = time.perf_counter(), 0.0
    t.start()
    while not done.is_set():  # this thread keeps running Python while the other one runs C++
        now = time.perf_counter()
        gap, last = max(gap, now - last), now
        time.sleep(0.001)
    t.join()
    assert gap < 0.5 * wall["s"], (gap, wall["s"])


def test_ctrl_c_stops_a_run_and_keeps_its_outputs(tmp_path):
    sc = skein.Scenario.load("scenarios/case2.yaml")
    timer = threading.Timer(0.05, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        skein.run(sc, out=tmp_path / "o", render=False)
    timer.join()
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["interrupted"] is True
    assert 0 < summary["sim_time_s"] < sc.duration_s


def _uv_sphere_stl(path, rings, segments):
    """A convex UV sphere (radius 0.5 m) as a binary STL: about 2 rings x segments triangles."""
    import numpy as np
    th = np.pi * np.arange(1, rings) / rings
    ph = 2 * np.pi * np.arange(segments) / segments
    T, P = np.meshgrid(th, ph, indexing="ij")
    ring = 0.5 * np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1)
    v = np.concatenate([[[0, 0, 0.5]], ring.reshape(-1, 3), [[0, 0, -0.5]]]).astype(np.float32)
    at = lambda i, j: 1 + (i - 1) * segments + (j % segments)
    j = np.arange(segments)
    tris = [np.stack([np.zeros(segments, int), at(1, j), at(1, j + 1)], 1),
            np.stack([np.full(segments, len(v) - 1), at(rings - 1, j + 1), at(rings - 1, j)], 1)]
    for i in range(1, rings - 1):
        tris.append(np.stack([at(i, j), at(i + 1, j), at(i + 1, j + 1)], 1))
        tris.append(np.stack([at(i, j), at(i + 1, j + 1), at(i, j + 1)], 1))
    t = np.concatenate(tris)
    rec = np.zeros(len(t), dtype=[("n", "<f4", 3), ("c", "<f4", (3, 3)), ("a", "<u2")])
    rec["c"] = v[t]
    with open(path, "wb") as f:
        f.write(b" " * 80 + np.uint32(len(t)).tobytes() + rec.tobytes())


def test_ctrl_c_stops_a_large_mesh_load_promptly(tmp_path):
    big = tmp_path / "big.stl"
    _uv_sphere_stl(big, 500, 1000)  # ~1 M triangles: seconds to load
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        skein.Scenario.load("scenarios/case6.yaml", overrides=[f"obstacles.0.mesh={big}"])
    took = time.perf_counter() - t0
    timer.join()
    assert took < 0.5 + 1.0, took  # within a second of the signal
