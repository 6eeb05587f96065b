"""Skein from Python: scenarios, whole runs and a step API over the C++ co-simulation.

    import skein
    sc = skein.Scenario.load(skein.scenarios.path("case3"), variant="robust", seed=7)
    r = skein.run(sc)                      # the same run as `skein run` (same trajectory hash)
    r.summary["collisions"]["total"], r.trajectory.position.shape

    sim = skein.Simulation(skein.Scenario.load("scenarios/case1.yaml"))
    while not sim.done:
        s = sim.state()                    # what the controller measures at this tick
        sim.set_commands(my_controller(s)) # or leave it to the MPC
        sim.step()                         # one controller tick of physics, FCL, kicks, logs

Everything is in SI units, world frame; planar scenarios (dims 2) command x, y only. Errors are
exceptions with the message `skein` prints after "skein: error: " (InputError is a ValueError).
The reference is docs/python.md.
"""

import json as _json  # stdlib under private names: `dir(skein)` lists the API only (__all__)
import numbers as _numbers
import os as _os

from . import _installation, _skein
from . import scenarios  # the packaged scenario files by name: skein.scenarios.path("case3")
from ._skein import InputError, SimulationEnded

try:  # numpy is needed for arrays only: `import skein` and scenarios work without it
    import numpy as _np
except ImportError:  # pragma: no cover - Debian's python3-numpy is installed by scripts/setup.sh
    _np = None

__all__ = [
    "Scenario", "run", "Simulation", "State", "Result", "Trajectory", "InputError",
    "SimulationEnded", "__version__",
]
__version__ = _skein.__version__

_SEED_MAX = 2**64 - 1


def _need_numpy(what):
    if _np is None:
        import sys
        raise ImportError(
            f"{what} needs numpy, which {sys.executable} does not have (Debian: apt-get install "
            "python3-numpy, for /usr/bin/python3)")
    return _np


