#!/usr/bin/python3
"""Numbers for docs/robust_design.md (robust guarantee design study).

Per-axis analysis of the controller's model p' = v, v' = kp (u - p) - kd v (controller/vehicle_model.h),
exact ZOH per prediction step, candidate error feedback u = v + K_j e (controller/tightening.h), a hover
("basis state") terminal law u = c + K_f (x - [c; 0]) and its robust invariant set. The axes are
decoupled and W is a box per axis, so the 2-state per-axis computation is exact for axis-aligned rows
(obstacle faces at an angle get the margin m * ||a_f||_1 as in the code).

Disturbance per axis and per prediction step: e = [e_p; e_v], |e_p| <= wp, |e_v| <= wv (D = I).

    /usr/bin/python3 tools/robust_study/robust_study.py            # tables to stdout, JSON + figures
    /usr/bin/python3 tools/robust_study/robust_study.py --no-figures

Cross-checks against the C++ code (`skein monodromy scenarios/case3.yaml --variant robust` prints the
margins; set controller.terminal.hold_set=true for the hold-set radius) are printed first.
"""
import argparse, json, math, os, sys
import numpy as np
from scipy.linalg import expm, solve_discrete_are
from scipy.optimize import linprog

KP, KD = 4.0, 3.0          # case 3 model (cosim/scenario.h defaults; crazyflie2 autopilot x gains)
TICK = 0.1
DELTA = 0.2                # sigma = (1, 2): each vehicle's gap is 2 ticks
VMAX, AMAX = 5.0, 6.0      # case3.yaml limits
DSAFE, SPACING = 0.5, 3.0
RV = 0.0397 + 0.0231348 + 0.1   # crazyflie2 bounding radius + margin_m (cosim: r_v = radius + margin)
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, '..', '..'))


def zoh(h, kp=KP, kd=KD):
    Ac = np.array([[0.0, 1.0], [-kp, -kd]]); Bc = np.array([[0.0], [kp]])
    M = np.zeros((3, 3)); M[:2, :2] = Ac * h; M[:2, 2:] = Bc * h
    E = expm(M)
    return E[:2, :2], E[:2, 2:], Ac


def lq_gain(h, q=1.0, r=0.1):
    """u = K x with the code's Q = diag(q, 0), R = r (per axis; the code's LQ is per axis identical)."""
    A, B, _ = zoh(h)
    Q = np.diag([q, 0.0]); R = np.array([[r]])
    P = solve_discrete_are(A, B, Q, R)
    K = -np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    return K


# rows on (e, correction): position [1,0], velocity [0,1], accel kp(u - p) - kd v -> [-kp,-kd] + kp K
def row_vectors(K):
    K = np.atleast_2d(K)
    return {'p': np.array([1.0, 0.0]), 'v': np.array([0.0, 1.0]),
            'a': np.array([-KP, -KD]) + KP * K[0]}


