"""Time-series plots of a run folder (docs/python.md, "Time-series plots").

    skein plot RUN [--out DIR] [--format png|svg]
    python3 -m skein.plot RUN [--out DIR] [--format png|svg]

RUN is a folder written by `skein run --out` or `skein.run(..., out=...)`. The plots go to
RUN/plots/ (or --out): one image per plot and an index.html that shows them with the summary
table. Everything is read from the folder's files, nothing is run again:

    clearance.png      FCL clearance to each obstacle and to the nearest vehicle (clearances.csv)
                       against time, with the zero line, the MPC's margin and the tightened margins
                       (summary.json "vehicles", "limits", "tightening")
    formation.png      each wingman's formation error (clearances.csv)
    speed.png          speed against v_max (trajectory.csv)
    acceleration.png   acceleration against a_max: the controller's model k_p (u - p) - k_d v
                       (what the MPC bounds, from commands.csv) and the flown one (trajectory.csv)
    solves.png         solve time per solve, infeasible solves marked (solves.csv)
    position.png       commanded against flown position (commands.csv, trajectory.csv)
    kicks.png          the position kicks (disturbances.csv)

Crashes (events.jsonl "crash") and FCL collisions ("collision") are marked on every plot.
A file that is missing or malformed is refused with a message naming it (and the line, field and
value): PlotError, exit status 2 from main().

The data each plot draws comes from a function of its own (clearance_data, formation_data,
speed_data, acceleration_data, solve_data, position_data, kick_data) over a Run (load_run), so the
numbers can be checked without looking at pixels.
"""

from __future__ import annotations

import argparse
import html
import json
import math
import os
import sys
import warnings

__all__ = [
    "PlotError", "Run", "load_run", "clearance_data", "formation_data", "speed_data",
    "acceleration_data", "solve_data", "position_data", "kick_data", "held_commands",
    "event_marks", "write_plots", "main",
]

PLOTS = ("clearance", "formation", "speed", "acceleration", "solves", "position", "kicks")
RUN_FILES = ("summary.json", "trajectory.csv", "clearances.csv", "commands.csv", "solves.csv",
             "disturbances.csv", "events.jsonl")
# statuses with a solution (controller/solver/miqp.cc has_solution); every other one is infeasible
SOLVED = ("optimal", "node_limit")
STATUSES = ("optimal", "node_limit", "node_limit_no_feasible", "infeasible", "error")


class PlotError(ValueError):
    """A run folder that cannot be plotted; the message names the file (and line, field, value)."""


def _np():
    try:
        import numpy
    except ImportError:
        raise PlotError(f"skein plot needs numpy, which {sys.executable} does not have (Debian: "
                        "apt-get install python3-numpy)") from None
    return numpy


def _plt():
    try:
        import matplotlib
        matplotlib.use("Agg")  # headless: files only
        import matplotlib.pyplot as plt
    except ImportError:
        raise PlotError(f"skein plot needs matplotlib, which {sys.executable} does not have "
                        "(Debian: apt-get install python3-matplotlib, or scripts/setup.sh)") from None
    return plt


# --- reading the folder ---------------------------------------------------------------------------

