#!/usr/bin/python3
"""Prototype of the recursive-feasibility test (docs/robust_design.md §5) on the linear model, one
vehicle in 2D, one rotated box obstacle, K = 0, W "lag" at w̄ = 0.3 m, uniform 0.2 s steps.

For each random instance: solve an LP plan (aggressive objective: maximise progress towards a goal behind
the obstacle) with the tightened rows of §1.3, one obstacle face f kept for all steps (a sub-case of the
MIQP: the candidate keeps the alternatives), and the hover terminal condition (x_N - [c;0] in S per axis,
c = u_{N-1}, a_f'c >= b_f + r_v + b ||a_f||_1). Then for every vertex e of W (2^8 = 256 in 2D) check that
the candidate (inputs shifted, then hold c) satisfies every row of the next problem.
Negative control: the same with the terminal condition off in both problems (today's hold_set = false);
its candidate must violate some row in a fraction of the instances.
    /usr/bin/python3 tools/robust_study/candidate_check.py [--instances 1000] [--N 5] [--seed 1]"""
import argparse, itertools, math, sys, os
import numpy as np
from scipy.optimize import linprog
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import robust_study as rs

TOL = 1e-7


def setup(N, wbar, wm):
    G = rs.W_model(wm, wbar)
    Z = np.zeros((1, 2))
    d = rs.Design([0.2] * N, Z, Z, G)
    b = d.rho_min() + 0.1 + d.margin('p', N)       # actual-position half-width of the box
    S = d.terminal_set(b - d.margin('p', N))        # nominal S (rows in (dp, v) of one axis)
    A, B = d.models[0]
    return d, G, b, S, A, B


def predict(A, B, x0, U, N):
    """x0: 2 axes x [p, v]; U: N x 2. returns states (N+1) x 2 axes x 2"""
    X = np.zeros((N + 1, 2, 2)); X[0] = x0
    for t in range(N):
        for a in range(2):
            X[t + 1, a] = A @ X[t, a] + B[:, 0] * U[t, a]
    return X


def rows_ok(d, X, U, face, b, S, terminal, N):
    """every row of the problem (§1.3) at plan (X, U); returns the list of violated row names"""
    af, bf = face
    mp = d.margins('p'); mv = d.margins('v'); ma = d.margins('a')
    bad = []
    for t in range(N):
        for a in range(2):
            acc = rs.KP * (U[t, a] - X[t, a, 0]) - rs.KD * X[t, a, 1]
            if abs(acc) > rs.AMAX - ma[t] + TOL: bad.append(f'accel t={t}')
    for t in range(1, N + 1):
        for a in range(2):
            if abs(X[t, a, 1]) > rs.VMAX - mv[t] + TOL: bad.append(f'vel t={t}')
        p = X[t, :, 0]
        if af @ p < bf + rs.RV + np.abs(af).sum() * mp[t] - TOL: bad.append(f'face t={t}')
    if terminal:
        c = U[N - 1]
        SA, Sb = S
        for a in range(2):
            dx = np.array([X[N, a, 0] - c[a], X[N, a, 1]])
            if (SA @ dx > Sb + TOL).any(): bad.append('terminal set')
        if af @ c < bf + rs.RV + np.abs(af).sum() * b - TOL: bad.append('terminal face')
    return bad


def plan_lp(d, x0, face, goal_dir, b, S, terminal, N, A, B):
    """LP: max goal_dir' p_N subject to the rows; decision U (N x 2 flattened, axis-major per step)"""
    af, bf = face
    nz = 2 * N
    # affine maps: X[t, a] = C[t, a] + M[t, a] @ z
    C = np.zeros((N + 1, 2, 2)); M = np.zeros((N + 1, 2, 2, nz))
    C[0] = x0
    for t in range(N):
        for a in range(2):
            C[t + 1, a] = A @ C[t, a]
            M[t + 1, a] = A @ M[t, a]; M[t + 1, a, :, 2 * t + a] += B[:, 0]
    mp = d.margins('p'); mv = d.margins('v'); ma = d.margins('a')
    Aub, bub = [], []
    for t in range(N):
        for a in range(2):
            e = np.zeros(nz); e[2 * t + a] = 1.0
            rowM = rs.KP * e - rs.KP * M[t, a, 0] - rs.KD * M[t, a, 1]
            rowc = -rs.KP * C[t, a, 0] - rs.KD * C[t, a, 1]
            for sg in (1, -1):
                Aub.append(sg * rowM); bub.append(rs.AMAX - ma[t] - sg * rowc)
    for t in range(1, N + 1):
        for a in range(2):
            for sg in (1, -1):
                Aub.append(sg * M[t, a, 1]); bub.append(rs.VMAX - mv[t] - sg * C[t, a, 1])
        rowM = -(af[0] * M[t, 0, 0] + af[1] * M[t, 1, 0]); rowc = -(af[0] * C[t, 0, 0] + af[1] * C[t, 1, 0])
        Aub.append(rowM); bub.append(-(bf + rs.RV + np.abs(af).sum() * mp[t]) - rowc)
    if terminal:
        SA, Sb = S
        for a in range(2):
            ec = np.zeros(nz); ec[2 * (N - 1) + a] = 1.0
            dM = np.stack([M[N, a, 0] - ec, M[N, a, 1]]); dc = C[N, a]
            for i in range(SA.shape[0]):
                Aub.append(SA[i] @ dM); bub.append(Sb[i] - SA[i] @ dc)
        ec = np.zeros(nz); ec[2 * (N - 1)] = af[0]; ec[2 * (N - 1) + 1] = af[1]
        Aub.append(-ec); bub.append(-(bf + rs.RV + np.abs(af).sum() * b))
    cost = -(goal_dir[0] * M[N, 0, 0] + goal_dir[1] * M[N, 1, 0])
    r = linprog(cost, A_ub=np.array(Aub), b_ub=np.array(bub), bounds=[(-200, 200)] * nz, method='highs')
    if r.status != 0:
        return None
    return r.x.reshape(N, 2)