def _seed(seed, what="seed"):
    """A seed as the CLI takes it: a whole number in [0, 2^64 - 1], else refused by name."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, _numbers.Integral) or not 0 <= seed <= _SEED_MAX:
        raise InputError(f"{what} {seed!r}: must be a whole number from 0 to {_SEED_MAX}")
    return int(seed)


def _override_text(key, value):
    """One --set override, key=value, the value as YAML text (JSON is YAML)."""
    if not isinstance(key, str) or not key:
        raise InputError(f"overrides: key {key!r}: must be a non-empty string such as 'controller.horizon'")
    if isinstance(value, str):
        text = value
    elif isinstance(value, bool):
        text = "true" if value else "false"
    else:
        try:
            text = _json.dumps(value, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise InputError(f"overrides: {key}={value!r}: not a YAML value ({e})") from None
    return f"{key}={text}"


def _overrides(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [_override_text(k, v) for k, v in overrides.items()]
    if isinstance(overrides, (str, bytes)):
        raise InputError(
            f"overrides {overrides!r}: must be a mapping {{'key.path': value}} or a list of "
            "'key.path=value' strings")
    out = []
    for item in overrides:
        if not isinstance(item, str) or "=" not in item:
            raise InputError(f"overrides: {item!r}: must be 'key.path=value'")
        out.append(item)
    return out


def _path(value, what):
    if isinstance(value, bytes):
        value = _os.fsdecode(value)
    if not isinstance(value, (str, _os.PathLike)):
        raise TypeError(f"{what}: must be a path (str or os.PathLike), got {type(value).__name__} {value!r}")
    return _os.fspath(value)


def _threads(threads):
    if isinstance(threads, bool) or not isinstance(threads, _numbers.Integral) or not 1 <= threads <= 256:
        raise InputError(f"threads {threads!r}: must be a whole number from 1 to 256")
    return int(threads)


class Scenario:
    """A validated scenario: one YAML file with a variant, a seed and overrides applied.

    Load with Scenario.load(); the fields are read-only (load again with other overrides to
    change one). The same loader as `skein run`/`skein check`: the same refusals and messages.
    """

    def __init__(self, core):
        self._core = core

    @classmethod
    def load(cls, path, variant=None, seed=None, overrides=None, *, assets_dir=None,
             allow_long=False):
        """Loads and validates a scenario file.

        path       the YAML file (str or os.PathLike)
        variant    one of the file's variants (None: the file as written)
        seed       disturbance seed, 0 .. 2^64 - 1 (None: the file's disturbances.seed)
        overrides  {'controller.horizon': 5, ...} or ['controller.horizon=5', ...]: `--set`
        assets_dir where obstacle meshes are looked up (None: SKEIN_ASSETS_DIR if set, else
                   skein.scenarios.assets_dir(): the repository's assets/ for a build tree,
                   the package's own copy for a wheel)
        allow_long accept > 1 h of simulated time or > 200 vehicles (`--allow-long`)

        Raises InputError (a ValueError) with the CLI's message: a missing file, an unknown
        variant, a field out of range, a bad override.
        """
        path = _path(path, "path")
        if variant is not None and not isinstance(variant, str):
            raise InputError(f"variant {variant!r}: must be a string naming one of the file's variants")
        if assets_dir is not None:
            assets = _path(assets_dir, "assets_dir")
        elif _os.environ.get("SKEIN_ASSETS_DIR"):
            assets = ""  # the loader reads it itself, as the CLI's does
        else:
            # this installation's meshes: a wheel's extension must not look in the source tree
            # it was built from (compiled into it), which a fresh machine does not have
            assets = _installation.ASSETS_DIR
        core = _skein._load(path, variant or "", _seed(seed), _overrides(overrides), assets,
                            bool(allow_long))
        return cls(core)

    @staticmethod
    def variants_of(path):
        """The variant names a file defines (without validating it)."""
        return _skein._list_variants(_path(path, "path"))

    def check(self):
        """What `skein check` does: validates the file with this scenario's options and every
        variant it defines, builds each one's controller; returns the text `skein check` prints.
        Raises InputError with its message otherwise."""
        return self._core.check()

    def describe(self):
        """The one-screen description of the scenario as it will run."""
        return self._core.describe()

    name = property(lambda self: self._core.name)
    description = property(lambda self: self._core.description)
    variant = property(lambda self: self._core.variant or None)
    variants = property(lambda self: list(self._core.variants))
    overrides = property(lambda self: list(self._core.overrides))
    file = property(lambda self: self._core.file)
    dims = property(lambda self: self._core.dims, doc="2: planar at altitude_m; 3: full 3D")
    altitude_m = property(lambda self: self._core.altitude_m)
    seed = property(lambda self: self._core.seed)
    tick_s = property(lambda self: self._core.tick_s)
    physics_step_s = property(lambda self: self._core.physics_step_s)
    steps_per_tick = property(lambda self: self._core.steps_per_tick)
    duration_s = property(lambda self: self._core.duration_s)
    total_steps = property(lambda self: self._core.total_steps)
    vehicles = property(lambda self: list(self._core.vehicles), doc="vehicle names, in order")
    obstacles = property(lambda self: list(self._core.obstacles), doc="obstacle names, in order")
    start_positions_m = property(lambda self: [list(p) for p in self._core.start_positions_m])
    workspace_m = property(lambda self: tuple(self._core.workspace_m), doc="(min xyz, max xyz)")
    targets = property(lambda self: list(self._core.targets),
                       doc="the success criteria's targets: vehicle, position_m, tolerance_m, deadline_s")

    @property
    def ticks(self):
        """Controller ticks in the run."""
        return -(-self.total_steps // self.steps_per_tick)

    def __repr__(self):
        v = f" [{self.variant}]" if self.variant else ""
        return (f"<skein.Scenario {self.name}{v}: {len(self.vehicles)} vehicles, dims {self.dims}, "
                f"{self.duration_s:g} s, seed {self.seed}>")


def _as_scenario(scenario, what="scenario"):
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, _os.PathLike)):
        return Scenario.load(scenario)
    raise TypeError(f"{what}: must be a skein.Scenario or a path, got {type(scenario).__name__} {scenario!r}")


class Trajectory:
    """The decimated trajectory (trajectory.csv): samples x vehicles.

    state is one (samples, vehicles, 13) float64 array with trajectory.csv's columns; the named
    fields are views into it (no copies): position (x, y, z, m), velocity (m/s, world),
    attitude (q_WB as w, x, y, z), angular_velocity (body rates, rad/s)."""

    def __init__(self, d):
        self.step = d["step"]
        self.time_s = d["time_s"]
        self.state = d["state"]
        self.position = self.state[:, :, 0:3]
        self.velocity = self.state[:, :, 3:6]
        self.attitude = self.state[:, :, 6:10]
        self.angular_velocity = self.state[:, :, 10:13]

    def __len__(self):
        return len(self.step)


class Result:
    """A finished run: the summary (summary.json as a dict), the logs as arrays, the notes.

    summary     dict, the same keys and values as summary.json
    trajectory  Trajectory (trajectory.csv)
    commands    dict of arrays: tick, time_s, vehicle, command_m (n, 3)   (commands.csv)
    solves      dict: vehicle, tick, time_s, nodes, solve_time_s, build_time_s, cost,
                disjunctions (arrays), status (list of str)                 (solves.csv)
    kicks       dict of arrays: tick, time_s, vehicle, kick_m (n, 3)       (disturbances.csv)
    events      list of dicts, the keys of events.jsonl
    out_dir     the folder written (None for an in-memory run)
    """

    def __init__(self, d):
        self.summary = _json.loads(d["summary_json"])
        self.summary_json = d["summary_json"]
        self.trajectory = Trajectory(d["trajectory"])
        self.commands = dict(d["commands"])
        self.solves = dict(d["solves"])
        self.kicks = dict(d["kicks"])
        self.events = list(d["events"])
        self.notes = list(d["notes"])
        self.vehicles = list(d["vehicles"])
        self.obstacles = list(d["obstacles"])
        self.out_dir = d["out_dir"]
        self.figure_written = d["figure_written"]
        self.video_written = d["video_written"]

    @property
    def trajectory_hash(self):
        return self.summary["trajectory_hash"]

    @property
    def success(self):
        return self.summary["success"]

    def collisions(self):
        """The FCL collision events."""
        return [e for e in self.events if e["kind"] == "collision"]

    def crashes(self):
        """The crash events (the solid world: a vehicle's first contact in Bullet)."""
        return [e for e in self.events if e["kind"] == "crash"]

    def __repr__(self):
        s = self.summary
        return (f"<skein.Result {s['scenario']}{' [' + s['variant'] + ']' if s['variant'] else ''}: "
                f"{'success' if s['success'] else 'criteria NOT met'}, collisions "
                f"{s['collisions']['total']}, hash {s['trajectory_hash']}>")


def run(scenario, out=None, *, overwrite=False, render=None, video=None, quiet=True, threads=1):
    """Runs a scenario to its end: the same function as `skein run` (the same trajectory hash).

    out        None: nothing is written, the logs stay in memory; a folder: the outputs of
               `skein run --out` (refused if not empty unless overwrite=True)
    render     figure.png (and video if asked); default: True when writing a folder
    video      None: the scenario's outputs.video; True/False overrides it (`--video`)
    quiet      no progress lines on stderr (the CLI's --quiet; default here: True)
    threads    workers for the MPC solves of one tick (`--threads`); the trajectory is the same

    The GIL is released while it runs; Ctrl-C stops it at the next physics step (outputs
    written) and raises KeyboardInterrupt. Returns a Result.
    """
    _need_numpy("skein.run")
    sc = _as_scenario(scenario)
    out_path = None if out is None else _path(out, "out")
    if render is None:
        render = out_path is not None
    if video is not None and not isinstance(video, bool):
        raise InputError(f"video {video!r}: must be True, False or None")
    if video and out_path is None:
        raise InputError("video=True: a video needs an output folder (out=...)")
    d = _skein._run(sc._core, out_path, bool(overwrite), bool(render), video, bool(quiet),
                    _threads(threads))
    return Result(d)


class State:
    """The fleet at one instant (world frame, SI): what Simulation.state() returns.

    position (n, 3) m, velocity (n, 3) m/s, attitude (n, 4) q_WB as w, x, y, z,
    angular_velocity (n, 3) rad/s (body), time_s, tick, physics_step; measured (n, 2*dims):
    [p, v] in the controller's coordinates, what the MPC measures."""

    def __init__(self, d, dims):
        self.position = d["position_m"]
        self.velocity = d["velocity_mps"]
        self.attitude = d["attitude_wxyz"]
        self.angular_velocity = d["angular_velocity_radps"]
        self.time_s = d["time_s"]
        self.tick = d["tick"]
        self.physics_step = d["physics_step"]
        self.dims = dims

    @property
    def measured(self):
        return _np.concatenate([self.position[:, :self.dims], self.velocity[:, :self.dims]], axis=1)

    def __repr__(self):
        return f"<skein.State t = {self.time_s:g} s, tick {self.tick}, {len(self.position)} vehicles>"


class Simulation:
    """A run driven one controller tick at a time (docs/python.md, "The step API").

    sim = Simulation(scenario)   built and at tick 0's boundary (its kicks applied)
    sim.state()                  the fleet now: what the controller measures this tick
    sim.clearances()             FCL signed clearances now (vehicle-obstacle, vehicle-vehicle)
    sim.mpc_commands()           the MPC's commands for this tick (runs its solves now)
    sim.set_commands(u)          fly this tick on u (vehicles x dims positions) instead
    sim.step()                   the tick: commands, physics steps, FCL, logs; then the next
                                 tick's kicks. Returns False when the run has ended.
    sim.result()                 the summary and logs (a Result, as skein.run returns)

    Without set_commands a tick is flown by the MPC exactly as `skein run` flies it: stepping a
    whole run, or forwarding mpc_commands() to set_commands(), gives `skein run`'s trajectory
    hash. With set_commands the MPC is not consulted for that tick (unless mpc_commands() was
    called); ground truth, kicks, wind and logs go on as in a run.
    """

    def __init__(self, scenario, *, threads=1):
        _need_numpy("skein.Simulation")
        self.scenario = _as_scenario(scenario)
        self._core = _skein._Simulation(self.scenario._core, _threads(threads))
        n, d = len(self.scenario.vehicles), self.scenario.dims
        self.n_vehicles, self.dims = n, d

    def reset(self, seed=None):
        """Starts the run again from tick 0 (with another disturbance seed if given)."""
        self._core.reset(_seed(seed))
        return self.state()

    def _ended(self, what):
        c = self._core
        how = "finished" if c.physics_step >= self.scenario.total_steps else "stopped"
        return SimulationEnded(
            f"{what}: the run has ended ({how} at t = {c.time_s:g} s of duration_s "
            f"{self.scenario.duration_s:g} s); call reset() to fly it again")

    def step(self):
        """One controller tick. Returns True while ticks remain; raises SimulationEnded when
        called after the end."""
        if self._core.done:
            raise self._ended("step")
        return self._core.step()

    def run(self, controller=None, out=None, *, overwrite=False, render=True):
        """Steps to the end; controller(sim, state) -> commands (or None: the MPC's) each tick.
        Returns the Result (out, overwrite, render: as for result())."""
        while not self._core.done:
            if controller is not None:
                u = controller(self, self.state())
                if u is not None:
                    self.set_commands(u)
            self._core.step()
        return self.result(out, overwrite=overwrite, render=render)

    def stop(self):
        """Ends the run here (the summary then says interrupted)."""
        self._core.stop()

    def state(self):
        return State(self._core.state(), self.dims)

    def clearances(self):
        """FCL signed clearances at the current poses, metres (negative: penetration):
        {'vehicle_obstacle_m': (n, obstacles), 'vehicle_vehicle_m': (n, n), +inf diagonal}."""
        return dict(self._core.clearances())

    def mpc_commands(self):
        """The MPC's position commands for the tick about to run, (n, dims): its new command
        where it gave one, else the one the vehicle holds. Its solves and events are logged."""
        if self._core.done:
            raise self._ended("mpc_commands")
        return self._core.mpc_commands()

    def set_commands(self, commands):
        """Flies the tick about to run on these position setpoints: (n_vehicles, dims) numbers,
        world frame (planar: x, y at the scenario's altitude). Refused by name and value
        (InputError) for a wrong shape or a non-finite value, TypeError for a non-numeric one;
        SimulationEnded after the end."""
        np = _np
        if self._core.done:
            raise self._ended("set_commands")
        expected = (self.n_vehicles, self.dims)
        try:
            u = np.asarray(commands, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise TypeError(
                f"set_commands: commands must be numbers of shape {expected} (vehicles x dims), "
                f"got {type(commands).__name__} {commands!r:.200} ({e})") from None
        if u.shape != expected:
            raise InputError(
                f"set_commands: commands has shape {u.shape}, expected {expected}: one row per "
                f"vehicle ({', '.join(self.scenario.vehicles)}), {self.dims} coordinates "
                f"({'x, y' if self.dims == 2 else 'x, y, z'}, m)")
        self._core.set_commands(np.ascontiguousarray(u))

    def result(self, out=None, *, overwrite=False, render=True):
        """The summary and logs so far as a Result (ends the run first if it has not ended).

        out: also write the folder `skein run --out` writes (logs, scenario.txt, summary.json,
        figure.png when render; no video), refused when not empty unless overwrite=True."""
        out_path = None if out is None else _path(out, "out")
        return Result(self._core.result(out_path, bool(overwrite), bool(render)))

    def events(self, start=0):
        """The run's events (the keys of events.jsonl) from index start on."""
        return list(self._core.events_since(int(start)))

    time_s = property(lambda self: self._core.time_s)
    tick = property(lambda self: self._core.tick)
    physics_step = property(lambda self: self._core.physics_step)
    done = property(lambda self: self._core.done)
    collisions = property(lambda self: self._core.collisions, doc="FCL collision episodes so far")
    crashes = property(lambda self: self._core.crashes,
                       doc="crashes so far (solid world: a vehicle's first contact in Bullet)")
    external_ticks = property(lambda self: self._core.external_ticks,
                              doc="ticks flown on set_commands so far")
    trajectory_hash = property(lambda self: self._core.trajectory_hash,
                               doc="of the physics steps so far (the summary's at the end)")

    def __repr__(self):
        return (f"<skein.Simulation {self.scenario.name}: t = {self.time_s:g} / "
                f"{self.scenario.duration_s:g} s, tick {self.tick}{', done' if self.done else ''}>")


def __getattr__(name):
    # the Gymnasium-shaped wrapper, imported on first use (it needs numpy; `import skein` does not)
    if name == "FormationEnv":
        from .gym import FormationEnv
        return FormationEnv
    raise AttributeError(f"module 'skein' has no attribute {name!r}")


__all__.append("FormationEnv")


def __dir__():
    # FormationEnv is imported on first use (__getattr__ above) but is API all the same
    return sorted(set(globals()) | {"FormationEnv"})