def _read_text(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        raise PlotError(f"{path}: not found (every run folder has it; was the run's folder "
                        "written by an older skein, or copied incompletely? run it again)") from None
    except IsADirectoryError:
        raise PlotError(f"{path}: is a folder, expected a file") from None
    except OSError as e:
        raise PlotError(f"{path}: cannot read: {e.strerror}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise PlotError(f"{path}: not UTF-8 text (byte {e.start}): not a file a run writes") from None


def _number(path, lineno, column, text):
    try:
        v = float(text)
    except ValueError:
        raise PlotError(f"{path}: line {lineno}: column '{column}': '{text[:60]}' is not a number") \
            from None
    return v


def _integer(path, lineno, column, text):
    try:
        return int(text)
    except ValueError:
        raise PlotError(f"{path}: line {lineno}: column '{column}': '{text[:60]}' is not a whole "
                        "number") from None


def _read_csv(path, header, lead, tail):
    """Rows of one of a run's CSV logs as (lead fields, tail fields): `lead` leading and `tail`
    trailing fields of `header` (the vehicle name between them may hold commas). Refuses a header
    that differs, a short row, and a file that ends inside a row (truncated)."""
    text = _read_text(path)
    if not text:
        raise PlotError(f"{path}: empty (expected the header '{','.join(header)}')")
    lines = text.split("\n")
    if lines[-1] != "":
        raise PlotError(f"{path}: line {len(lines)}: ends in the middle of a row (truncated file?): "
                        f"'{lines[-1][:60]}'")
    lines.pop()
    got = lines[0].split(",")
    if got != list(header):
        raise PlotError(f"{path}: line 1: header is '{lines[0][:200]}', expected "
                        f"'{','.join(header)}'")
    rows = []
    for k, line in enumerate(lines[1:], start=2):
        f = line.split(",")
        if len(f) < len(header):
            raise PlotError(f"{path}: line {k}: {len(f)} fields, expected {len(header)} "
                            f"({','.join(header)}): '{line[:80]}'")
        rows.append((k, f[:lead], f[len(f) - tail:]))
    return rows


class Run:
    """A run folder, read and checked: the summary and the logs as numpy arrays.

    summary      summary.json as a dict
    dims         2 or 3; axes = dims (the MPC's axes: planar runs x, y)
    vehicles     names; obstacles: names
    time_s       (S,) trajectory sample times; step (S,) their physics steps
    position_m, velocity_mps   (S, n, 3)
    formation_error_m          (S, n), NaN for a leader or a vehicle in no group
    obstacle_clearance_m       (S, n, obstacles); nearest_clearance_m (S, n); nearest (S, n) index
    commands     dict tick, time_s, vehicle (m,), command_m (m, 3)
    solves       dict vehicle, tick, time_s, nodes, solve_time_s, cost (arrays), status (list)
    kicks        dict tick, time_s, vehicle, kick_m (k, 3)
    events       list of dicts (events.jsonl)
    """

    def __init__(self, path):
        np = _np()
        self.path = os.fspath(path)
        if not os.path.exists(self.path):
            raise PlotError(f"{self.path}: no such folder")
        if not os.path.isdir(self.path):
            raise PlotError(f"{self.path}: not a folder (expected a run folder: skein run --out "
                            "DIR writes one)")
        if not any(os.path.exists(os.path.join(self.path, f)) for f in RUN_FILES):
            # a compare or sweep folder holds run folders: name them
            runs = sorted(e.name for e in os.scandir(self.path)
                          if e.is_dir() and os.path.exists(os.path.join(e.path, "summary.json")))
            hint = (f"; it holds run folders: {', '.join(runs[:5])}{', ...' if len(runs) > 5 else ''}"
                    if runs else "")
            raise PlotError(f"{self.path}: not a run folder (none of {', '.join(RUN_FILES)}; "
                            f"skein run --out DIR writes one){hint}")
        self._summary()
        self._trajectory(np)
        self._clearances(np)
        self._commands(np)
        self._solves(np)
        self._kicks(np)
        self._events()

    def file(self, name):
        return os.path.join(self.path, name)

    # summary.json: the fields the plots use, each checked
    def _summary(self):
        path = self.file("summary.json")
        text = _read_text(path)
        try:
            s = json.loads(text)
        except json.JSONDecodeError as e:
            raise PlotError(f"{path}: not valid JSON (line {e.lineno}, column {e.colno}: {e.msg})") \
                from None
        if not isinstance(s, dict):
            raise PlotError(f"{path}: expected a JSON object, got {type(s).__name__}")
        self.summary = s

        what = {int: "a whole number", str: "a string", list: "a list"}

        def get(key, kinds, allow_none=False, where=None, prefix=""):
            d, name = (where if where is not None else s), prefix + key
            for part in key.split("."):
                if not isinstance(d, dict) or part not in d:
                    raise PlotError(f"{path}: field '{name}' is missing (summary.json has it since "
                                    "skein plot exists: was the run written by an older skein? run "
                                    "it again)")
                d = d[part]
            if d is None and allow_none:
                return None
            if not isinstance(d, kinds) or isinstance(d, bool):
                raise PlotError(f"{path}: field '{name}': {json.dumps(d)[:80]} is not "
                                f"{'a number' if kinds == (int, float) else what[kinds[0]]}")
            if isinstance(d, float) and not math.isfinite(d):
                raise PlotError(f"{path}: field '{name}': {d} is not finite")
            return d

        num = (int, float)
        self.dims = get("dims", (int,))
        if self.dims not in (2, 3):
            raise PlotError(f"{path}: field 'dims': {self.dims} is not 2 or 3")
        self.tick_s = get("tick_s", num)
        self.physics_step_s = get("physics_step_s", num)
        if self.tick_s <= 0 or self.physics_step_s <= 0:
            raise PlotError(f"{path}: fields 'tick_s' {self.tick_s}, 'physics_step_s' "
                            f"{self.physics_step_s}: must be positive")
        self.steps_per_tick = max(1, round(self.tick_s / self.physics_step_s))
        self.v_max = get("limits.v_max_mps", num, allow_none=True)
        self.a_max = get("limits.a_max_mps2", num, allow_none=True)
        self.d_safe = get("limits.d_safe_m", num)
        vehicles = get("vehicles", (list,))
        if not vehicles:
            raise PlotError(f"{path}: field 'vehicles': empty")
        self.vehicles, self.radius_m, self.margin_m, self.kp, self.kd = [], [], [], [], []
        for i, v in enumerate(vehicles):
            if not isinstance(v, dict):
                raise PlotError(f"{path}: field 'vehicles[{i}]': not an object")
            pre = f"vehicles[{i}]."
            self.vehicles.append(get("name", (str,), where=v, prefix=pre))
            self.radius_m.append(get("radius_m", num, where=v, prefix=pre))
            self.margin_m.append(get("margin_m", num, where=v, prefix=pre))
            self.kp.append(get("kp_per_s2", num, where=v, prefix=pre))
            self.kd.append(get("kd_per_s", num, where=v, prefix=pre))
        obstacles = get("obstacles", (list,))
        self.obstacles = []
        for i, o in enumerate(obstacles):
            if not isinstance(o, dict):
                raise PlotError(f"{path}: field 'obstacles[{i}]': not an object")
            self.obstacles.append(get("name", (str,), where=o, prefix=f"obstacles[{i}]."))
        # the tightening per vehicle (empty without an MPC; zeros when nominal)
        self.tightening = {}
        for i, t in enumerate(get("tightening", (list,))):
            if not isinstance(t, dict):
                raise PlotError(f"{path}: field 'tightening[{i}]': not an object")
            pre = f"tightening[{i}]."
            name = get("vehicle", (str,), where=t, prefix=pre)
            if name not in self.vehicles:
                raise PlotError(f"{path}: field '{pre}vehicle': '{name}' is not one of the "
                                f"vehicles ({', '.join(self.vehicles)})")
            margins = get("position_margin_m", (list,), where=t, prefix=pre)
            for m in margins:
                if isinstance(m, bool) or not isinstance(m, num) or not math.isfinite(m):
                    raise PlotError(f"{path}: field 'tightening[{i}].position_margin_m': "
                                    f"{json.dumps(m)} is not a number")
            self.tightening[name] = {
                "position_margin_m": list(margins),
                "d_safe_tightened_m": get("d_safe_tightened_m", num, where=t, prefix=pre)}
        self.robust = bool(s.get("robust", False))

    def _trajectory(self, np):
        path = self.file("trajectory.csv")
        header = ("step,time_s,vehicle,name,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,qw,qx,qy,qz,"
                  "wx_B_radps,wy_B_radps,wz_B_radps").split(",")
        rows = _read_csv(path, header, 3, 13)
        n = len(self.vehicles)
        if not rows:
            raise PlotError(f"{path}: no rows (the run wrote its initial state at least)")
        if len(rows) % n:
            raise PlotError(f"{path}: {len(rows)} rows, not a whole number of samples of the "
                            f"{n} vehicles in summary.json (truncated file?)")
        S = len(rows) // n
        step = np.empty(S, dtype=np.int64)
        state = np.empty((S, n, 13))
        for r, (k, lead, tail) in enumerate(rows):
            s, i = divmod(r, n)
            st = _integer(path, k, "step", lead[0])
            v = _integer(path, k, "vehicle", lead[2])
            if v != i:
                raise PlotError(f"{path}: line {k}: column 'vehicle': {v}, expected {i} (the rows "
                                f"of a sample run over the {n} vehicles in order)")
            if i == 0:
                step[s] = st
            elif st != step[s]:
                raise PlotError(f"{path}: line {k}: column 'step': {st}, expected {step[s]} (the "
                                "sample's first row)")
            state[s, i] = [_number(path, k, header[4 + a], x) for a, x in enumerate(tail)]
        if S > 1 and np.any(np.diff(step) <= 0):
            bad = int(np.argmax(np.diff(step) <= 0)) + 1
            raise PlotError(f"{path}: line {2 + bad * n}: column 'step': {step[bad]} does not "
                            f"follow {step[bad - 1]}")
        if not np.all(np.isfinite(state[:, :, :6])):
            s, i = np.argwhere(~np.isfinite(state[:, :, :6]))[0][:2]
            raise PlotError(f"{path}: line {2 + s * n + i}: a position or velocity is not finite")
        self.step = step
        self.time_s = step * self.physics_step_s
        self.position_m = state[:, :, 0:3]
        self.velocity_mps = state[:, :, 3:6]

    def _clearances(self, np):
        path = self.file("clearances.csv")
        no = len(self.obstacles)
        header = ["step", "time_s", "vehicle", "name", "formation_error_m", "nearest_vehicle",
                  "nearest_vehicle_clearance_m"] + [f"obstacle{o}_clearance_m" for o in range(no)]
        rows = _read_csv(path, header, 3, 3 + no)
        n, S = len(self.vehicles), len(self.step)
        if len(rows) != S * n:
            raise PlotError(f"{path}: {len(rows)} rows, expected {S * n} (one per vehicle at each "
                            f"of trajectory.csv's {S} samples; truncated file?)")
        self.formation_error_m = np.empty((S, n))
        self.nearest = np.empty((S, n), dtype=np.int64)
        self.nearest_clearance_m = np.empty((S, n))
        self.obstacle_clearance_m = np.empty((S, n, no))
        for r, (k, lead, tail) in enumerate(rows):
            s, i = divmod(r, n)
            st = _integer(path, k, "step", lead[0])
            v = _integer(path, k, "vehicle", lead[2])
            if st != self.step[s] or v != i:
                raise PlotError(f"{path}: line {k}: step {st}, vehicle {v}; expected step "
                                f"{self.step[s]}, vehicle {i} (trajectory.csv's samples)")
            self.formation_error_m[s, i] = _number(path, k, header[4], tail[0])
            j = _integer(path, k, header[5], tail[1])
            if not -1 <= j < n or j == i:
                raise PlotError(f"{path}: line {k}: column 'nearest_vehicle': {j} is not another "
                                f"of the {n} vehicles")
            self.nearest[s, i] = j
            self.nearest_clearance_m[s, i] = _number(path, k, header[6], tail[2])
            for o in range(no):
                self.obstacle_clearance_m[s, i, o] = _number(path, k, header[7 + o], tail[3 + o])

    def _commands(self, np):
        path = self.file("commands.csv")
        header = "tick,time_s,vehicle,name,ux_m,uy_m,uz_m".split(",")
        rows = _read_csv(path, header, 3, 3)
        n = len(self.vehicles)
        tick, vehicle, u = [], [], []
        for k, lead, tail in rows:
            tick.append(_integer(path, k, "tick", lead[0]))
            v = _integer(path, k, "vehicle", lead[2])
            if not 0 <= v < n:
                raise PlotError(f"{path}: line {k}: column 'vehicle': {v} is not one of the {n} "
                                "vehicles")
            vehicle.append(v)
            u.append([_number(path, k, header[4 + a], x) for a, x in enumerate(tail)])
        tick = np.array(tick, dtype=np.int64)
        self.commands = {"tick": tick, "time_s": tick * self.tick_s,
                         "vehicle": np.array(vehicle, dtype=np.int64),
                         "command_m": np.array(u, dtype=float).reshape(-1, 3)}

    def _solves(self, np):
        path = self.file("solves.csv")
        header = ("vehicle,name,tick,time_s,status,nodes,solve_time_s,build_time_s,cost,"
                  "disjunctions").split(",")
        rows = _read_csv(path, header, 1, 8)
        n = len(self.vehicles)
        cols = {c: [] for c in ("vehicle", "tick", "nodes", "solve_time_s", "cost")}
        status = []
        for k, lead, tail in rows:
            v = _integer(path, k, "vehicle", lead[0])
            if not -1 <= v < n:
                raise PlotError(f"{path}: line {k}: column 'vehicle': {v} is not one of the {n} "
                                "vehicles (or -1, the fleet)")
            cols["vehicle"].append(v)
            cols["tick"].append(_integer(path, k, "tick", tail[0]))
            if tail[2] not in STATUSES:
                raise PlotError(f"{path}: line {k}: column 'status': '{tail[2][:40]}' is not one of "
                                f"{', '.join(STATUSES)}")
            status.append(tail[2])
            cols["nodes"].append(_integer(path, k, "nodes", tail[3]))
            cols["solve_time_s"].append(_number(path, k, "solve_time_s", tail[4]))
            cols["cost"].append(_number(path, k, "cost", tail[6]))
        self.solves = {c: np.array(v, dtype=np.int64 if c in ("vehicle", "tick", "nodes") else float)
                       for c, v in cols.items()}
        self.solves["time_s"] = self.solves["tick"] * self.tick_s
        self.solves["status"] = status

    def _kicks(self, np):
        path = self.file("disturbances.csv")
        header = "tick,time_s,vehicle,name,wx_m,wy_m,wz_m".split(",")
        rows = _read_csv(path, header, 3, 3)
        tick, vehicle, w = [], [], []
        for k, lead, tail in rows:
            tick.append(_integer(path, k, "tick", lead[0]))
            v = _integer(path, k, "vehicle", lead[2])
            if not 0 <= v < len(self.vehicles):
                raise PlotError(f"{path}: line {k}: column 'vehicle': {v} is not one of the "
                                f"{len(self.vehicles)} vehicles")
            vehicle.append(v)
            w.append([_number(path, k, header[4 + a], x) for a, x in enumerate(tail)])
        tick = np.array(tick, dtype=np.int64)
        self.kicks = {"tick": tick, "time_s": tick * self.tick_s,
                      "vehicle": np.array(vehicle, dtype=np.int64),
                      "kick_m": np.array(w, dtype=float).reshape(-1, 3)}

    def _events(self):
        path = self.file("events.jsonl")
        text = _read_text(path)
        if text and not text.endswith("\n"):
            raise PlotError(f"{path}: line {text.count(chr(10)) + 1}: ends in the middle of a line "
                            "(truncated file?)")
        self.events = []
        for k, line in enumerate(text.splitlines(), start=1):
            try:
                e = json.loads(line)
            except json.JSONDecodeError as err:
                raise PlotError(f"{path}: line {k}: not valid JSON ({err.msg}): '{line[:60]}'") \
                    from None
            if not isinstance(e, dict) or not isinstance(e.get("kind"), str):
                raise PlotError(f"{path}: line {k}: expected an object with a 'kind', got "
                                f"'{line[:60]}'")
            t = e.get("time_s")
            if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t):
                raise PlotError(f"{path}: line {k}: field 'time_s': {json.dumps(t)} is not a number")
            self.events.append(e)

    def crashes(self):
        return [e for e in self.events if e["kind"] == "crash"]

    def collisions(self):
        return [e for e in self.events if e["kind"] == "collision"]

    def crash_step(self, i):
        """The physics step of vehicle i's crash, or None."""
        for e in self.crashes():
            if e.get("vehicle") == self.vehicles[i]:
                return int(e.get("step", round(e["time_s"] / self.physics_step_s)))
        return None


def load_run(path):
    """Reads and checks a run folder; raises PlotError naming the file that is wrong."""
    return Run(path)


# --- the data of each plot ------------------------------------------------------------------------

def clearance_data(run):
    """What clearance.png draws. Per vehicle i: obstacle_m[i] (S, obstacles) FCL clearance to each
    obstacle, NaN after the vehicle's crash (the ground truth stops measuring a wreck against the
    obstacles, and so do its minima); nearest_m[i] (S,) to the nearest vehicle. Lines: zero; the
    MPC's margin (r_v − radius: what its inflated obstacles keep, margin_m[i]); the tightened ones
    margin + m_t, t = 1..N (tightened_m[i]); vehicle pairs: d_safe − r_i − r_j, the least clearance
    ‖p_i − p_j‖∞ ≥ d_safe leaves, and with d_safe + 2 m_N (vehicle_bound_m, vehicle_tightened_m, (S,)
    for the nearest vehicle at each sample). min_obstacle_m / min_vehicle_m: the minima drawn."""
    np = _np()
    n = len(run.vehicles)
    obstacle = run.obstacle_clearance_m.copy()
    for i in range(n):
        cs = run.crash_step(i)
        if cs is not None:
            obstacle[run.step >= cs, i, :] = np.nan
    r = np.array(run.radius_m)
    near = np.where(run.nearest >= 0, run.nearest, 0)
    bound = run.d_safe - r[None, :] - r[near]
    tight = np.full_like(bound, np.nan)
    tightened = []
    for i, name in enumerate(run.vehicles):
        t = run.tightening.get(name)
        m = t["position_margin_m"][1:] if t else []
        tightened.append([run.margin_m[i] + x for x in m])
        if t:
            tight[:, i] = t["d_safe_tightened_m"] - r[i] - r[near[:, i]]
    nearest = np.where(run.nearest >= 0, run.nearest_clearance_m, np.inf)
    fin = np.isfinite(nearest)
    return {
        "time_s": run.time_s, "vehicles": run.vehicles, "obstacles": run.obstacles,
        "obstacle_m": [obstacle[:, i, :] for i in range(n)],
        "nearest_m": [nearest[:, i] for i in range(n)],
        "nearest_vehicle": [run.nearest[:, i] for i in range(n)],
        "margin_m": list(run.margin_m), "tightened_m": tightened,
        "vehicle_bound_m": bound, "vehicle_tightened_m": tight,
        "min_obstacle_m": float(np.nanmin(obstacle)) if np.any(np.isfinite(obstacle)) else math.inf,
        "min_vehicle_m": float(nearest[fin].min()) if fin.any() else math.inf,
    }


def formation_data(run):
    """What formation.png draws: error_m (S, n), NaN where vehicle i is no wingman at the sample;
    mean_m, max_m over every wingman and sample (summary.json's formation_error_m mean and max are
    computed from the same samples)."""
    np = _np()
    e = run.formation_error_m
    ok = np.isfinite(e)
    return {"time_s": run.time_s, "vehicles": run.vehicles, "error_m": e,
            "mean_m": float(e[ok].mean()) if ok.any() else 0.0,
            "max_m": float(e[ok].max()) if ok.any() else 0.0}


def speed_data(run):
    """What speed.png draws: per vehicle the largest |v_a| over the MPC's axes (speed_inf_mps, the
    norm v_max bounds) and the Euclidean speed (speed_mps), (S, n); v_max_mps (None: no bound)."""
    np = _np()
    v = run.velocity_mps[:, :, :run.dims]
    return {"time_s": run.time_s, "vehicles": run.vehicles,
            "speed_inf_mps": np.abs(v).max(axis=2), "speed_mps": np.linalg.norm(v, axis=2),
            "v_max_mps": run.v_max}


def held_commands(run):
    """(S, n, 3): the command each vehicle held during the physics step that ended at each sample
    (commands.csv: a command from tick k holds from physics step k·steps_per_tick); NaN before a
    vehicle's first command."""
    np = _np()
    S, n = len(run.step), len(run.vehicles)
    out = np.full((S, n, 3), np.nan)
    c = run.commands
    for i in range(n):
        sel = c["vehicle"] == i
        start = c["tick"][sel] * run.steps_per_tick
        if not start.size:
            continue
        # the last command that started before the step ending at the sample (sample 0: at it)
        idx = np.searchsorted(start, np.maximum(run.step - 1, 0), side="right") - 1
        have = idx >= 0
        out[have, i] = c["command_m"][sel][idx[have]]
    return out


def acceleration_data(run):
    """What acceleration.png draws, per vehicle (S, n), largest component over the MPC's axes:
    model_mps2 = |k_p (u − p) − k_d v| (the autopilot model's acceleration, what the MPC bounds by
    a_max per axis, with the held command u); flown_mps2 = the flown acceleration, the difference of
    trajectory.csv's velocities between samples over their time step (at the later sample; NaN at
    the first). a_max_mps2 (None: no bound)."""
    np = _np()
    d = run.dims
    u = held_commands(run)[:, :, :d]
    p = run.position_m[:, :, :d]
    v = run.velocity_mps[:, :, :d]
    kp = np.array(run.kp)[None, :, None]
    kd = np.array(run.kd)[None, :, None]
    model = np.abs(kp * (u - p) - kd * v).max(axis=2)
    flown = np.full(model.shape, np.nan)
    if len(run.time_s) > 1:
        dt = np.diff(run.time_s)[:, None, None]
        flown[1:] = np.abs(np.diff(v, axis=0) / dt).max(axis=2)
    return {"time_s": run.time_s, "vehicles": run.vehicles, "model_mps2": model,
            "flown_mps2": flown, "a_max_mps2": run.a_max}


def solve_data(run):
    """What solves.png draws: every solve's time_s, vehicle, solve_time_s and status; infeasible
    (bool: no solution, as summary.json's solves.infeasible counts them) and node_limit (bool)."""
    np = _np()
    s = run.solves
    status = np.array(s["status"], dtype=object)
    return {"time_s": s["time_s"], "vehicle": s["vehicle"], "solve_time_s": s["solve_time_s"],
            "status": s["status"],
            "infeasible": np.array([x not in SOLVED for x in s["status"]], dtype=bool),
            "node_limit": status == "node_limit"}


def position_data(run):
    """What position.png draws: flown_m (S, n, 3) from trajectory.csv and the held command
    commanded_m (S, n, 3) at the same samples (planar runs: z is the altitude)."""
    return {"time_s": run.time_s, "vehicles": run.vehicles, "flown_m": run.position_m,
            "commanded_m": held_commands(run), "axes": "xyz"[:max(run.dims, 2)]}


def kick_data(run):
    """What kicks.png draws: every kick's time_s, vehicle and kick_m (k, 3)."""
    return dict(run.kicks)


# --- drawing --------------------------------------------------------------------------------------

def _colors(n):
    import matplotlib
    cmap = matplotlib.colormaps["tab10"] if n <= 10 else matplotlib.colormaps["viridis"]
    return [cmap(i if n <= 10 else i / max(1, n - 1)) for i in range(n)]


def event_marks(run):
    """The marks every time plot carries: (time_s, kind, text) for each crash (events.jsonl kind
    "crash", the solid world) and each FCL collision episode (kind "collision"), in time order."""
    marks = []
    for e in run.crashes():
        marks.append((float(e["time_s"]), "crash",
                      f"crash: {e.get('vehicle', '?')} into {e.get('with', '?')}"))
    for e in run.collisions():
        marks.append((float(e["time_s"]), "collision",
                      f"collision: {e.get('vehicle', '?')} – {e.get('with', '?')}"))
    return sorted(marks)


def _mark_events(ax, run, legend=True):
    """Crashes (red lines, named) and FCL collisions (orange dashed lines) on a time axis."""
    seen = set()
    for t, kind, text in event_marks(run):
        lab = ("crash" if kind == "crash" else "FCL collision") \
            if legend and kind not in seen else None
        seen.add(kind)
        if kind == "crash":
            ax.axvline(t, color="red", lw=1.6, alpha=0.8, label=lab)
            ax.annotate(text, (t, 1.0), xycoords=("data", "axes fraction"), rotation=90,
                        va="top", ha="right", fontsize=7, color="red")
        else:
            ax.axvline(t, color="darkorange", lw=1.0, ls="--", alpha=0.9, label=lab)


def _finish(fig, ax_list, run, path, fmt):
    for ax in ax_list:
        ax.set_xlim(0, max(float(run.time_s[-1]), run.tick_s))
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, format=fmt, dpi=110)
    import matplotlib.pyplot as plt
    plt.close(fig)