def run(instances, N, seed, terminal, wbar=0.3, wm='lag'):
    d, G, b, S, A, B = setup(N, wbar, wm)
    rng = np.random.default_rng(seed)
    verts = [np.array(s) for s in itertools.product((-1.0, 1.0), repeat=G.shape[1])]   # per axis
    Ev = [G @ s for s in verts]     # per-axis vertex (e_p, e_v)
    done = fails = infeasible0 = 0
    fail_rows = {}
    while done < instances:
        # obstacle: box half-sizes 0.5-3 m, rotation, centred at origin; vehicle 2-8 m away
        hx, hy = rng.uniform(0.5, 3.0, 2); th = rng.uniform(0, math.pi)
        R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        faces = [(R @ n, h) for n, h in ((np.array([1.0, 0]), hx), (np.array([-1.0, 0]), hx),
                                          (np.array([0, 1.0]), hy), (np.array([0, -1.0]), hy))]
        ang = rng.uniform(0, 2 * math.pi); dist = rng.uniform(2.0, 8.0)
        p0 = (max(hx, hy) + rs.RV + dist) * np.array([math.cos(ang), math.sin(ang)])
        speed = rng.uniform(0, rs.VMAX)
        if rng.random() < 0.5:
            vdir = -p0 / np.linalg.norm(p0) + 0.3 * rng.normal(size=2)     # towards the obstacle
        else:
            vdir = rng.normal(size=2)
        v0 = speed * vdir / np.linalg.norm(vdir); v0 = np.clip(v0, -rs.VMAX * 0.999, rs.VMAX * 0.999)
        x0 = np.stack([p0, v0], axis=1)          # axis x [p, v]
        goal_dir = -p0 / np.linalg.norm(p0)      # push through/around the obstacle
        # the face the vehicle is outside of with the largest clearance
        clear = [(af @ p0 - h, (af, h)) for af, h in faces]
        face = max(clear, key=lambda c: c[0])[1]
        U = plan_lp(d, x0, face, goal_dir, b, S, terminal, N, A, B)
        if U is None:
            infeasible0 += 1
            continue
        X = predict(A, B, x0, U, N)
        assert not rows_ok(d, X, U, face, b, S, terminal, N), 'plan violates its own rows'
        done += 1
        Ucand = np.vstack([U[1:], U[N - 1:N]])   # shifted, then hold c (K = 0)
        inst_fail = False
        for ex in Ev:
            for ey in Ev:
                x1 = X[1] + np.stack([ex, ey])
                Xc = predict(A, B, x1, Ucand, N)
                bad = rows_ok(d, Xc, Ucand, face, b, S, terminal, N)
                if bad:
                    inst_fail = True
                    for r_ in bad: fail_rows[r_.split(' t=')[0]] = fail_rows.get(r_.split(' t=')[0], 0) + 1
        fails += inst_fail
    return done, fails, infeasible0, fail_rows, b


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--instances', type=int, default=1000); ap.add_argument('--N', type=int, default=5)
    ap.add_argument('--seed', type=int, default=1)
    a = ap.parse_args()
    for terminal in (True, False):
        done, fails, inf0, rows, b = run(a.instances, a.N, a.seed, terminal)
        print(f'N={a.N}, W lag w̄=0.3, K=0, terminal hover condition {"ON " if terminal else "OFF"} (box b = {b:.2f} m): '
              f'{done} instances x 256 vertices, candidate infeasible on {fails} instances '
              f'({inf0} first problems infeasible, skipped); violated rows: {rows}')


if __name__ == '__main__':
    main()
