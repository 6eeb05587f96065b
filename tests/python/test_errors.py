"""Bad input raises a Python exception with the CLI's message, naming the argument and value;
the interpreter never crashes."""

import math

import numpy as np
import pytest

import skein
from conftest import cli_error


def test_input_error_is_a_value_error():
    assert issubclass(skein.InputError, ValueError)
    assert issubclass(skein.SimulationEnded, RuntimeError)


@pytest.mark.parametrize("cli_args, load", [
    (("check", "scenarios/does_not_exist.yaml"),
     lambda: skein.Scenario.load("scenarios/does_not_exist.yaml")),
    (("check", "scenarios/case1.yaml", "--set", "controller.horizon=0"),
     lambda: skein.Scenario.load("scenarios/case1.yaml", overrides={"controller.horizon": 0})),
    (("run", "scenarios/case3.yaml", "--variant", "robustt", "--no-render"),
     lambda: skein.Scenario.load("scenarios/case3.yaml", variant="robustt")),
    (("check", "scenarios/case1.yaml", "--set", "obstacles.triangle.mesh=nope.obj"),
     lambda: skein.Scenario.load("scenarios/case1.yaml",
                                 overrides=["obstacles.triangle.mesh=nope.obj"])),
])
def test_scenario_errors_carry_the_cli_message(cli_args, load):
    expected = cli_error(*cli_args)
    with pytest.raises(skein.InputError) as e:
        load()
    assert str(e.value) == expected


def test_missing_file_names_the_path():
    with pytest.raises(ValueError, match=r"does_not_exist\.yaml: file not found"):
        skein.Scenario.load("scenarios/does_not_exist.yaml")
    with pytest.raises(TypeError, match="path: must be a path"):
        skein.Scenario.load(42)


@pytest.mark.parametrize("seed", [-1, 2**64, True, "7", 1.5])
def test_bad_seeds_are_refused_by_value(seed):
    with pytest.raises(skein.InputError, match=r"seed .*: must be a whole number from 0 to 18446744073709551615"):
        skein.Scenario.load("scenarios/case1.yaml", seed=seed)


def test_bad_options():
    sc = skein.Scenario.load("scenarios/case1.yaml")
    with pytest.raises(skein.InputError, match="threads 0: must be a whole number from 1 to 256"):
        skein.run(sc, threads=0)
    with pytest.raises(skein.InputError, match="overrides 'controller.horizon=3'"):
        skein.Scenario.load("scenarios/case1.yaml", overrides="controller.horizon=3")
    with pytest.raises(TypeError, match="scenario: must be a skein.Scenario or a path"):
        skein.Simulation(3.0)


def test_a_non_empty_output_folder_is_refused_as_by_the_cli(tmp_path):
    (tmp_path / "keep.txt").write_text("mine")
    sc = skein.Scenario.load("scenarios/case5.yaml", variant="multiplexed")
    with pytest.raises(skein.InputError, match="output folder exists and is not empty"):
        skein.run(sc, out=tmp_path)
    assert (tmp_path / "keep.txt").read_text() == "mine"


@pytest.fixture
def sim():
    return skein.Simulation(skein.Scenario.load("scenarios/case1.yaml"))


def test_set_commands_with_a_nan_names_the_vehicle_and_value(sim):
    u = np.zeros((3, 2))
    u[1, 0] = math.nan
    with pytest.raises(skein.InputError, match=r"set_commands: vehicle 1 \(wingman1\): command \(nan, 0\) is not finite"):
        sim.set_commands(u)
    u[1, 0] = math.inf
    with pytest.raises(skein.InputError, match=r"vehicle 1 \(wingman1\): command \(inf, 0\)"):
        sim.set_commands(u)


@pytest.mark.parametrize("bad, shape", [(np.zeros((2, 2)), r"\(2, 2\)"), (np.zeros((3, 3)), r"\(3, 3\)"),
                                        (np.zeros(6), r"\(6,\)"), ([[1, 2]] * 4, r"\(4, 2\)"),
                                        (None, r"\(\)")])
def test_set_commands_of_the_wrong_shape_says_which(sim, bad, shape):
    with pytest.raises(skein.InputError, match=r"set_commands: commands has shape " + shape +
                       r", expected \(3, 2\): one row per vehicle \(leader, wingman1, wingman2\)"):
        sim.set_commands(bad)


@pytest.mark.parametrize("bad", ["abc", {"leader": [1, 2]}, [[1, "x"], [0, 0], [0, 0]], object()])
def test_set_commands_of_the_wrong_type_says_what_it_got(sim, bad):
    with pytest.raises(TypeError, match="set_commands: commands must be numbers of shape"):
        sim.set_commands(bad)


def test_refused_commands_change_nothing(sim):
    with pytest.raises(skein.InputError):
        sim.set_commands(np.full((3, 2), np.nan))
    sim.step()  # flown by the MPC, as if nothing had been asked
    assert sim.external_ticks == 0 and sim.result().summary["solves"]["count"] > 0


def test_after_the_end_every_call_says_the_run_ended():
    sim = skein.Simulation(skein.Scenario.load("scenarios/case5.yaml", variant="multiplexed"))
    while sim.step():
        pass
    assert sim.done
    for call in (sim.step, sim.mpc_commands, lambda: sim.set_commands(np.zeros((3, 2)))):
        with pytest.raises(skein.SimulationEnded, match=r"the run has ended \(finished at t = 3 s of duration_s 3 s\); call reset\(\)"):
            call()
    sim.reset()
    assert sim.step()  # alive again
    sim.stop()
    with pytest.raises(skein.SimulationEnded, match="stopped at t = 0.1 s"):
        sim.step()


def test_the_interpreter_survives_and_still_runs():
    for bad in (lambda: skein.Scenario.load(""), lambda: skein.Scenario.load("scenarios"),
                lambda: skein.run("scenarios/nope.yaml")):
        with pytest.raises((ValueError, TypeError)):
            bad()
    assert skein.run(skein.Scenario.load("scenarios/case5.yaml", variant="multiplexed")).success
