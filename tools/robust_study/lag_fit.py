#!/usr/bin/python3
"""The lag state's residual (docs/robust_design.md §9.2): how well does a first-order lag of the real
acceleration behind the commanded one predict the physics between a vehicle's updates?

Per axis x = [p; v; a], p' = v, v' = a, a' = (kp (u - p) - kd v - a) / tau_l (tau_l = 0: today's
[p; v] model). For every pair of consecutive updates (commands.csv) of every vehicle, the state
measured at the first (position + that tick's kick, velocity, a = g (R e_z)_xy / (R e_z)_z from the
logged attitude: the horizontal specific force with the altitude held) is propagated tick by tick
under the held command, with the kicks inside the step added where they land, and compared with
the state logged at the second. Planar runs (x, y) only.

    /usr/bin/python3 tools/robust_study/lag_fit.py RUN_DIR... [--lags 0,0.035,0.04,0.045,0.05]
    /usr/bin/python3 tools/robust_study/lag_fit.py RUN_DIR... --lags 0.045 --tube KP KV
RUN_DIR: `skein run ... --out RUN_DIR` folders (trajectory.csv, commands.csv, disturbances.csv,
solves.csv). With --tube (controller.tube.gain_p/gain_v, §9.3) the setpoint moves at every tick:
the steps are a vehicle's updates (solves.csv), the reference r of a step is recovered from the
setpoint of its first tick, u = r + kp (p - r) + kv v, and the prediction is the closed loop.
"""
import argparse, csv
import numpy as np
from scipy.linalg import expm

KP, KD, TICK, G = 4.0, 3.0, 0.1, 9.80665
LOG_DT = 0.025   # trajectory.csv row spacing (every 10 physics steps of 2.5 ms)


def load(run):
    tr = {}
    for r in csv.DictReader(open(run + '/trajectory.csv')):
        n = round(float(r['time_s']) / LOG_DT)
        w, x, y, z = (float(r[k]) for k in ('qw', 'qx', 'qy', 'qz'))
        ez = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
        tr[(int(r['vehicle']), n)] = (np.array([float(r['x_m']), float(r['y_m'])]),
                                      np.array([float(r['vx_mps']), float(r['vy_mps'])]),
                                      G * ez[:2] / ez[2])
    cmds = {}
    for r in csv.DictReader(open(run + '/commands.csv')):
        cmds.setdefault(int(r['vehicle']), []).append(
            (int(r['tick']), np.array([float(r['ux_m']), float(r['uy_m'])])))
    kicks = {(int(r['vehicle']), int(r['tick'])): np.array([float(r['wx_m']), float(r['wy_m'])])
             for r in csv.DictReader(open(run + '/disturbances.csv'))}
    return tr, cmds, kicks


def tick_model(lag_s):
    if lag_s <= 0:
        Ac = np.array([[0, 1, 0], [-KP, -KD, 0], [0, 0, 0]]); Bc = np.array([[0], [KP], [0]])
    else:
        Ac = np.array([[0, 1, 0], [0, 0, 1], [-KP / lag_s, -KD / lag_s, -1 / lag_s]])
        Bc = np.array([[0], [0], [KP / lag_s]])
    M = np.zeros((4, 4)); M[:3, :3] = Ac * TICK; M[:3, 3:] = Bc * TICK
    E = expm(M)
    return E[:3, :3], E[:3, 3]


def update_ticks(run):
    ups = {}
    for r in csv.DictReader(open(run + '/solves.csv')):
        ups.setdefault(int(r['vehicle']), []).append(int(r['tick']))
    return ups


def residuals(runs, lag_s, tube=None):
    A, B = tick_model(lag_s)
    K = np.zeros(3) if tube is None else np.array([tube[0], tube[1], 0.0])
    per = int(round(TICK / LOG_DT))
    out = []
    for run in runs:
        tr, cmds, kicks = load(run)
        if tube is not None:
            # the reference of each update, from the setpoint at its tick
            ups = update_ticks(run)
            at = {(v, k): u for v, lst in cmds.items() for k, u in lst}
            refs = {}
            for v, ticks in ups.items():
                lst = []
                for k in ticks:
                    if (v, k) not in at or (v, per * k) not in tr:
                        continue
                    p, vel, _ = tr[(v, per * k)]
                    p = p + kicks.get((v, k), 0.0)
                    lst.append((k, (at[(v, k)] - K[0] * p - K[1] * vel) / (1.0 - K[0])))
                refs[v] = lst
            cmds = refs
        for v, lst in cmds.items():
            for (k, u), (k2, _) in zip(lst[:-1], lst[1:]):
                if (v, per * k) not in tr or (v, per * k2) not in tr:
                    continue
                p, vel, a = tr[(v, per * k)]
                p = p + kicks.get((v, k), 0.0)   # the log has the pre-kick pose of a kick tick
                X = [np.array([p[i], vel[i], a[i] if lag_s > 0 else 0.0]) for i in range(2)]
                for j in range(k + 1, k2 + 1):
                    for i in range(2):
                        # the hold law, or the tube's setpoint r + K (x - [r; 0; 0])
                        ui = u[i] + K @ (X[i] - np.array([u[i], 0.0, 0.0]))
                        X[i] = A @ X[i] + B * ui
                        if j < k2 and (v, j) in kicks:
                            X[i][0] += kicks[(v, j)][i]
                p2, v2, a2 = tr[(v, per * k2)]
                for i in range(2):
                    out.append((p2[i] - X[i][0], v2[i] - X[i][1], a2[i] - X[i][2]))
    return np.array(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('runs', nargs='+')
    ap.add_argument('--lags', default='0,0.035,0.04,0.045,0.05')
    ap.add_argument('--tube', nargs=2, type=float, metavar=('KP', 'KV'))
    args = ap.parse_args()
    for lag in (float(s) for s in args.lags.split(',')):
        R = np.abs(residuals(args.runs, lag, args.tube))
        print(f'tau_l = {lag:.3f} s, {len(R)} axis-steps: |r_p| max {R[:, 0].max():.4f} '
              f'p99 {np.percentile(R[:, 0], 99):.4f} m, |r_v| max {R[:, 1].max():.4f} '
              f'p99 {np.percentile(R[:, 1], 99):.4f} m/s' +
              (f', |r_a| max {R[:, 2].max():.3f} m/s^2' if lag > 0 else ''))


if __name__ == '__main__':
    main()
