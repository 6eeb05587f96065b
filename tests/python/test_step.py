"""The step API: tick by tick it is `skein run` bit for bit (letting the MPC command, or forwarding
its commands); a user's controller flies the vehicles with FCL still the judge; the
Gymnasium-shaped wrapper."""

import json

import numpy as np
import pytest

import skein
from conftest import cli_run, fly_into_the_triangle, without_timing

CASE3 = ("scenarios/case3.yaml", "--variant", "robust", "--seed", "5")


@pytest.fixture(scope="module")
def case3_cli_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("case3") / "cli"
    cli_run(out, *CASE3)
    return out


@pytest.fixture(scope="module")
def case3_ref(case3_cli_dir):
    return json.loads((case3_cli_dir / "summary.json").read_text())


def case3():
    return skein.Scenario.load("scenarios/case3.yaml", variant="robust", seed=5)


def test_stepping_with_the_mpc_is_the_cli_run(case3_ref, case3_cli_dir, tmp_path):
    sim = skein.Simulation(case3())
    assert sim.tick == 0 and not sim.done
    ticks = 0
    while sim.step():
        ticks += 1
    assert sim.done and ticks + 1 == sim.scenario.ticks
    r = sim.result(tmp_path / "py", render=False)
    assert r.trajectory_hash == case3_ref["trajectory_hash"] == sim.trajectory_hash
    assert without_timing(r.summary) == without_timing(case3_ref)
    # the folder too, byte for byte (solves.csv has wall-clock solve times)
    for f in ("trajectory.csv", "commands.csv", "disturbances.csv", "events.jsonl", "scenario.txt",
              "clearances.csv"):
        assert (tmp_path / "py" / f).read_bytes() == (case3_cli_dir / f).read_bytes(), f
    assert json.loads((tmp_path / "py" / "summary.json").read_text()) == r.summary


def test_forwarding_the_mpc_commands_is_the_cli_run(case3_ref):
    sim = skein.Simulation(case3())
    while not sim.done:
        u = sim.mpc_commands()
        assert u.shape == (2, 2)
        sim.set_commands(u)
        sim.step()
    r = sim.result()
    assert sim.external_ticks == sim.scenario.ticks
    assert r.trajectory_hash == case3_ref["trajectory_hash"]
    assert without_timing(r.summary, drop={"notes"}) == without_timing(case3_ref, drop={"notes"})
    assert any("ticks flown on set_commands" in n for n in r.summary["notes"])


def test_a_user_controller_that_flies_into_an_obstacle_is_reported_by_fcl(tmp_path):
    # the ghost world: nothing stops the vehicle, FCL measures the penetration
    sc = skein.Scenario.load("scenarios/case1.yaml", overrides={"physics.obstacles": "ghost"})
    sim = skein.Simulation(sc)
    assert fly_into_the_triangle(sim, sc) < 0
    assert sim.collisions >= 1 and sim.crashes == 0
    r = sim.result(tmp_path / "crash")
    assert r.figure_written and (tmp_path / "crash" / "figure.png").stat().st_size > 10000
    logged = [json.loads(x) for x in (tmp_path / "crash" / "events.jsonl").read_text().splitlines()]
    assert logged == r.events
    crash = r.collisions()
    assert crash and crash[0]["vehicle"] == "leader" and crash[0]["with"] == "triangle"
    assert crash[0]["depth_m"] > 0
    assert r.summary["collisions"]["vehicle_obstacle"] >= 1
    assert r.summary["interrupted"] is True  # stopped at tick 80 of 200
    assert r.summary["solves"]["count"] == 0, "the MPC was never consulted"


def test_a_user_controller_that_hits_a_solid_obstacle_crashes(tmp_path):
    # the solid world (the default): Bullet's first contact is a crash, the motors stop
    sc = skein.Scenario.load("scenarios/case1.yaml")
    sim = skein.Simulation(sc)
    fly_into_the_triangle(sim, sc)
    assert sim.crashes == 1
    r = sim.result(tmp_path / "crash")
    crash = r.crashes()
    assert len(crash) == 1 and crash[0]["vehicle"] == "leader" and crash[0]["with"] == "triangle"
    assert r.summary["crashes"]["count"] == 1
    assert not r.success, "a crash fails the criteria"
    # the wreck lies on the ground, below where it hit
    assert sim.state().position[0, 2] < 0.5 * sc.altitude_m


def test_state_clearances_and_reset():
    sc = skein.Scenario.load("scenarios/case1.yaml")
    sim = skein.Simulation(sc)
    s = sim.state()
    assert s.position.shape == (3, 3) and s.velocity.shape == (3, 3)
    assert s.attitude.shape == (3, 4) and s.angular_velocity.shape == (3, 3)
    assert s.measured.shape == (3, 4)
    assert np.allclose(s.position[:, 2], sc.altitude_m)
    c = sim.clearances()
    assert c["vehicle_obstacle_m"].shape == (3, 1) and c["vehicle_vehicle_m"].shape == (3, 3)
    assert np.isinf(np.diag(c["vehicle_vehicle_m"])).all()
    for _ in range(30):
        sim.step()
    h30 = sim.trajectory_hash
    assert sim.tick == 30 and sim.time_s == pytest.approx(3.0)
    s0 = sim.reset()
    assert sim.tick == 0 and np.array_equal(s0.position, s.position)
    for _ in range(30):
        sim.step()
    assert sim.trajectory_hash == h30, "same scenario, same seed: the same flight"


def test_reset_with_a_seed_is_the_cli_with_that_seed(tmp_path):
    ref = cli_run(tmp_path / "cli", "scenarios/case3.yaml", "--variant", "robust", "--seed", "9")
    sim = skein.Simulation(case3())
    sim.reset(seed=9)
    assert sim.run().trajectory_hash == ref["trajectory_hash"]


def test_gym_shaped_wrapper():
    env = skein.FormationEnv("scenarios/case1.yaml")
    obs, info = env.reset()
    assert obs.shape == (3, 4) and env.observation_space.shape == (3, 4)
    assert env.action_space.shape == (3, 2)
    hover = np.array(env.scenario.start_positions_m)[:, :2]
    assert env.action_space.contains(hover)
    obs, reward, terminated, truncated, info = env.step(hover)
    assert np.isfinite(reward) and reward < 0 and not terminated and not truncated
    assert info["tick"] == 1 and info["collisions"] == 0
    # into the triangle: terminated by FCL's collision, penalised
    into = hover.copy()
    into[0] = [12.0, -1.0]
    for _ in range(100):
        obs, reward, terminated, truncated, info = env.step(into)
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert any(e["kind"] == "collision" for e in info["new_events"])
    assert reward < -50
    obs, info = env.reset(seed=2)
    assert info["tick"] == 0 and info["collisions"] == 0
