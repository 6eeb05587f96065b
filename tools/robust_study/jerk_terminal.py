#!/usr/bin/python3
"""Does the hover set survive jerk rows? (docs/robust_design.md §2.4) With rows |a_t - a_{t-1}| <= J the
hold tail must satisfy them too: S gets the rows |a_row (A - I) Phi^t dx| <= J - m^J_{N+t+1}
(K = 0, m^J the accel-change margins of robust_study.Design.jerk_margin extended beyond N).
Prints b_min and the braking extents E(v) with the jerk rows in the plan *and* in S.
    cd tools/robust_study && /usr/bin/python3 jerk_terminal.py"""
import numpy as np
from scipy.optimize import linprog
import robust_study as rs

Z = np.zeros((1, 2))


def jerk_margins(d, T):
    a = rs.row_vectors(Z)['a']
    A, _ = d.models[0]
    L = [np.eye(2)]
    for _ in range(T):
        L.append(A @ L[-1])
    m = [0.0]
    for s in range(T):
        prev = L[s - 1] if s > 0 else np.zeros((2, 2))
        m.append(m[-1] + np.abs(a @ (L[s] - prev) @ d.G).sum())
    return m


def terminal_set_jerk(d, rho, J, T=150):
    base = rs.Design.terminal_set(d, rho, T)
    if base is None:
        return None
    A, _ = d.models[0]
    a = rs.row_vectors(Z)['a']
    mJ = jerk_margins(d, d.N + T + 2)
    H = a @ (A - np.eye(2))
    rows, rhs = [base[0]], [base[1]]
    HP = H.copy()
    for t in range(T):
        bnd = J - mJ[d.N + t + 1]
        rows.append(np.vstack([HP, -HP])); rhs.append(np.array([bnd, bnd]))
        HP = HP @ A
    Aub = np.vstack(rows); bub = np.concatenate(rhs)
    if (bub < 0).any():
        return None
    r = linprog(np.zeros(2), A_ub=Aub, b_ub=bub, bounds=[(None, None)] * 2, method='highs')
    return (Aub, bub) if r.status == 0 else None


for wm in ('lag', 'jerk'):
    for J in (4.0, 6.0, 8.0):
        for N in (5, 8):
            G = rs.W_model(wm, 0.3)
            d = rs.Design([0.2] * N, Z, Z, G)
            mJ = jerk_margins(d, N + 1)
            lo, hi = 0.0, 10.0
            if terminal_set_jerk(d, hi, J) is None:
                print(f'W {wm}, J {J}, N {N}: no hover set with jerk rows (m^J_N = {mJ[N]:.2f})'); continue
            while hi - lo > 0.005:
                mid = 0.5 * (lo + hi)
                if terminal_set_jerk(d, mid, J) is None: lo = mid
                else: hi = mid
            rho = hi + 0.1
            S = terminal_set_jerk(d, rho, J)
            vext = d.set_extent(S, [0, 1])
            # braking with the jerk rows in the plan and S (monkey-patch the set used by braking)
            orig = d.terminal_set
            d.terminal_set = lambda r, T=150: terminal_set_jerk(d, r, J) if abs(r - rho) < 1e-12 else orig(r, T)
            Es = [d.braking(v, rho, jerk=J) for v in (3.0, 4.0, 5.0)]
            d.terminal_set = orig
            print(f'W {wm}, J {J}, N {N}: m^J_1..N {" ".join(f"{x:.2f}" for x in mJ[1:N+1])}; b_min {hi + d.margin("p", N):.2f} m; '
                  f'S velocity extent {vext:.2f} m/s; E(3, 4, 5 m/s) = ' + ', '.join(rs.fmt(e) for e in Es))