def _title(run, what):
    s = run.summary
    label = str(s.get("scenario", "?")) + (f" [{s['variant']}]" if s.get("variant") else "")
    return f"{label} — {what}"


def plot_clearance(run, path, fmt):
    plt = _plt()
    np = _np()
    d = clearance_data(run)
    n, no = len(run.vehicles), len(run.obstacles)
    col = _colors(max(n, no))
    fig, axes = plt.subplots(2, 1, figsize=(10, 7.5), sharex=True)
    t = d["time_s"]
    ax = axes[0]
    lines_top = [0.0]
    if no == 0:
        ax.text(0.5, 0.5, "no obstacles in this scenario", transform=ax.transAxes, ha="center")
    elif n * no <= 12:
        styles = ["-", "--", ":", "-."]
        for i in range(n):
            for o in range(no):
                ax.plot(t, d["obstacle_m"][i][:, o], color=col[o], ls=styles[i % 4], lw=1.3,
                        label=f"{run.vehicles[i]} – {run.obstacles[o]}")
    else:
        per_obstacle = np.nanmin(np.stack(d["obstacle_m"]), axis=0)  # (S, obstacles)
        oc = _colors(no)
        for o in range(no):
            ax.plot(t, per_obstacle[:, o], color=oc[o], lw=1.2 if no <= 12 else 0.6,
                    label=f"{run.obstacles[o]} (closest vehicle)" if no <= 12 else None)
        if no > 12:
            ax.plot(t, np.nanmin(per_obstacle, axis=1), color="black", lw=1.2,
                    label="closest obstacle, any vehicle")
    ax.axhline(0.0, color="red", lw=1.2, label="contact (0)")
    margins = sorted(set(d["margin_m"]))
    for k, m in enumerate(margins):
        ax.axhline(m, color="black", lw=1.0, ls=":", label="MPC margin r_v − r" if k == 0 else None)
    lines_top += margins
    tight = [x for tv in d["tightened_m"] for x in tv]
    if tight and max(tight) > max(margins, default=0) + 1e-12:
        lo, hi = min(tight), max(tight)
        ax.axhspan(lo, hi, color="tab:green", alpha=0.12,
                   label=f"tightened: margin + m_t, t = 1..N ({lo:.2f}–{hi:.2f} m)")
        ax.axhline(hi, color="tab:green", lw=1.0, ls="--")
        lines_top.append(hi)
    ax.set_ylabel("clearance to obstacles [m]")
    ax.set_title(_title(run, f"FCL clearance (min {d['min_obstacle_m']:.3f} m to obstacles, "
                              f"{d['min_vehicle_m']:.3f} m between vehicles)"), fontsize=10)
    _clip(ax, [x for x in d["obstacle_m"]], lines_top)
    _mark_events(ax, run)
    _legend(ax, ncol=2)
    ax = axes[1]
    if n == 1:
        ax.text(0.5, 0.5, "one vehicle: no vehicle pairs", transform=ax.transAxes, ha="center")
    else:
        _per_vehicle(ax, t, np.stack(d["nearest_m"], axis=1), run, "{} to its nearest",
                     fleet="min")
        ax.axhline(0.0, color="red", lw=1.2, label="contact (0)")
        b = d["vehicle_bound_m"]
        ax.plot(t, _np().nanmin(b, axis=1), color="black", ls=":", lw=1.0,
                label="d_safe − r_i − r_j (∞-norm d_safe)")
        tt = d["vehicle_tightened_m"]
        have = _np().isfinite(tt)
        if have.any() and _np().nanmax(tt - b) > 1e-12:
            ax.plot(t, _np().nanmax(tt, axis=1), color="tab:green", ls="--", lw=1.0,
                    label="tightened d_safe + 2 m_N − r_i − r_j")
        _clip(ax, d["nearest_m"], [0.0, float(_np().nanmax(tt)) if have.any() else 0.0,
                                   float(_np().nanmax(b))])
        _legend(ax, ncol=2)
    ax.set_ylabel("clearance to nearest vehicle [m]")
    ax.set_xlabel("time [s]")
    _mark_events(ax, run, legend=False)
    _finish(fig, axes, run, path, fmt)