class Design:
    """Candidate feedback K_j for the horizon steps and terminal law K_f, steps (s), W box (wp, wv)."""

    def __init__(self, steps, K, Kf, G):
        self.steps = list(steps); self.N = len(steps)
        self.K = [np.atleast_2d(k) for k in (K if isinstance(K, list) else [K] * self.N)]
        self.Kf = np.atleast_2d(Kf)
        self.G = np.atleast_2d(G)   # W = G [-1, 1]^q
        self.models = [zoh(h)[:2] for h in self.steps]
        # L_s: map of an error entering at the new problem's step 0 to its step s (s = 0..N);
        # L_{s+1} = (A_s + B_s K_s) L_s for s < N-1; the candidate's last step is the terminal law:
        # L_N = (A_f + B_f K_f) L_{N-1} with the last step's model
        L = [np.eye(2)]
        for s in range(self.N - 1):
            A, B = self.models[s]
            L.append((A + B @ self.K[s]) @ L[-1])
        A, B = self.models[-1]
        self.Phi_f = A + B @ self.Kf
        L.append(self.Phi_f @ L[-1])
        self.L = L

    def margin(self, kind, t):
        """m_t = sum_{s<t} h_W(L_s' (a + K_s' c)) for row kind at step t (t = 0..N)."""
        m = 0.0
        for s in range(t):
            Ks = self.K[s] if s < self.N - 1 else self.Kf
            a = row_vectors(Ks)[kind]
            m += np.abs(a @ self.L[s] @ self.G).sum()
        return float(m)

    def margins(self, kind):
        return [self.margin(kind, t) for t in range(self.N + 1)]

    def tail_extent(self, kind, iters=400):
        """support of the minimal robust invariant set of Phi_f for the disturbance L_N W, per row
        (with the terminal law's accel row)."""
        a = row_vectors(self.Kf)[kind]
        M = self.L[self.N].copy(); tot = 0.0
        for _ in range(iters):
            tot += np.abs(a @ M @ self.G).sum()
            M = self.Phi_f @ M
        return float(tot)

    def terminal_set(self, rho, T=150):
        """Maximal robust invariant set S (in dx = x - [c;0]) of the terminal law inside
        |dp| <= rho, |v| <= vmax - m^v_N, |acc_kappa| <= amax - m^a_N, disturbance L_N W.
        Returns (A_rows, b) or None if empty."""
        rv = row_vectors(self.Kf)
        H = np.array([rv['p'], -rv['p'], rv['v'], -rv['v'], rv['a'], -rv['a']])
        h = np.array([rho, rho, VMAX - self.margin('v', self.N), VMAX - self.margin('v', self.N),
                      AMAX - self.margin('a', self.N), AMAX - self.margin('a', self.N)])
        if (h < 0).any():
            return None
        rows, rhs = [], []
        HP = H.copy(); m = np.zeros(len(h)); Ms = self.L[self.N].copy()
        for t in range(T):
            rows.append(HP.copy()); rhs.append(h - m)
            m = m + np.abs(H @ Ms @ self.G).sum(axis=1)      # h_W((Phi_f^t L_N)' H') accumulates
            Ms = self.Phi_f @ Ms
            HP = HP @ self.Phi_f
        Aub = np.vstack(rows); bub = np.concatenate(rhs)
        if (bub < -1e-12).any() and np.any(np.all(np.abs(Aub[bub < -1e-12]) < 1e-12, axis=1)):
            return None
        r = linprog(np.zeros(2), A_ub=Aub, b_ub=bub, bounds=[(None, None)] * 2, method='highs')
        if r.status != 0:
            return None
        return Aub, bub

    def set_extent(self, S, direction):
        Aub, bub = S
        r = linprog(-np.asarray(direction, float), A_ub=Aub, b_ub=bub, bounds=[(None, None)] * 2, method='highs')
        return -r.fun if r.status == 0 else float('nan')

    def rho_min(self, lo=0.0, hi=20.0, tol=1e-3):
        if self.terminal_set(hi) is None:
            return float('inf')
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            if self.terminal_set(mid) is None: lo = mid
            else: hi = mid
        return hi

    def jerk_margin(self, t):
        """margin of the row a_t - a_{t-1} (accel change between consecutive steps, K_j = 0 only):
        sum_{s<t} h_W(arow (L_s - L_{s-1})), L_{-1} = 0 (the previous applied accel is known)"""
        a = row_vectors(np.zeros((1, 2)))['a']
        m = 0.0
        for s in range(t):
            prev = self.L[s - 1] if s > 0 else np.zeros((2, 2))
            m += np.abs(a @ (self.L[s] - prev) @ self.G).sum()
        return m

    def braking(self, v0, rho, jerk=None):
        """Hover reachability from x0 = [0, v0] (moving towards +p): minimise the forward extent
        E = max(max_t p_t + m^p_t, c + rho + m^p_N) subject to the tightened velocity/accel rows at
        every step and x_N - [c;0] in S(rho) (K_f = 0 only: c = u_{N-1}; otherwise c is free).
        Returns E (m) or None if infeasible."""
        S = self.terminal_set(rho)
        if S is None:
            return None
        N = self.N
        # decision z = [u_0..u_{N-1}, c, E]; states are affine in z
        nz = N + 2
        Xs = []   # list of (const 2-vector, 2 x nz matrix) for x_t
        x_c = np.array([0.0, v0]); x_M = np.zeros((2, nz))
        Xs.append((x_c.copy(), x_M.copy()))
        for t in range(N):
            A, B = self.models[t]
            x_c = A @ x_c
            x_M = A @ x_M; x_M[:, t] += B[:, 0]
            Xs.append((x_c.copy(), x_M.copy()))
        Aub, bub = [], []
        mv = self.margins('v'); ma = self.margins('a'); mp = self.margins('p')
        for t in range(N):
            c0, M0 = Xs[t]
            # accel row kp(u_t - p_t) - kd v_t (t = 0: x0 measured, margin 0)
            arow_M = KP * np.eye(1, nz, t)[0] - KP * M0[0] - KD * M0[1]
            arow_c = -KP * c0[0] - KD * c0[1]
            for sg in (1, -1):
                Aub.append(sg * arow_M); bub.append(AMAX - ma[t] - sg * arow_c)
        if jerk is not None:   # |a_t - a_{t-1}| <= J - m^J_t, a_{-1} = 0 (cruise)
            prev_M = np.zeros(nz); prev_c = 0.0
            for t in range(N):
                c0, M0 = Xs[t]
                aM = KP * np.eye(1, nz, t)[0] - KP * M0[0] - KD * M0[1]; ac = -KP * c0[0] - KD * c0[1]
                for sg in (1, -1):
                    Aub.append(sg * (aM - prev_M)); bub.append(jerk - self.jerk_margin(t) - sg * (ac - prev_c))
                prev_M, prev_c = aM, ac
        for t in range(1, N + 1):
            c0, M0 = Xs[t]
            for sg in (1, -1):
                Aub.append(sg * M0[1]); bub.append(VMAX - mv[t] - sg * c0[1])
            # forward extent: p_t + m_t <= E
            Aub.append(M0[0] - np.eye(1, nz, N + 1)[0]); bub.append(-mp[t] - c0[0])
        eN = np.eye(1, nz, N)[0]
        Aub.append(eN - np.eye(1, nz, N + 1)[0]); bub.append(-rho - mp[N])
        # terminal: H (x_N - [c;0]) <= b
        cN, MN = Xs[N]
        dM = MN.copy(); dM[0] -= eN
        SA, Sb = S
        for i in range(SA.shape[0]):
            Aub.append(SA[i] @ dM); bub.append(Sb[i] - SA[i] @ cN)
        if np.allclose(self.Kf, 0):   # hold law: c = u_{N-1}
            Aeq = [np.eye(1, nz, N - 1)[0] - eN]; beq = [0.0]
        else:
            Aeq = None; beq = None
        cost = np.eye(1, nz, N + 1)[0]
        r = linprog(cost, A_ub=np.array(Aub), b_ub=np.array(bub), A_eq=None if Aeq is None else np.array(Aeq),
                    b_eq=beq, bounds=[(None, None)] * nz, method='highs')
        return r.fun if r.status == 0 else None

    def vcap(self, rho, vhi=VMAX):
        if self.braking(0.0, rho) is None:
            return 0.0
        lo, hi = 0.0, vhi
        if self.braking(hi, rho) is not None:
            return hi
        while hi - lo > 0.01:
            mid = 0.5 * (lo + hi)
            if self.braking(mid, rho) is None: hi = mid
            else: lo = mid
        return lo


