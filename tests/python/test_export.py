"""`skein export --format crazyswarm2` round trip (docs/export.md): a short real run of case 2 (8 s),
exported, read back the way Crazyswarm2 reads a trajectory file
(crazyflie_py/uav_trajectory.py: np.loadtxt(delimiter=",", skiprows=1, usecols=range(33)), one
row per piece: duration, then 8 coefficients each of x, y, z, yaw, lowest power first), evaluated
here with the test's own Horner scheme and compared with trajectory.csv: within the tolerance at
every sample, continuous at every joint, the speeds in export.json what the polynomials give."""

import csv
import json
import pathlib

import numpy as np
import pytest

from conftest import cli

TOLERANCE_M = 0.02


def load_pieces(path):
    data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=range(33), ndmin=2)
    return data[:, 0], data[:, 1:33].reshape(-1, 4, 8)  # durations, [piece, axis, power]


def horner(c, t, order=0):
    """d^order/dt^order of c[0] + c[1] t + ... at t (the test's own evaluation)."""
    c = np.array(c, dtype=float)
    for _ in range(order):
        c = c[1:] * np.arange(1, len(c))
    v = 0.0
    for a in c[::-1]:
        v = v * t + a
    return v


def evaluate(durations, coeffs, t, order=0):
    """As Trajectory.eval: the first piece whose end is at or after t."""
    start = 0.0
    for i, d in enumerate(durations):
        if t <= start + d or i == len(durations) - 1:
            return np.array([horner(coeffs[i, a], t - start, order) for a in range(3)])
        start += d
    raise AssertionError("unreachable")


@pytest.fixture(scope="module")
def case2_export(tmp_path_factory):
    out = tmp_path_factory.mktemp("export") / "case2"
    # 8 s: the split at 6 s included; the targets' deadlines (30 s) dropped with the rest
    r = cli("run", "scenarios/case2.yaml", "--set", "duration_s=8", "--set", "success.targets=[]",
            "--no-render", "--quiet", "--out", out)
    assert r.returncode == 0, r.stdout + r.stderr
    r = cli("export", out, "--format", "crazyswarm2", "--tolerance-m", TOLERANCE_M,
            "--allow-over-limits")
    assert r.returncode == 0, r.stdout + r.stderr
    return out


def flown(run):
    paths = {}
    with open(run / "trajectory.csv", newline="") as f:
        for row in csv.DictReader(f):
            paths.setdefault(row["name"], []).append(
                (float(row["time_s"]), float(row["x_m"]), float(row["y_m"]), float(row["z_m"])))
    return {k: np.array(v) for k, v in paths.items()}


def test_the_polynomials_reproduce_the_flown_path_within_the_tolerance(case2_export):
    exp = case2_export / "export" / "crazyswarm2-flown"
    report = json.loads((exp / "export.json").read_text())
    paths = flown(case2_export)
    assert set(paths) == {"leader", "wingman1", "wingman2", "wingman3", "wingman4"}
    assert [v["name"] for v in report["vehicles"]] == list(paths)
    for v in report["vehicles"]:
        durations, coeffs = load_pieces(exp / v["file"])
        assert len(durations) == v["pieces"]
        path = paths[v["name"]]
        assert durations.sum() == pytest.approx(path[-1, 0] - path[0, 0], abs=1e-9)
        dev = max(np.linalg.norm(evaluate(durations, coeffs, t - path[0, 0]) - p)
                  for t, *p in path)
        assert dev <= TOLERANCE_M
        assert dev == pytest.approx(v["max_deviation_m"], abs=1e-9)
        assert np.all(coeffs[:, 3, :] == 0.0)  # yaw 0
        # the planar run flies at its altitude: z within the tolerance of 1 m
        assert np.all(np.abs(path[:, 3] - 1.0) < 0.05)


def test_position_velocity_acceleration_and_jerk_are_continuous_at_every_joint(case2_export):
    exp = case2_export / "export" / "crazyswarm2-flown"
    for f in sorted(exp.glob("*.csv")):
        durations, coeffs = load_pieces(f)
        assert len(durations) >= 2, f  # 8 s of case 2 is more than one piece
        for i in range(len(durations) - 1):
            for order in range(4):
                left = np.array([horner(coeffs[i, a], durations[i], order) for a in range(3)])
                right = np.array([horner(coeffs[i + 1, a], 0.0, order) for a in range(3)])
                assert np.allclose(left, right, rtol=1e-7, atol=1e-7), (f.name, i, order)


def test_the_reported_speed_is_the_polynomials(case2_export):
    exp = case2_export / "export" / "crazyswarm2-flown"
    report = json.loads((exp / "export.json").read_text())
    for v in report["vehicles"]:
        durations, coeffs = load_pieces(exp / v["file"])
        ts = np.linspace(0.0, durations.sum(), 4001)
        speeds = np.array([np.abs(evaluate(durations, coeffs, t, 1)).max() for t in ts])
        # the exact maximum is at least the sampled one and close to it
        assert v["max_axis_speed_mps"]["value"] >= speeds.max() - 1e-9
        assert v["max_axis_speed_mps"]["value"] == pytest.approx(speeds.max(), abs=1e-3)


def test_a_truncated_trajectory_is_refused_naming_the_file_and_writes_nothing(tmp_path,
                                                                             case2_export):
    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text((case2_export / "summary.json").read_text())
    text = (case2_export / "trajectory.csv").read_text()
    (run / "trajectory.csv").write_text(text[: len(text) // 2])
    r = cli("export", run, "--format", "crazyswarm2")
    assert r.returncode == 2, r.stdout + r.stderr
    assert "trajectory.csv line " in r.stderr and "the line is cut short" in r.stderr, r.stderr
    assert not (run / "export").exists()