def _clip(ax, series, lines, cap=None, unit="m"):
    """A y range that shows the lines near zero: far values (30 m to a wall at the other end) are
    cut at `cap`, by default three times the highest line (at least 3), said on the axis."""
    np = _np()
    vals = np.concatenate([np.asarray(s, dtype=float).ravel() for s in series]) if series else \
        np.zeros(1)
    vals = vals[np.isfinite(vals)]
    if not vals.size:
        return
    lo = min(float(vals.min()), min(lines, default=0.0))
    if cap is None:
        cap = max(3.0, 3.0 * max(lines, default=0.0))
    hi = float(vals.max())
    pad = 0.05 * (min(hi, cap) - lo + 1e-9)
    if hi > cap:
        ax.set_ylim(lo - pad, cap)
        ax.text(0.995, 0.02, f"axis cut at {cap:.3g} {unit} (largest {hi:.3g} {unit})",
                transform=ax.transAxes, fontsize=7, va="bottom", ha="right", color="gray")
    else:
        ax.set_ylim(lo - pad, hi + pad)


def _legend(ax, ncol=1):
    """A legend when something is labelled (more than 10 vehicles are drawn without labels)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="best", ncol=ncol)


def _per_vehicle(ax, t, y, run, label_fmt="{}", lw=1.2, ls="-", fleet="max"):
    """One line per vehicle, labelled up to 10 vehicles; beyond, thin lines and the fleet's
    max (or min) in black."""
    np = _np()
    col = _colors(len(run.vehicles))
    many = len(run.vehicles) > 10
    for i, name in enumerate(run.vehicles):
        ax.plot(t, y[:, i], color=col[i], lw=0.5 if many else lw, ls=ls, alpha=0.6 if many else 1,
                label=None if many else label_fmt.format(name))
    if many and fleet and np.isfinite(y).any(axis=1).any():
        agg = np.nanmax(y, axis=1) if fleet == "max" else np.nanmin(y, axis=1)
        ax.plot(t, agg, color="black", lw=1.2, ls=ls, label=label_fmt.format(f"fleet {fleet}"))


def plot_formation(run, path, fmt):
    plt = _plt()
    d = formation_data(run)
    fig, ax = plt.subplots(figsize=(10, 4.2))
    np = _np()
    if np.isfinite(d["error_m"]).any():
        _per_vehicle(ax, d["time_s"], d["error_m"], run)
        ax.axhline(d["mean_m"], color="gray", ls="--", lw=1.0, label=f"mean {d['mean_m']:.3f} m")
    else:
        ax.text(0.5, 0.5, "no wingmen: no formation error", transform=ax.transAxes, ha="center")
    ax.set_ylabel("formation error ‖p_i − p_leader − offset_i‖ [m]")
    ax.set_xlabel("time [s]")
    ax.set_title(_title(run, f"formation error (max {d['max_m']:.3f} m)"), fontsize=10)
    _mark_events(ax, run)
    _legend(ax)
    _finish(fig, [ax], run, path, fmt)


def plot_speed(run, path, fmt):
    plt = _plt()
    d = speed_data(run)
    fig, ax = plt.subplots(figsize=(10, 4.2))
    _per_vehicle(ax, d["time_s"], d["speed_inf_mps"], run, "{} max |v_a|")
    _per_vehicle(ax, d["time_s"], d["speed_mps"], run, "{} ‖v‖", lw=0.7, ls=":")
    if d["v_max_mps"] is not None:
        ax.axhline(d["v_max_mps"], color="red", lw=1.2, label=f"v_max {d['v_max_mps']:g} m/s")
    ax.set_ylabel("speed [m/s]")
    ax.set_xlabel("time [s]")
    ax.set_title(_title(run, "speed: largest axis component (what v_max bounds) and norm"),
                 fontsize=10)
    _mark_events(ax, run)
    _legend(ax, ncol=2)
    _finish(fig, [ax], run, path, fmt)


def plot_acceleration(run, path, fmt):
    plt = _plt()
    d = acceleration_data(run)
    fig, ax = plt.subplots(figsize=(10, 4.2))
    _per_vehicle(ax, d["time_s"], d["model_mps2"], run, "{} model |k_p(u−p) − k_d v|")
    _per_vehicle(ax, d["time_s"], d["flown_mps2"], run, "{} flown |Δv/Δt|", lw=0.6, ls=":")
    cap = None
    if d["a_max_mps2"] is not None:
        ax.axhline(d["a_max_mps2"], color="red", lw=1.2, label=f"a_max {d['a_max_mps2']:g} m/s²")
        cap = 2.0 * d["a_max_mps2"]  # the flown acceleration spikes at kicks and contacts
    _clip(ax, [d["model_mps2"], d["flown_mps2"]], [0.0], cap=cap, unit="m/s²")
    ax.set_ylabel("acceleration, largest axis component [m/s²]")
    ax.set_xlabel("time [s]")
    ax.set_title(_title(run, "acceleration against a_max (per axis)"), fontsize=10)
    _mark_events(ax, run)
    _legend(ax, ncol=2)
    _finish(fig, [ax], run, path, fmt)


def plot_solves(run, path, fmt):
    plt = _plt()
    np = _np()
    d = solve_data(run)
    fig, ax = plt.subplots(figsize=(10, 4.2))
    n = len(run.vehicles)
    col = _colors(n)
    ms = 1e3 * d["solve_time_s"]
    if not len(ms):
        ax.text(0.5, 0.5, "no solves", transform=ax.transAxes, ha="center")
    for i in sorted(set(d["vehicle"].tolist())):
        sel = (d["vehicle"] == i) & ~d["infeasible"]
        name = run.vehicles[i] if i >= 0 else "fleet"
        ax.plot(d["time_s"][sel], ms[sel], ".", ms=3, color=col[i] if i >= 0 else "black",
                label=name if n <= 10 else None)
    bad = d["infeasible"]
    if bad.any():
        ax.plot(d["time_s"][bad], ms[bad], "x", color="red", ms=7, mew=1.5,
                label=f"infeasible ({int(bad.sum())})")
    nl = d["node_limit"]
    if nl.any():
        ax.plot(d["time_s"][nl], ms[nl], "s", mfc="none", color="purple", ms=6,
                label=f"node limit ({int(nl.sum())})")
    if len(ms) and np.all(ms > 0):
        ax.set_yscale("log")
    ax.set_ylabel("solve time [ms]")
    ax.set_xlabel("time [s]")
    ax.set_title(_title(run, f"{len(ms)} solves, {int(bad.sum())} infeasible"), fontsize=10)
    _mark_events(ax, run)
    _legend(ax, ncol=2)
    _finish(fig, [ax], run, path, fmt)


def plot_position(run, path, fmt):
    plt = _plt()
    d = position_data(run)
    axes_names = d["axes"]
    fig, axes = plt.subplots(len(axes_names), 1, figsize=(10, 2.6 * len(axes_names) + 0.6),
                             sharex=True)
    col = _colors(len(run.vehicles))
    for a, ax in enumerate(axes):
        for i, name in enumerate(run.vehicles):
            lab = len(run.vehicles) <= 10 and a == 0
            ax.plot(d["time_s"], d["flown_m"][:, i, a], color=col[i], lw=1.2,
                    label=f"{name} flown" if lab else None)
            ax.step(d["time_s"], d["commanded_m"][:, i, a], where="pre", color=col[i], lw=0.8,
                    ls="--", label=f"{name} commanded" if lab else None)
        ax.set_ylabel(f"{axes_names[a]} [m]")
        _mark_events(ax, run, legend=a == 0)
    axes[0].set_title(_title(run, "commanded (dashed, held) against flown position"), fontsize=10)
    _legend(axes[0], ncol=2)
    axes[-1].set_xlabel("time [s]")
    _finish(fig, axes, run, path, fmt)


def plot_kicks(run, path, fmt):
    plt = _plt()
    d = kick_data(run)
    fig, ax = plt.subplots(figsize=(10, 4.2))
    col = _colors(len(run.vehicles))
    marks = {"x": "o", "y": "s", "z": "^"}
    if not len(d["tick"]):
        ax.text(0.5, 0.5, "no position kicks in this run", transform=ax.transAxes, ha="center")
    for i, name in enumerate(run.vehicles):
        sel = d["vehicle"] == i
        for a, axn in enumerate("xyz"[:run.dims]):
            ax.plot(d["time_s"][sel], d["kick_m"][sel, a], marks[axn], ms=3.5, color=col[i],
                    mfc="none" if a else col[i],
                    label=f"{name} w_{axn}" if len(run.vehicles) <= 10 else None)
    ax.axhline(0.0, color="black", lw=0.6)
    ax.set_ylabel("kick [m]")
    ax.set_xlabel("time [s]")
    ax.set_title(_title(run, f"position kicks ({len(d['tick'])})"), fontsize=10)
    _mark_events(ax, run)
    _legend(ax, ncol=3)
    _finish(fig, [ax], run, path, fmt)


DRAW = {"clearance": plot_clearance, "formation": plot_formation, "speed": plot_speed,
        "acceleration": plot_acceleration, "solves": plot_solves, "position": plot_position,
        "kicks": plot_kicks}
CAPTIONS = {
    "clearance": "FCL signed clearance of every vehicle to each obstacle (top) and to its nearest "
                 "vehicle (bottom) at trajectory.csv's samples (clearances.csv). Red: contact; "
                 "dotted: the MPC's margin r_v − r (its obstacles are inflated by r_v); green: the "
                 "tightened margins m_t of the robust MPC added to it (t = 1..N). Bottom: the least "
                 "clearance d_safe (∞-norm) leaves, and with the tightened d_safe.",
    "formation": "Each wingman's distance from its slot relative to its leader, in the groups the "
                 "controller flies at the time (the summary's formation error is its mean and max).",
    "speed": "Largest axis component of the velocity (what v_max bounds, per axis) and the norm "
             "(dotted), from trajectory.csv.",
    "acceleration": "The controller model's acceleration k_p(u − p) − k_d v with the held command "
                    "u (what the MPC bounds by a_max per axis), and the flown acceleration "
                    "(velocity difference between samples, dotted).",
    "solves": "Time of every MPC solve (solves.csv); red crosses: no solution (infeasible, "
              "node limit without a feasible point, error).",
    "position": "Flown position (solid) and the command held at the time (dashed), per axis.",
    "kicks": "The position kicks w applied to each vehicle (disturbances.csv).",
}


def _summary_rows(run):
    s = run.summary

    def g(*keys):
        d = s
        for k in keys:
            if not isinstance(d, dict) or k not in d:
                return None
            d = d[k]
        return d

    def fmt(v, unit=""):
        if v is None:
            return "—"
        if isinstance(v, bool):
            return "yes" if v else "no"
        if isinstance(v, float):
            return f"{v:.4g}{unit}"
        return f"{v}{unit}"
    ms = lambda v: None if v is None else 1e3 * v  # noqa: E731
    return [
        ("scenario", fmt(g("scenario")) + (f" [{g('variant')}]" if g("variant") else "")),
        ("file", fmt(g("file"))), ("seed", fmt(g("seed"))),
        ("scheme", fmt(g("scheme")) + (", robust" if g("robust") else ", nominal")),
        ("world", fmt(g("physics_obstacles"))),
        ("success", fmt(g("success"))),
        ("failures", "; ".join(map(str, g("failures") or [])) or "none"),
        ("crashes", fmt(g("crashes", "count"))),
        ("FCL collisions", fmt(g("collisions", "total"))),
        ("max penetration", fmt(g("collisions", "max_penetration_m"), " m")),
        ("min clearance vehicle–obstacle", fmt(g("min_clearance", "vehicle_obstacle_m"), " m")),
        ("min clearance vehicle–vehicle", fmt(g("min_clearance", "vehicle_vehicle_m"), " m")),
        ("formation error mean / max", f"{fmt(g('formation_error_m', 'mean'), ' m')} / "
                                       f"{fmt(g('formation_error_m', 'max'), ' m')}"),
        ("solves (infeasible)", f"{fmt(g('solves', 'count'))} ({fmt(g('solves', 'infeasible'))})"),
        ("solve time median / p99", f"{fmt(ms(g('solves', 'time_median_s')), ' ms')} / "
                                    f"{fmt(ms(g('solves', 'time_p99_s')), ' ms')}"),
        ("v_max / a_max / d_safe", f"{fmt(run.v_max, ' m/s')} / {fmt(run.a_max, ' m/s²')} / "
                                   f"{fmt(run.d_safe, ' m')}"),
        ("simulated", fmt(g("sim_time_s"), " s") + (" (interrupted)" if g("interrupted") else "")),
        ("trajectory hash", fmt(g("trajectory_hash"))),
    ]


def write_index(run, out, files):
    e = html.escape
    rows = "\n".join(f"<tr><th>{e(k)}</th><td>{e(str(v))}</td></tr>"
                     for k, v in _summary_rows(run))
    ev = [x for x in run.events if x["kind"] in ("crash", "collision")]
    events = ""
    if ev:
        events = "<h2>Crashes and collisions</h2>\n<table>\n" + "\n".join(
            f"<tr><td>{x['time_s']:.3f} s</td><td>{e(x['kind'])}</td><td>"
            f"{e(str(x.get('detail', '')))}</td></tr>" for x in ev) + "\n</table>\n"
    notes = "".join(f"<li>{e(str(n))}</li>" for n in run.summary.get("notes") or [])
    robust = "".join(f"<li>{e(str(n))}</li>" for n in run.summary.get("robustness") or [])
    figs = "\n".join(
        f'<figure><img src="{e(os.path.basename(f))}" alt="{e(name)}"><figcaption><b>{e(name)}'
        f"</b>: {e(CAPTIONS[name])}</figcaption></figure>" for name, f in files)
    title = e(_title(run, "time series"))
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; max-width: 1150px; }}
table {{ border-collapse: collapse; margin-bottom: 1em; }}
th, td {{ border: 1px solid #ccc; padding: 3px 8px; text-align: left; font-size: 0.9em; }}
figure {{ margin: 1.5em 0; }} img {{ max-width: 100%; }} figcaption {{ font-size: 0.9em; }}
</style></head><body>
<h1>{title}</h1>
<p>Run folder: <code>{e(os.path.abspath(run.path))}</code> (written by <code>skein plot</code>).</p>
<h2>Summary</h2>
<table>
{rows}
</table>
{events}{"<h2>Robustness</h2><ul>" + robust + "</ul>" if robust else ""}
{"<h2>Notes</h2><ul>" + notes + "</ul>" if notes else ""}
<h2>Plots</h2>
{figs}
</body></html>
"""
    path = os.path.join(out, "index.html")
    with open(path, "w", encoding="utf-8") as f:
        f.write(page)
    return path