def f_inf(K, h, G, kinds=('p', 'v', 'a'), iters=300):
    """Extents of the minimal RPI set F_inf = sum_s Phi^s W of the error under u-correction K."""
    A, B, _ = zoh(h)
    Phi = A + B @ np.atleast_2d(K)
    rv = row_vectors(K)
    out = {k: 0.0 for k in kinds}; M = np.eye(2)
    for _ in range(iters):
        for k in kinds:
            out[k] += np.abs(rv[k] @ M @ G).sum()
        M = Phi @ M
    return out


def _batch_extents(h, G, k1s, k2s, iters=100):
    """F_inf extents (p, v, a) and spectral radius for a grid of K = [k1, k2], vectorised."""
    A, B, _ = zoh(h)
    K1, K2 = np.meshgrid(k1s, k2s, indexing='ij')
    K = np.stack([K1.ravel(), K2.ravel()], axis=1)            # n x 2
    Phi = A[None] + B[None] * K[:, None, :]                   # n x 2 x 2  (B K is 2x1 x 1x2)
    rp = np.array([1.0, 0.0]); rvv = np.array([0.0, 1.0])
    ra = np.array([-KP, -KD])[None] + KP * K                  # n x 2
    M = np.broadcast_to(np.eye(2), Phi.shape).copy()
    ep = np.zeros(len(K)); ev = np.zeros(len(K)); ea = np.zeros(len(K))
    for _ in range(iters):
        ep += np.abs(np.einsum('j,njk->nk', rp, M) @ G).sum(axis=1)
        ev += np.abs(np.einsum('j,njk->nk', rvv, M) @ G).sum(axis=1)
        ea += np.abs(np.einsum('nj,njk->nk', ra, M) @ G).sum(axis=1)
        M = np.einsum('nij,njk->nik', Phi, M)
    rho = np.max(np.abs(np.linalg.eigvals(Phi)), axis=1)
    return K, ep, ev, ea, rho


