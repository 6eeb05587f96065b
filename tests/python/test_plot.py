"""skein.plot and `skein plot`: the time-series plots of a run folder. The images exist and are
not empty, the numbers they draw agree with the run's summary.json (computed by the C++ side from
every physics step, not from the plotted samples), crashes are marked, and bad folders are refused
with a message naming the file, never a traceback."""

import json
import shutil

import numpy as np
import pytest

import skein
from skein import plot
from conftest import cli, cli_run, fly_into_the_triangle

PNG = b"\x89PNG\r\n\x1a\n"


# whole runs (under a second each): a shortened case 3 would lose its timeline and deadlines

@pytest.fixture(scope="module")
def case3_run(tmp_path_factory):
    """Case 3, robust: two vehicles past two walls, kicks, a summary with tightening."""
    out = tmp_path_factory.mktemp("c3") / "run"
    cli_run(out, "scenarios/case3.yaml", "--variant", "robust")
    return out


@pytest.fixture(scope="module")
def case3_nominal_run(tmp_path_factory):
    """Case 3, nominal: the leader passes 0.14 m from wall 1, so FCL's minima are exact."""
    out = tmp_path_factory.mktemp("c3n") / "run"
    cli_run(out, "scenarios/case3.yaml", "--variant", "nominal")
    return out


@pytest.fixture(scope="module")
def case6_run(tmp_path_factory):
    """Case 6, 3D: a V of three past cubes."""
    out = tmp_path_factory.mktemp("c6") / "run"
    cli_run(out, "scenarios/case6.yaml")
    return out


def check_outputs(out, fmt="png"):
    for name in plot.PLOTS:
        f = out / f"{name}.{fmt}"
        assert f.exists(), f
        assert f.stat().st_size > 15000, f"{f}: {f.stat().st_size} bytes"
        if fmt == "png":
            assert f.read_bytes()[:8] == PNG, f
    page = (out / "index.html").read_text()
    for name in plot.PLOTS:
        assert f'src="{name}.{fmt}"' in page
    return page


def sample_interval_s(run):
    return float(np.diff(run.time_s).max())


def test_case3_plots_and_index(case3_run, capsys):
    assert plot.main([str(case3_run)]) == 0
    written = capsys.readouterr().out.split()
    assert written[-1] == str(case3_run / "plots" / "index.html")
    page = check_outputs(case3_run / "plots")
    summary = json.loads((case3_run / "summary.json").read_text())
    # the summary table is the run's
    assert summary["trajectory_hash"] in page
    assert "case3 [robust]" in page
    assert f"{summary['solves']['count']} ({summary['solves']['infeasible']})" in page


@pytest.mark.parametrize("which", ["case3_nominal_run", "case6_run"])
def test_clearance_data_agrees_with_the_summary(which, request):
    run = plot.load_run(request.getfixturevalue(which))
    s = run.summary
    d = plot.clearance_data(run)
    # FCL's minimum over every physics step is at most the minimum over the samples, and the
    # clearance is 1-Lipschitz in the position: the samples miss it by at most speed x interval
    speed = np.linalg.norm(run.velocity_mps, axis=2).max()
    tol = speed * sample_interval_s(run) + 1e-9
    # (a minimum that is not exact is a lower bound: the pair never came within FCL's cutoff)
    mc = s["min_clearance"]
    assert mc["vehicle_obstacle_exact"], "the cases pass close by an obstacle"
    assert mc["vehicle_obstacle_m"] - 1e-9 <= d["min_obstacle_m"] <= mc["vehicle_obstacle_m"] + tol
    assert d["min_vehicle_m"] >= mc["vehicle_vehicle_m"] - 1e-9
    if mc["vehicle_vehicle_exact"]:
        assert d["min_vehicle_m"] <= mc["vehicle_vehicle_m"] + 2 * tol
    # and pair by pair (exact pairs within the tolerance; the others are lower bounds)
    checked = 0
    for p in s["min_clearance"]["pairs"]:
        i = run.vehicles.index(p["a"])
        if p["b"] in run.obstacles:
            plotted = np.nanmin(d["obstacle_m"][i][:, run.obstacles.index(p["b"])])
        else:
            j = run.vehicles.index(p["b"])
            sel = d["nearest_vehicle"][i] == j
            plotted = d["nearest_m"][i][sel].min() if sel.any() else np.inf
        assert plotted >= p["min_clearance_m"] - 1e-9, p
        if p["exact"]:
            assert plotted <= p["min_clearance_m"] + 2 * tol, (p, plotted)
            checked += 1
    assert checked >= 2, "exact pairs to compare"


