#!/usr/bin/python3
"""Prototype of `skein identify` (docs/robust_design.md §4): the one-step prediction residual of the
controller's model against the Bullet run in a `skein run` output folder.

For every vehicle and every pair of consecutive updates k -> k' (k' - k = the vehicle's gap, 2 ticks in
case 3) it takes the measured state at k (logged state at t_k plus the kick applied at tick k: kicks are
applied at the start of a tick, before the measurement), the command sent at k, predicts
x1 = A x0 + B u with the exact ZOH model (kp, kd, step = gap * tick), and compares with the measured
state at k'. Two residuals per axis:
  total  r   = x_meas(k') - x1                      (what W must contain, kicks included)
  model  r_m = r - sum_{kicks at k < j <= k'} e^{Ac (t_k' - t_j)} [w_j; 0]   (physics mismatch only)
Usage: identify.py RUN_DIR [--kp 4 --kd 3 --tick 0.1 --dims 2] [--json]
"""
import argparse, csv, json, math, sys, os
from collections import defaultdict
import numpy as np
from scipy.linalg import expm


def zoh(kp, kd, h):
    Ac = np.array([[0.0, 1.0], [-kp, -kd]])
    Bc = np.array([[0.0], [kp]])
    M = np.zeros((3, 3)); M[:2, :2] = Ac * h; M[:2, 2:] = Bc * h
    E = expm(M)
    return E[:2, :2], E[:2, 2], Ac


def load(run, tick=0.1):
    traj = defaultdict(dict)   # vehicle -> time key (ms) -> (p[2], v[2])
    with open(os.path.join(run, 'trajectory.csv')) as f:
        for r in csv.DictReader(f):
            key = round(float(r['time_s']) * 1000)
            traj[int(r['vehicle'])][key] = (np.array([float(r['x_m']), float(r['y_m'])]),
                                            np.array([float(r['vx_mps']), float(r['vy_mps'])]))
    cmds = defaultdict(dict)   # vehicle -> tick -> u
    names = {}
    with open(os.path.join(run, 'commands.csv')) as f:
        for r in csv.DictReader(f):
            cmds[int(r['vehicle'])][int(r['tick'])] = np.array([float(r['ux_m']), float(r['uy_m'])])
            names[int(r['vehicle'])] = r['name']
    kicks = defaultdict(dict)
    p = os.path.join(run, 'disturbances.csv')
    if os.path.exists(p):
        with open(p) as f:
            for r in csv.DictReader(f):
                kicks[int(r['vehicle'])][int(r['tick'])] = np.array([float(r['wx_m']), float(r['wy_m'])])
    fallback = defaultdict(set)
    p = os.path.join(run, 'events.jsonl')
    if os.path.exists(p):
        with open(p) as f:
            for line in f:
                e = json.loads(line)
                if e.get('kind') == 'fallback' and 'vehicle' in e:
                    fallback[e['vehicle']].add(int(round(e['time_s'] / tick)))
    fallback = {v: fallback.get(n, set()) for v, n in names.items()}
    return traj, cmds, kicks, fallback


def residuals(run, kp=4.0, kd=3.0, tick=0.1):
    traj, cmds, kicks, fallback = load(run, tick)
    out = {}
    for veh in sorted(cmds):
        ticks = sorted(cmds[veh])
        rows = []
        for k, k2 in zip(ticks[:-1], ticks[1:]):
            gap = k2 - k
            A, B, Ac = zoh(kp, kd, gap * tick)
            t0, t1 = round(k * tick * 1000), round(k2 * tick * 1000)
            if t0 not in traj[veh] or t1 not in traj[veh]:
                continue
            w0 = kicks[veh].get(k, np.zeros(2))
            w1 = kicks[veh].get(k2, np.zeros(2))
            p0, v0 = traj[veh][t0]; p0 = p0 + w0
            p1, v1 = traj[veh][t1]; p1 = p1 + w1
            u = cmds[veh][k]
            for a in range(2):
                x0 = np.array([p0[a], v0[a]])
                x1 = A @ x0 + B * u[a]
                r = np.array([p1[a], v1[a]]) - x1
                rk = np.zeros(2)
                for j in range(k + 1, k2 + 1):
                    if j in kicks[veh]:
                        rk += expm(Ac * (k2 - j) * tick) @ np.array([kicks[veh][j][a], 0.0])
                rows.append(dict(tick=k, axis=a, rp=r[0], rv=r[1], mp=r[0] - rk[0], mv=r[1] - rk[1],
                                 fallback=(k in fallback[veh]),
                                 acc=kp * (u[a] - p0[a]) - kd * v0[a]))
        out[veh] = rows
    return out


def summary(rows, key):
    x = np.abs(np.array([r[key] for r in rows])) if rows else np.zeros(1)
    return dict(max=float(x.max()), p99=float(np.percentile(x, 99)), p90=float(np.percentile(x, 90)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('run'); ap.add_argument('--kp', type=float, default=4.0)
    ap.add_argument('--kd', type=float, default=3.0); ap.add_argument('--tick', type=float, default=0.1)
    ap.add_argument('--json', action='store_true')
    a = ap.parse_args()
    res = residuals(a.run, a.kp, a.kd, a.tick)
    rep = {}
    for veh, rows in res.items():
        nf = [r for r in rows if not r['fallback']]
        rep[veh] = {k: summary(nf, k) for k in ('rp', 'rv', 'mp', 'mv')}
        rep[veh]['n'] = len(nf); rep[veh]['n_fallback'] = len(rows) - len(nf)
        if len(rows) > len(nf):
            rep[veh]['fallback_mv'] = summary([r for r in rows if r['fallback']], 'mv')
    if a.json:
        print(json.dumps(rep, indent=1))
    else:
        for veh, s in rep.items():
            print(f"vehicle {veh}: {s['n']} steps ({s['n_fallback']} fallback excluded)")
            for k, name in (('rp', 'total dp'), ('rv', 'total dv'), ('mp', 'model dp'), ('mv', 'model dv')):
                print(f"  {name:9s} max {s[k]['max']:.3f}  p99 {s[k]['p99']:.3f}  p90 {s[k]['p90']:.3f}")


if __name__ == '__main__':
    main()