K1S = np.arange(-3.0, 1.0001, 0.025); K2S = np.arange(-2.0, 1.0001, 0.025)


def optimise_K(h, w, acc_budget):
    """K minimising the F_inf position extent subject to F_inf accel extent <= acc_budget."""
    K, ep, ev, ea, rho = _batch_extents(h, w, K1S, K2S)
    ok = (rho < 0.98) & (ea <= acc_budget)
    if not ok.any():
        return None
    i = np.argmin(np.where(ok, ep, np.inf))
    Kb = K[i][None, :]
    return Kb, f_inf(Kb, h, w)


def pareto(h, w):
    K, ep, ev, ea, rho = _batch_extents(h, w, K1S[::2], K2S[::2])
    ok = rho < 0.98
    pts = sorted(zip(ea[ok], ep[ok], ev[ok], K[ok, 0], K[ok, 1]))
    front, bestp = [], float('inf')
    for p in pts:
        if p[1] < bestp - 1e-9:
            front.append(p); bestp = p[1]
    return pts, front


def fmt(x, n=2):
    return '—' if x is None else ('∞' if x == float('inf') else f'{x:.{n}f}')


_, _, _AC = zoh(0.1)
KICK_LATE = expm(_AC * TICK) @ np.array([1.0, 0.0])   # a kick one tick before the update, at the update


def W_model(name, wbar):
    """Per-axis W = G [-1,1]^q for one 0.2 s step. Kicks: the parallelogram hull of +-[w;0] (kick at the
    update tick) and +-e^{Ac 0.1}[w;0] (one tick before). Residual boxes identified with
    tools/robust_study/identify.py + residual_fit.py over case 3 robust seeds 1-20 (kicked) and the
    no-kick runs, linear in w̄ between them (docs/robust_design.md §4)."""
    if name == 'P':       # today's code: position only
        return np.array([[wbar], [0.0]])
    g1 = 0.5 * (np.array([1.0, 0.0]) + KICK_LATE) * wbar
    g2 = 0.5 * (np.array([1.0, 0.0]) - KICK_LATE) * wbar
    f = wbar / 0.3
    rp, rv = {'raw': (0.040 + 0.047 * f, 0.230 + 0.200 * f),     # identified, no model change
              'jerk': (0.015 + 0.017 * f, 0.089 + 0.056 * f),    # + |a_t - a_t-1| <= 4 m/s^2 rows
              'lag': (0.011 + 0.007 * f, 0.031 + 0.077 * f),     # + lag term in the model + jerk rows
              'kicks': (0.0, 0.0)}[name]                          # a perfect model: kicks only
    return np.column_stack([g1, g2, [rp, 0.0], [0.0, rv]])


def w_extent(G):
    return np.abs(G).sum(axis=1)   # box hull: (position, velocity)