def test_clearance_margins_are_the_summary_tightening(case3_run):
    run = plot.load_run(case3_run)
    s = run.summary
    d = plot.clearance_data(run)
    t = {x["vehicle"]: x for x in s["tightening"]}
    for i, name in enumerate(run.vehicles):
        want = [s["vehicles"][i]["margin_m"] + m for m in t[name]["position_margin_m"][1:]]
        assert d["tightened_m"][i] == pytest.approx(want)
        assert max(want) > s["vehicles"][i]["margin_m"], "case 3 robust tightens"
    # d_safe − r_i − r_j for the two vehicles
    r = [v["radius_m"] for v in s["vehicles"]]
    assert np.allclose(d["vehicle_bound_m"], s["limits"]["d_safe_m"] - r[0] - r[1])


def test_formation_speed_and_solve_data_agree_with_the_summary(case3_run):
    run = plot.load_run(case3_run)
    s = run.summary
    f = plot.formation_data(run)
    # the same samples as the summary's mean and max
    assert f["mean_m"] == pytest.approx(s["formation_error_m"]["mean"], rel=1e-12)
    assert f["max_m"] == s["formation_error_m"]["max"]
    assert np.isnan(f["error_m"][:, 0]).all(), "the leader has no formation error"
    sd = plot.solve_data(run)
    assert len(sd["status"]) == s["solves"]["count"]
    assert int(sd["infeasible"].sum()) == s["solves"]["infeasible"]
    # the limits are the scenario file's (case3.yaml: v_max 5, a_max 6, d_safe 0.5)
    assert plot.speed_data(run)["v_max_mps"] == 5.0
    assert plot.acceleration_data(run)["a_max_mps2"] == 6.0
    assert run.d_safe == 0.5


def test_held_commands_and_model_acceleration(case3_run):
    run = plot.load_run(case3_run)
    u = plot.held_commands(run)
    c = run.commands
    # every command is what its vehicle holds at the first sample after it took effect
    for k in range(0, len(c["tick"]), 7):
        start = c["tick"][k] * run.steps_per_tick
        later = np.nonzero(run.step > start)[0]
        nxt = c["tick"][(c["vehicle"] == c["vehicle"][k]) & (c["tick"] > c["tick"][k])]
        if not later.size or (nxt.size and nxt[0] * run.steps_per_tick < run.step[later[0]]):
            continue
        assert np.array_equal(u[later[0], c["vehicle"][k]], c["command_m"][k])
    a = plot.acceleration_data(run)
    s = 50
    i = 1
    want = np.abs(run.kp[i] * (u[s, i, :2] - run.position_m[s, i, :2])
                  - run.kd[i] * run.velocity_mps[s, i, :2]).max()
    assert a["model_mps2"][s, i] == pytest.approx(want)


def test_3d_run(case6_run, tmp_path):
    out = tmp_path / "p"
    assert plot.main([str(case6_run), "--out", str(out)]) == 0
    check_outputs(out)
    run = plot.load_run(case6_run)
    assert run.dims == 3
    assert plot.position_data(run)["axes"] == "xyz"
    assert run.obstacle_clearance_m.shape[1:] == (3, 3)
    # 3D: v_max bounds all three axes
    v = plot.speed_data(run)["speed_inf_mps"]
    assert np.array_equal(v, np.abs(run.velocity_mps).max(axis=2))


