"""Case 1 flown by a hand-written Python PD controller through the step API, against the MPC.

    python3 examples/pd_case1.py            # after scripts/setup.sh, or in a venv with the wheel

The PD controller commands position setpoints (what the MPC commands too): the leader aims at a
carrot c = p + Kp (r - p) - Kd v, at most `reach` ahead, where r is a waypoint above the
triangle's apex and then the target; each wingman aims at the leader's position plus its slot in
the line (1 m, 2 m to the right). It knows nothing of the obstacle's shape or of the other
vehicles: FCL, the same ground truth as in every run, says what came of it. The MPC plans around
the triangle and keeps the formation.
"""
import time

import numpy as np

import skein

KP, KD, REACH = 0.8, 0.35, 1.5          # gain on the position error, damping on the velocity, m
WAYPOINT = np.array([12.0, 3.0])         # 2 m above the triangle's apex (12, 1)
SLOTS = np.array([[0.0, 0.0], [0.0, -1.0], [0.0, -2.0]])   # the line of case 1, leader first


def carrot(p, v, r):
    step = KP * (r - p) - KD * v
    n = np.linalg.norm(step)
    return p + (step * REACH / n if n > REACH else step)


def pd_controller(sim, state):
    p, v = state.position[:, :2], state.velocity[:, :2]
    target = np.array(sim.scenario.targets[0]["position_m"])
    if np.linalg.norm(p[0] - WAYPOINT) < 0.5:
        sim.waypoint_passed = True
    leader_goal = target if getattr(sim, "waypoint_passed", False) else WAYPOINT
    u = np.empty((3, 2))
    u[0] = carrot(p[0], v[0], leader_goal)
    for i in (1, 2):
        u[i] = carrot(p[i], v[i], p[0] + SLOTS[i])
    return u


def report(label, r, wall):
    s = r.summary
    t = s["targets"][0]
    reached = "missed" if t["reached_s"] is None else f"{t['reached_s']:.2f} s"
    c = s["min_clearance"]
    vo = ("" if c["vehicle_obstacle_exact"] else "> ") + f"{c['vehicle_obstacle_m']:.3f}"
    vv = ("" if c["vehicle_vehicle_exact"] else "> ") + f"{c['vehicle_vehicle_m']:.3f}"
    print(f"{label:<14}{s['collisions']['total']:>11}{vo:>12}{vv:>12}{s['formation_error_m']['mean']:>12.3f}"
          f"{reached:>12}{s['sim_time_s'] / wall:>10.0f}x")
    for e in r.collisions():
        print(f"{'':<14}FCL: {e['vehicle']} hit {e['with']} at t = {e['time_s']:.2f} s, "
              f"depth {1000 * e['depth_m']:.1f} mm")


sc = skein.Scenario.load(skein.scenarios.path("case1"))
print(f"{'controller':<14}{'collisions':>11}{'v-o [m]':>12}{'v-v [m]':>12}{'formation':>12}"
      f"{'target':>12}{'speed':>11}")
t0 = time.perf_counter()
mpc = skein.run(sc)
report("MPC", mpc, time.perf_counter() - t0)
sim = skein.Simulation(sc)
t0 = time.perf_counter()
pd = sim.run(pd_controller)
report("Python PD", pd, time.perf_counter() - t0)
