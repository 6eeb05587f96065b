#!/usr/bin/python3
"""Peak acceleration *between* samples along the hardest braking plans of robust_study.py: the model's
acceleration rows (6) hold only at the sample instants, the autopilot's tilt limit (45 deg) holds always.
    /usr/bin/python3 tools/robust_study/intrastep_accel.py"""
import numpy as np
from scipy.linalg import expm
from scipy.optimize import linprog
import robust_study as rs


def braking_plan(d, v0, rho):
    """re-solve Design.braking and return the inputs (same LP, copied to get the solution)"""
    import types
    S = d.terminal_set(rho)
    N = d.N; nz = N + 2
    Xs = []; x_c = np.array([0.0, v0]); x_M = np.zeros((2, nz)); Xs.append((x_c.copy(), x_M.copy()))
    for t in range(N):
        A, B = d.models[t]; x_c = A @ x_c; x_M = A @ x_M; x_M[:, t] += B[:, 0]; Xs.append((x_c.copy(), x_M.copy()))
    Aub, bub = [], []
    mv = d.margins('v'); ma = d.margins('a'); mp = d.margins('p')
    for t in range(N):
        c0, M0 = Xs[t]
        arow_M = rs.KP * np.eye(1, nz, t)[0] - rs.KP * M0[0] - rs.KD * M0[1]; arow_c = -rs.KP * c0[0] - rs.KD * c0[1]
        for sg in (1, -1):
            Aub.append(sg * arow_M); bub.append(rs.AMAX - ma[t] - sg * arow_c)
    for t in range(1, N + 1):
        c0, M0 = Xs[t]
        for sg in (1, -1):
            Aub.append(sg * M0[1]); bub.append(rs.VMAX - mv[t] - sg * c0[1])
        Aub.append(M0[0] - np.eye(1, nz, N + 1)[0]); bub.append(-mp[t] - c0[0])
    eN = np.eye(1, nz, N)[0]
    Aub.append(eN - np.eye(1, nz, N + 1)[0]); bub.append(-rho - mp[N])
    cN, MN = Xs[N]; dM = MN.copy(); dM[0] -= eN
    SA, Sb = S
    for i in range(SA.shape[0]):
        Aub.append(SA[i] @ dM); bub.append(Sb[i] - SA[i] @ cN)
    r = linprog(np.eye(1, nz, N + 1)[0], A_ub=np.array(Aub), b_ub=np.array(bub), bounds=[(None, None)] * nz, method='highs')
    return r.x if r.status == 0 else None


def peak_accel(steps, u, v0):
    _, _, Ac = rs.zoh(0.1)
    Bc = np.array([0.0, rs.KP])
    x = np.array([0.0, v0]); peak = 0.0
    for h, ut in zip(steps, u):
        for k in range(200):
            a = rs.KP * (ut - x[0]) - rs.KD * x[1]
            peak = max(peak, abs(a))
            x = x + (h / 200) * (Ac @ x + Bc * ut)
    return peak


for wm, N in (('lag', 3), ('lag', 5), ('lag', 8), ('P', 3)):
    G = rs.W_model(wm, 0.3); Z = np.zeros((1, 2))
    d = rs.Design([0.2] * N, Z, Z, G)
    rho = d.rho_min() + 0.1
    vc = d.vcap(rho)
    for v0 in (4.0, min(5.0, vc)):
        z = braking_plan(d, v0, rho)
        if z is None:
            print(f'W {wm} N={N} v0={v0:.2f}: infeasible'); continue
        print(f'W {wm}, K=0, N={N}, v0 = {v0:.2f} m/s: E = {z[-1]:.2f} m, tightened sample accel <= {rs.AMAX - d.margin("a", 1):.1f}..{rs.AMAX:.1f}, '
              f'peak accel between samples {peak_accel([0.2] * N, z[:N], v0):.2f} m/s^2')