def test_a_crash_is_marked(tmp_path):
    # the solid world: the leader flown into the triangle by the step API crashes
    sc = skein.Scenario.load("scenarios/case1.yaml")
    sim = skein.Simulation(sc)
    fly_into_the_triangle(sim, sc, ticks=60)
    assert sim.crashes == 1
    sim.result(tmp_path / "run", render=False)
    assert plot.main([str(tmp_path / "run")]) == 0
    page = check_outputs(tmp_path / "run" / "plots")
    run = plot.load_run(tmp_path / "run")
    crash = run.crashes()[0]
    marks = plot.event_marks(run)
    assert (crash["time_s"], "crash", "crash: leader into triangle") in marks
    assert "crash" in page and "leader crashed into obstacle" in page
    # a wreck is not measured against the obstacles any more (as the ground truth's minima)
    d = plot.clearance_data(run)
    after = run.step >= crash["step"]
    assert after.any() and np.isnan(d["obstacle_m"][0][after]).all()
    assert not np.isnan(d["obstacle_m"][0][~after]).any()
    assert not np.isnan(d["obstacle_m"][1]).any(), "the wingmen did not crash"
    assert np.nanmin(d["obstacle_m"][0]) < 0.05, "measured up to the crash"


def test_a_collision_is_marked(tmp_path):
    # the ghost world: FCL's collision episode, no crash
    sc = skein.Scenario.load("scenarios/case1.yaml", overrides={"physics.obstacles": "ghost"})
    sim = skein.Simulation(sc)
    fly_into_the_triangle(sim, sc, ticks=60)
    sim.result(tmp_path / "run", render=False)
    run = plot.load_run(tmp_path / "run")
    kinds = [k for _, k, _ in plot.event_marks(run)]
    assert "collision" in kinds and "crash" not in kinds
    d = plot.clearance_data(run)
    assert d["min_obstacle_m"] < 0
    assert d["min_obstacle_m"] >= run.summary["min_clearance"]["vehicle_obstacle_m"] - 1e-9


def test_infeasible_solves_are_marked(tmp_path):
    # case 3 nominal, seed 3: one solve without a solution
    cli_run(tmp_path / "run", "scenarios/case3.yaml", "--variant", "nominal", "--seed", "3")
    run = plot.load_run(tmp_path / "run")
    d = plot.solve_data(run)
    assert int(d["infeasible"].sum()) == run.summary["solves"]["infeasible"] == 1
    bad = [st for st, b in zip(d["status"], d["infeasible"]) if b]
    assert bad[0] in ("infeasible", "node_limit_no_feasible", "error")
    plot.DRAW["solves"](run, str(tmp_path / "solves.png"), "png")
    assert (tmp_path / "solves.png").read_bytes()[:8] == PNG


def test_a_crash_of_the_mpc_in_the_solid_world(tmp_path):
    # case 3 nominal, seed 4: a kick pushes the leader into wall 1 (docs/results.md); FCL reports
    # the collision, Bullet the crash
    cli_run(tmp_path / "run", "scenarios/case3.yaml", "--variant", "nominal", "--seed", "4")
    run = plot.load_run(tmp_path / "run")
    assert run.summary["crashes"]["count"] == 1
    marks = plot.event_marks(run)
    assert [k for _, k, _ in marks].count("crash") == 1
    assert "collision" in [k for _, k, _ in marks]
    crash = run.crashes()[0]
    assert (crash["time_s"], "crash", f"crash: leader into {crash['with']}") in marks
    d = plot.clearance_data(run)
    after = run.step >= crash["step"]
    assert np.isnan(d["obstacle_m"][0][after]).all()
    # up to the crash, the minimum is the summary's (within what the samples miss)
    speed = np.linalg.norm(run.velocity_mps, axis=2).max()
    mo = run.summary["min_clearance"]["vehicle_obstacle_m"]
    assert mo - 1e-9 <= d["min_obstacle_m"] <= mo + speed * sample_interval_s(run) + 1e-9


# --- bad input: exit 2, one line naming the file, no traceback

def refused(capsys, *argv):
    rc = plot.main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "Traceback" not in err
    assert err.startswith("skein: error: "), err
    return err.strip()[len("skein: error: "):]


@pytest.fixture
def copy_of(case3_run, tmp_path):
    dst = tmp_path / "copy"
    shutil.copytree(case3_run, dst, ignore=shutil.ignore_patterns("plots"))
    return dst