def main():
    global AMAX
    ap = argparse.ArgumentParser()
    ap.add_argument('--no-figures', action='store_true')
    args = ap.parse_args()
    out = {}
    h = DELTA
    Z = np.zeros((1, 2))
    print('== cross-checks against the C++ code ==')
    d0 = Design([h] * 3, Z, Z, W_model('P', 0.3))
    print('K=0, W position-only 0.3 m, N=3, 0.2 s: position margins', [round(x, 6) for x in d0.margins('p')],
          '(C++ skein monodromy: 0 0.3 0.580411 0.816777), tightened d_safe', round(DSAFE + 2 * d0.margin('p', 3), 5),
          '(C++ 2.13355)')
    rm = d0.rho_min()
    print('hold set (K=0): smallest nominal ρ %.3f m, + m_N = %.3f m = the code\'s ρ (its ρ row is tightened by m_N'
          ' too); C++: empty at 1 m, non-empty at 2 m' % (rm, rm + d0.margin('p', 3)))
    KLQ = lq_gain(h)
    A, B, _ = zoh(h)
    print('LQ gain Q=diag(1,0), R=0.1 at 0.2 s: K =', np.round(KLQ, 4), ' spectral radius A+BK',
          round(max(abs(np.linalg.eigvals(A + B @ KLQ))), 6), '(C++ 0.594558); spectral radius A',
          round(max(abs(np.linalg.eigvals(A))), 6))
    d03 = Design([0.3] * 3, Z, Z, W_model('P', 1.0))
    dlq03 = Design([0.3] * 3, lq_gain(0.3), lq_gain(0.3), W_model('P', 1.0))
    print('w=1 m, 0.3 s, K=0 margins', [round(x, 2) for x in d03.margins('p')], 'accel', [round(x, 1) for x in d03.margins('a')],
          '(docs/mpc.md §3: 1.00 1.87 2.48; 4.0 5.2 5.4); LQ', [round(x, 2) for x in dlq03.margins('p')], '(1.00 1.68 1.92)')
    out['cross_check'] = dict(margins_K0=d0.margins('p'), lq_K=KLQ.tolist(), hold_rho_min_nominal=rm,
                              hold_rho_code=rm + d0.margin('p', 3))
    print(f'kick one tick before the update arrives as [{KICK_LATE[0]:.4f}; {KICK_LATE[1]:.4f}] w')

    # ---- the W models at the file's w̄ = 0.3 m, the feedbacks, the main table ----
    WM = ['P', 'raw', 'jerk', 'lag', 'kicks']
    print('\n== W per axis and 0.2 s step at w̄ = 0.3 m (box hull: position m, velocity m/s) ==')
    for wm in WM:
        e = w_extent(W_model(wm, 0.3))
        print(f'  {wm:5s}: |e_p| <= {e[0]:.3f}, |e_v| <= {e[1]:.3f}')
    table = []
    print('\n== case 3 (w̄ = 0.3 m, a_max 6, v_max 5, 0.2 s steps), per W model and feedback K; K_f = K; '
          'box = ρ_min + m_N = half-width of the terminal hover box (actual position) ==')
    print('| W | K | K values | F∞ p / v / a | m^p_1..3 | m^p_N (N=5, 8) | m^a_N (N=8) | ρ_min+m_N (N=3, 5, 8) | 0.5+2 m_8 | 0.5+2 box_8 | v_cap N=3/5/8/10 |')
    Kbest = {}
    for wm in WM:
        G = W_model(wm, 0.3)
        ko = optimise_K(h, G, 0.5 * AMAX)
        cands = [('K=0', Z), ('LQ', KLQ)] + ([('K_opt', ko[0])] if ko is not None else [])
        for kname, K in cands:
            e = f_inf(K, h, G)
            row = dict(W=wm, K=kname, Kv=np.asarray(K).ravel().tolist(), finf=e)
            boxes, vcaps = [], []
            for N in (3, 5, 8, 10):
                d = Design([h] * N, K, K, G)
                rmin = d.rho_min()
                boxes.append(rmin + d.margin('p', N))
                vcaps.append(d.vcap(rmin + 0.1) if rmin < float('inf') else 0.0)
                if N == 8:
                    m8 = d.margin('p', 8); ma8 = d.margin('a', 8)
                if N == 5:
                    m5 = d.margin('p', 5)
                if N == 3:
                    m13 = d.margins('p')[1:]
            row.update(m13=m13, m5=m5, m8=m8, ma8=ma8, box=boxes, vcap=vcaps)
            table.append(row)
            print(f'| {wm} | {kname} | {np.round(np.asarray(K).ravel(), 2).tolist()} | {e["p"]:.2f} / {e["v"]:.2f} / {e["a"]:.1f} | '
                  f'{" ".join(f"{x:.2f}" for x in m13)} | {m5:.2f}, {m8:.2f} | {ma8:.1f} | '
                  f'{", ".join(fmt(b) for b in boxes[:3])} | {DSAFE + 2*m8:.2f} | {fmt(DSAFE + 2*boxes[2])} | '
                  f'{"/".join(f"{v:.1f}" for v in vcaps)} |')
        if ko is not None:
            Kbest[wm] = ko[0]
    out['case3'] = table
    out['K_opt'] = {k: v.tolist() for k, v in Kbest.items()}

    # ---- hover reachability vs horizon (nominal braking limit and non-uniform steps) ----
    print('\n== braking / hover reachability of the model (W = 0, ρ = 0.1 m): v_cap (m/s) and forward extent E(v) (m) ==')
    patterns = {'N=3 ×0.2': [0.2] * 3, 'N=4 ×0.2': [0.2] * 4, 'N=5 ×0.2': [0.2] * 5, 'N=8 ×0.2': [0.2] * 8,
                '.2 .2 .4 .8 (N=4)': [0.2, 0.2, 0.4, 0.8], '.2 .2 .4 .4 .8 (N=5)': [0.2, 0.2, 0.4, 0.4, 0.8]}
    hor = []
    print('| steps | T (s) | v_cap | E(3 m/s) | E(4 m/s) | E(5 m/s) |')
    for pname, steps in patterns.items():
        d = Design(steps, Z, Z, np.zeros((2, 1)))
        vc = d.vcap(0.1)
        Es = [d.braking(v, 0.1) for v in (3.0, 4.0, 5.0)]
        hor.append(dict(steps=steps, vcap=vc, E=Es))
        print(f'| {pname} | {sum(steps):.1f} | {vc:.2f} | ' + ' | '.join(fmt(x) for x in Es) + ' |')
    out['horizon_nominal'] = hor
    print('robust (K_opt of each W, K_f = K, uniform 0.2 s): forward extent E(v) needed clear ahead, N = 8')
    for wm in ('P', 'jerk', 'lag', 'kicks'):
        for kname, K in (('K=0', Z), ('K_opt', Kbest.get(wm))):
            if K is None: continue
            G = W_model(wm, 0.3)
            for N in (3, 5, 8):
                d = Design([h] * N, K, K, G)
                rmin = d.rho_min()
                if rmin == float('inf'):
                    print(f'  W {wm}, {kname}, N={N}: no terminal set'); continue
                S = d.terminal_set(rmin + 0.1)
                vext = d.set_extent(S, [0, 1])
                Es = [d.braking(v, rmin + 0.1) for v in (3.0, 4.0, 5.0)]
                ma = d.margins('a')
                print(f'  W {wm}, {kname}, N={N}: S (ρ = ρ_min + 0.1 = {rmin + 0.1:.2f}) velocity extent {vext:.2f} m/s; '
                      f'accel margins m^a_1..N {" ".join(f"{x:.1f}" for x in ma[1:])}; E(3, 4, 5 m/s) = ' + ', '.join(fmt(x) for x in Es) + ' m')
                out.setdefault('E_robust', {})[f'{wm} {kname} N={N}'] = dict(E=Es, vext=vext, ma=ma)
    print('  with jerk rows |a_t - a_t-1| <= 4 m/s^2 per 0.2 s step (W jerk / lag need them), K = 0:')
    for wm in ('jerk', 'lag'):
        G = W_model(wm, 0.3)
        for N in (3, 5, 8):
            d = Design([h] * N, Z, Z, G); rmin = d.rho_min()
            Es = [d.braking(v, rmin + 0.1, jerk=4.0) for v in (3.0, 4.0, 5.0)]
            mj = [d.jerk_margin(t) for t in range(N)]
            print(f'    W {wm}, N={N}: jerk margins {" ".join(f"{x:.2f}" for x in mj)}; E(3, 4, 5 m/s) = ' + ', '.join(fmt(x) for x in Es) + ' m')
            out.setdefault('E_jerk', {})[f'{wm} N={N}'] = Es
    # the Pareto front of K for W lag and P, with the numbers that matter for case 3
    for wm in ('P', 'lag'):
        G = W_model(wm, 0.3)
        pts, front = pareto(h, G)
        print(f'  Pareto front of K (W {wm}): accel extent, box, K, E(4, 5 m/s) at N = 8')
        for fp in front[::max(1, len(front) // 8)]:
            K = np.array([[fp[3], fp[4]]])
            d = Design([h] * 8, K, K, G)
            rmin = d.rho_min()
            if rmin == float('inf'):
                continue
            Es = [d.braking(v, rmin + 0.1) for v in (4.0, 5.0)]
            print(f'    a {fp[0]:.2f}  box {fp[1]:.2f}  K [{fp[3]:.2f}, {fp[4]:.2f}]  E {fmt(Es[0])}, {fmt(Es[1])}')

    # ---- w̄ sweep: largest w̄ each design admits for case 3 ----
    print('\n== w̄ sweep (N = 8, 0.2 s, K_f = K): admitted = terminal set exists, 0.5 + 2 box <= 3 m, v_cap >= 4.3 m/s ==')
    print('| w̄ | W | K | m^p_8 | m^a_8 | box | 0.5+2 box | v_cap | admitted |')
    sweep = []
    for wm in ('P', 'jerk', 'lag', 'kicks'):
        for wbar in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0):
            G = W_model(wm, wbar)
            ko = optimise_K(h, G, 0.5 * AMAX)
            for kname, K in [('K=0', Z), ('LQ', KLQ)] + ([('K_opt', ko[0])] if ko is not None else []):
                d = Design([h] * 8, K, K, G)
                rmin = d.rho_min()
                box = rmin + d.margin('p', 8)
                vc = d.vcap(rmin + 0.1) if rmin < float('inf') else 0.0
                ok = rmin < float('inf') and DSAFE + 2 * box <= SPACING and vc >= 4.3
                sweep.append(dict(w=wbar, W=wm, K=kname, m8=d.margin('p', 8), ma8=d.margin('a', 8), box=box, vcap=vc, ok=ok))
                print(f'| {wbar:.1f} | {wm} | {kname} | {d.margin("p", 8):.2f} | {d.margin("a", 8):.1f} | {fmt(box)} | '
                      f'{fmt(DSAFE + 2*box)} | {vc:.2f} | {"yes" if ok else "no"} |')
    out['sweep'] = sweep
    print('largest admitted w̄ per (W, K):')
    for wm in ('P', 'jerk', 'lag', 'kicks'):
        for kname in ('K=0', 'LQ', 'K_opt'):
            ws = [r['w'] for r in sweep if r['W'] == wm and r['K'] == kname and r['ok']]
            print(f'  {wm:5s} {kname:5s}: {max(ws) if ws else "none"}')

    # ---- largest w̄ (bisection, 0.01 m) per W model and K: terminal set exists / slot holdable ----
    print('\n== largest w̄ (N = 8, 0.2 s, a_max 6): (a) a terminal hover set exists, (b) 0.5 + 2 box <= 3 m (the wingman can'
          ' sit on its 3 m slot), (c) E(5 m/s) finite ==')
    def crit(wm, kname, wbar):
        G = W_model(wm, wbar)
        K = Z if kname == 'K=0' else KLQ if kname == 'LQ' else (optimise_K(h, G, 0.5 * AMAX) or (None,))[0]
        if K is None:
            return False, False, False
        d = Design([h] * 8, K, K, G)
        rmin = d.rho_min()
        if rmin == float('inf'):
            return False, False, False
        box = rmin + d.margin('p', 8)
        return True, DSAFE + 2 * box <= SPACING, d.braking(5.0, rmin + 0.1) is not None
    def largest(wm, kname, idx):
        lo, hi = 0.0, 1.2
        if crit(wm, kname, 0.01)[idx] is False:
            return 0.0
        while hi - lo > 0.01:
            mid = 0.5 * (lo + hi)
            if crit(wm, kname, mid)[idx]: lo = mid
            else: hi = mid
        return lo
    lw = {}
    for wm in ('P', 'jerk', 'lag', 'kicks'):
        for kname in ('K=0', 'LQ', 'K_opt'):
            r = [largest(wm, kname, i) for i in range(3)]
            lw[f'{wm} {kname}'] = r
            print(f'  W {wm:5s} {kname:5s}: set exists up to w̄ = {r[0]:.2f} m; slot holdable up to {r[1]:.2f} m; '
                  f'E(5 m/s) finite up to {r[2]:.2f} m')
    out['largest_w'] = lw

    # ---- w̄ = 1 m (paper) ----
    print('\n== w̄ = 1 m: smallest box (any K on the grid: min F∞-based design), N = 8, per a_max; spacing = 0.5 + 2 box ==')
    paper = []
    for amax in (6.0, 10.0, 20.0):
        AMAX = amax
        for wm in ('P', 'lag', 'kicks'):
            G = W_model(wm, 1.0)
            best = None
            for beta in (0.3, 0.5, 0.7):
                ko = optimise_K(h, G, beta * amax)
                for kname, K in [('K=0', Z), ('LQ', KLQ)] + ([(f'K_opt({beta})', ko[0])] if ko is not None else []):
                    d = Design([h] * 8, K, K, G)
                    rmin = d.rho_min()
                    if rmin == float('inf'):
                        continue
                    box = rmin + d.margin('p', 8)
                    vc = d.vcap(rmin + 0.1)
                    if best is None or box < best[2]:
                        best = (kname, np.asarray(K).ravel().round(2).tolist(), box, vc)
            paper.append(dict(amax=amax, W=wm, best=best))
            if best is None:
                print(f'  a_max {amax:4.1f}, W {wm}: no terminal set for any K tried')
            else:
                print(f'  a_max {amax:4.1f}, W {wm}: best {best[0]} {best[1]}: box {best[2]:.2f} m -> spacing >= {DSAFE + 2*best[2]:.2f} m, '
                      f'wall clearance >= r_v + {best[2]:.2f} m, v_cap {best[3]:.2f} m/s')
    AMAX = 6.0
    out['paper_w1'] = paper

    with open(os.path.join(HERE, 'robust_study_results.json'), 'w') as f:
        json.dump(out, f, indent=1, default=lambda o: o.tolist() if hasattr(o, 'tolist') else str(o))

    if not args.no_figures:
        import matplotlib; matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        imgs = os.path.join(ROOT, 'docs', 'images'); os.makedirs(imgs, exist_ok=True)
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for wm, col in (('P', 'C0'), ('jerk', 'C1'), ('lag', 'C2')):
            G = W_model(wm, 0.3)
            pts, front = pareto(h, G)
            F = np.array(front)
            ax.plot(F[:, 0], F[:, 1], '-', color=col, lw=1.5, label=f'Pareto front, W {wm}')
            for kname, K, mk in (('K=0', Z, 's'), ('LQ', KLQ, '^')) + ((('K_opt', Kbest[wm], 'o'),) if wm in Kbest else ()):
                e = f_inf(K, h, G)
                ax.plot(e['a'], e['p'], mk, color=col, ms=7, label=f'{kname}, W {wm}')
        ax.axvline(AMAX, color='r', ls='--', lw=1, label='a_max = 6 m/s²')
        ax.set_xlim(0, 16); ax.set_ylim(0, 3)
        ax.set_xlabel('acceleration extent of F∞ (m/s²)'); ax.set_ylabel('position extent of F∞ (m)')
        ax.set_title('Error set F∞ vs candidate feedback K (case 3, w̄ = 0.3 m)', fontsize=10)
        ax.legend(fontsize=6, ncol=2); fig.tight_layout()
        fig.savefig(os.path.join(imgs, 'robust_K_tradeoff.png'), dpi=120); plt.close(fig)

        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        vs = np.linspace(0.0, 5.0, 11)
        for pname, steps in patterns.items():
            d = Design(steps, Z, Z, np.zeros((2, 1)))
            E = [d.braking(v, 0.1) for v in vs]
            ax.plot([v for v, e in zip(vs, E) if e is not None], [e for e in E if e is not None], '-o', ms=3, label=pname)
        for N, ls in ((3, 'k:'), (5, 'k--'), (8, 'k-')):
            G = W_model('lag', 0.3); d = Design([h] * N, Z, Z, G); rmin = d.rho_min()
            E = [d.braking(v, rmin + 0.1) for v in vs]
            ax.plot([v for v, e in zip(vs, E) if e is not None], [e for e in E if e is not None], ls,
                    label=f'robust, W lag, K = 0, N={N} ×0.2 (box {rmin + 0.1 + d.margin("p", N):.2f} m)')
        ax.set_xlabel('speed towards the obstacle v0 (m/s)'); ax.set_ylabel('clear distance needed ahead E (m)')
        ax.set_title('Hover reachability: clear distance needed ahead (nominal: box 0.1 m)', fontsize=10)
        ax.legend(fontsize=7); ax.grid(alpha=0.3); fig.tight_layout()
        fig.savefig(os.path.join(imgs, 'robust_braking.png'), dpi=120); plt.close(fig)

        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for wm, ls in (('P', ':'), ('jerk', '--'), ('lag', '-')):
            for kname, mk in (('K=0', 's'), ('LQ', '^'), ('K_opt', 'o')):
                rs = [r for r in sweep if r['W'] == wm and r['K'] == kname and r['box'] < float('inf')]
                if rs:
                    ax.plot([r['w'] for r in rs], [DSAFE + 2 * r['box'] for r in rs], ls + mk, ms=4, label=f'W {wm}, {kname}')
        ax.axhline(SPACING, color='r', lw=1, label='case 3 spacing 3 m')
        ax.set_xlabel('kick bound w̄ (m)'); ax.set_ylabel('needed separation 0.5 + 2(ρ_min + m_8) (m)')
        ax.set_ylim(0, 10)
        ax.set_title('Terminal hover boxes vs w̄ (N = 8, 0.2 s, a_max 6)', fontsize=10)
        ax.legend(fontsize=6, ncol=2); ax.grid(alpha=0.3); fig.tight_layout()
        fig.savefig(os.path.join(imgs, 'robust_box_vs_w.png'), dpi=120); plt.close(fig)
        print('figures: docs/images/robust_K_tradeoff.png, robust_braking.png, robust_box_vs_w.png')


if __name__ == '__main__':
    main()