def write_plots(run_dir, out=None, fmt="png"):
    """Reads the run folder and writes every plot and index.html into `out` (default
    RUN/plots); returns the paths written (index.html last). Raises PlotError on bad input."""
    if fmt not in ("png", "svg"):
        raise PlotError(f"--format {fmt}: must be png or svg")
    _plt()
    run = load_run(run_dir)
    given = out is not None
    out = os.fspath(out) if given else os.path.join(run.path, "plots")
    what = f"--out {out}" if given else f"{out} (the default folder; --out DIR for another)"
    if os.path.exists(out) and not os.path.isdir(out):
        raise PlotError(f"{what}: exists and is not a folder")
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise PlotError(f"{what}: cannot create the folder: {e.strerror}") from None
    if not os.access(out, os.W_OK):
        raise PlotError(f"{what}: folder is not writable")
    files = []
    try:
        with warnings.catch_warnings():
            # numpy's "All-NaN slice" where no vehicle is measured at a sample (NaN is meant there)
            warnings.simplefilter("ignore", RuntimeWarning)
            for name in PLOTS:
                path = os.path.join(out, f"{name}.{fmt}")
                DRAW[name](run, path, fmt)
                files.append((name, path))
        index = write_index(run, out, files)
    except OSError as e:
        raise PlotError(f"{e.filename or out}: cannot write: {e.strerror}") from None
    return [p for _, p in files] + [index]


def main(argv=None, prog="python3 -m skein.plot"):
    """The command line; returns the exit status (0 written, 2 bad input, 3 internal error)."""
    ap = argparse.ArgumentParser(
        prog=prog,
        description="Time-series plots of a run folder (clearances with the tightened margins, "
                    "formation error, speed and acceleration against their limits, solve times "
                    "with infeasible solves marked, commanded against flown position, kicks): one "
                    "image per plot and an index.html with the summary table. docs/python.md, "
                    "\"Time-series plots\".")
    ap.add_argument("run", metavar="RUN",
                    help="run folder, written by `skein run --out` or skein.run(..., out=...)")
    ap.add_argument("--out", metavar="DIR",
                    help="folder for the plots and index.html (default RUN/plots; created, its "
                         "plot files replaced)")
    ap.add_argument("--format", default="png", choices=("png", "svg"),
                    help="image format of the plots (default png)")
    args = ap.parse_args(argv)
    try:
        written = write_plots(args.run, args.out, args.format)
    except PlotError as e:
        print(f"skein: error: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # never a traceback for the user: the CLI's "internal error", exit 3
        print(f"skein: internal error: plot: {type(e).__name__}: {e}", file=sys.stderr)
        return 3
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