def test_missing_folder(capsys, tmp_path):
    assert refused(capsys, tmp_path / "nope") == f"{tmp_path / 'nope'}: no such folder"


def test_not_a_run_folder(capsys, tmp_path):
    (tmp_path / "notes.txt").write_text("hello\n")
    msg = refused(capsys, tmp_path)
    assert msg.startswith(f"{tmp_path}: not a run folder")
    msg = refused(capsys, tmp_path / "notes.txt")
    assert "not a folder" in msg
    # a compare folder: its runs are named
    for name in ("robust", "nominal"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "summary.json").write_text("{}")
    assert refused(capsys, tmp_path).endswith("; it holds run folders: nominal, robust")
    r = cli("plot", tmp_path)
    assert r.returncode == 2 and r.stderr.strip().endswith("; it holds run folders: nominal, robust")


def test_corrupt_summary(capsys, copy_of):
    f = copy_of / "summary.json"
    f.write_text(f.read_text()[:200])
    msg = refused(capsys, copy_of)
    assert msg.startswith(f"{f}: not valid JSON (line ")


def test_summary_with_a_bad_field(capsys, copy_of):
    f = copy_of / "summary.json"
    s = json.loads(f.read_text())
    s["limits"]["v_max_mps"] = "fast"
    f.write_text(json.dumps(s))
    assert refused(capsys, copy_of) == f"{f}: field 'limits.v_max_mps': \"fast\" is not a number"
    del s["limits"]
    f.write_text(json.dumps(s))
    assert refused(capsys, copy_of).startswith(f"{f}: field 'limits.v_max_mps' is missing")


def test_truncated_csv(capsys, copy_of):
    f = copy_of / "trajectory.csv"
    data = f.read_bytes()
    f.write_bytes(data[:len(data) // 2])
    msg = refused(capsys, copy_of)
    assert msg.startswith(f"{f}: line ") and "truncated" in msg


def test_missing_log(capsys, copy_of):
    (copy_of / "clearances.csv").unlink()
    assert refused(capsys, copy_of).startswith(f"{copy_of / 'clearances.csv'}: not found")


def test_bad_value_in_a_log(capsys, copy_of):
    f = copy_of / "clearances.csv"
    lines = f.read_text().split("\n")
    fields = lines[5].split(",")
    fields[-1] = "abc"
    lines[5] = ",".join(fields)
    f.write_text("\n".join(lines))
    assert refused(capsys, copy_of) == \
        f"{f}: line 6: column 'obstacle1_clearance_m': 'abc' is not a number"


def test_rows_that_do_not_match_the_trajectory(capsys, copy_of):
    f = copy_of / "clearances.csv"
    lines = f.read_text().split("\n")
    del lines[3]
    f.write_text("\n".join(lines))
    msg = refused(capsys, copy_of)
    assert msg.startswith(f"{f}: ") and "rows, expected" in msg


def test_out_is_a_file(capsys, case3_run, tmp_path):
    (tmp_path / "f").write_text("")
    assert refused(capsys, case3_run, "--out", tmp_path / "f") == \
        f"--out {tmp_path / 'f'}: exists and is not a folder"


# --- the CLI

def test_cli_plot(case3_run, tmp_path):
    r = cli("plot", case3_run, "--out", tmp_path / "cli", "--format", "svg")
    assert r.returncode == 0, r.stderr
    check_outputs(tmp_path / "cli", fmt="svg")
    assert str(tmp_path / "cli" / "index.html") in r.stdout


def test_cli_plot_help_and_errors(tmp_path):
    h = cli("plot", "--help")
    assert h.returncode == 0 and "--out" in h.stdout and "--format" in h.stdout
    assert "plot" in cli("--help").stdout
    r = cli("plot", tmp_path / "nope")
    assert r.returncode == 2
    assert r.stderr.strip() == f"skein: error: {tmp_path / 'nope'}: no such folder"
    r = cli("plot")
    assert r.returncode == 2 and "RUN" in r.stderr
    r = cli("plot", tmp_path, "--format", "gif")
    assert r.returncode == 2 and "gif" in r.stderr
