#!/usr/bin/python3
"""Smallest per-axis hover box b as a function of the kick bound w̄: designs vs physical lower bounds.

Per axis, tick 0.1 s, re-plan every g = 2 ticks (update step 0.2 s), position kicks |w| <= w̄ every
3 ticks (landing 0 or 1 tick before an update). Two vehicle models: "hold" [p, v] (the controller's
model, p'' = kp (u - p) - kd v) and "lag" [p, v, a] (measured: a' = (kp (u - p) - kd v - a) / 0.045).

  designs       per update step the error e obeys e+ = Phi_D e + W, Phi_D = (A + B K)^2, W = hull of the
                kick (lag 0 and 1) + a residual box; b = position extent of F_inf = sum_s Phi_D^s W.
                "hold law" K = 0; "tube" K = [k1, k2, 0] from a grid search (smallest b within the budget).
  lower bounds  maximal robust controlled invariant set of the post-kick state over one kick period for
                (1) a double integrator |a| <= 6 (0.01 s piecewise-constant accel), (2) the lag model
                driven by the setpoint u with |kp (u - p) - kd v| <= 6 at each tick. Outer-approximated by
                LP support functions, so the b at which it is empty is a valid LOWER bound.

    /usr/bin/python3 tools/robust_study/tube_study.py                    # full run (~1.5-3 min on 2 cores)
    /usr/bin/python3 tools/robust_study/tube_study.py --quick            # smoke run
    /usr/bin/python3 tools/robust_study/tube_study.py --accel-budget 4   # more accel for the error

Writes tools/robust_study/tube_study_results.json (not with --quick).
"""
import argparse, json, multiprocessing, os, sys, time
import numpy as np
from scipy.linalg import expm
from scipy.optimize import linprog

KP, KD = 4.0, 3.0          # case 3 autopilot gains (as robust_study.py)
TICK, G_STEP = 0.1, 2      # tick and ticks per update step
TAU_L = 0.045              # measured acceleration lag
AMAX, VMAX, DSAFE = 6.0, 5.0, 0.5
KICK_TICKS = 3             # a kick every 3 ticks = 0.3 s
RESID = {'hold': (0.09, 0.31), 'lag': (0.02, 0.045, 1.4)}   # identified residual boxes (case 3, w̄ = 0.15)
WBARS = [0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 0.75, 1.0]
HERE = os.path.dirname(os.path.abspath(__file__))


def zoh(Ac, Bc, h):
    n = len(Ac); M = np.zeros((n + 1, n + 1)); M[:n, :n] = Ac * h; M[:n, n:] = Bc * h
    E = expm(M)
    return E[:n, :n], E[:n, n:]


def plant(model):
    """Continuous (Ac, Bc) per axis; input u = commanded position (autopilot setpoint)."""
    if model == 'hold':
        return np.array([[0.0, 1.0], [-KP, -KD]]), np.array([[0.0], [KP]])
    return (np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-KP / TAU_L, -KD / TAU_L, -1.0 / TAU_L]]),
            np.array([[0.0], [0.0], [KP / TAU_L]]))


# ----------------------------------------------------------------------------- designs (minimal RPI)
MID_KICK = False   # --mid-kick: a lag-1 kick lands AT the in-between tick, add |c_a1| w̄ there


def extents(model, Ks, wbar, resid, iters=300):
    """F_inf extents for a batch of gains Ks (m x n): position, velocity, commanded-accel error (max of
    the update instant and the tick in between), and the per-tick spectral radius. Vectorised over Ks."""
    A, B = zoh(*plant(model), TICK); n = len(A)
    Ks = np.atleast_2d(Ks); m = len(Ks)
    Phi = A[None] + B[None] * Ks[:, None, :]                  # per tick, m x n x n
    PhiD = np.linalg.matrix_power(Phi, G_STEP)               # per update step
    v0 = np.zeros(n); v0[0] = wbar
    v1 = Phi @ v0                                            # kick one tick before the update (m x n)
    Gk = np.stack([(v0 + v1) / 2, (v0 - v1) / 2], axis=2)    # m x n x 2 parallelogram generators
    Gr = np.broadcast_to(np.diag(resid), (m, n, n))          # residual box
    Gen = np.concatenate([Gk, Gr], axis=2)
    # a_cmd error = kp (u - p) - kd v with u - r = K e  ->  row  kp K - [kp, kd, 0]
    ca = KP * Ks - np.r_[KP, KD, np.zeros(n - 2)][None]
    rows = np.stack([np.broadcast_to(np.eye(n)[0], (m, n)), np.broadcast_to(np.eye(n)[1], (m, n)),
                     ca, np.einsum('mi,mij->mj', ca, Phi)], axis=1)     # p, v, a(update), a(mid tick)
    out = np.zeros((m, 4)); M = Gen.copy()
    for _ in range(iters):                                   # sum_s h_W(Phi_D^s' c) = sum |c Phi_D^s G|
        out += np.abs(np.einsum('mki,mij->mkj', rows, M)).sum(axis=2)
        M = np.einsum('mij,mjk->mik', PhiD, M)
    if MID_KICK:
        out[:, 3] += np.abs(ca[:, 0]) * wbar
    rho = np.max(np.abs(np.linalg.eigvals(Phi)), axis=1)
    return {'p': out[:, 0], 'v': out[:, 1], 'a': np.maximum(out[:, 2], out[:, 3]), 'rho': rho}


def design(model, K, wbar, resid, budget):
    e = {k: float(v[0]) for k, v in extents(model, K, wbar, resid, iters=3000).items()}
    ok = e['a'] <= budget and e['v'] < VMAX and e['rho'] < 1.0
    return {'K': [float(k) for k in np.ravel(K)], 'b_raw': e['p'], 'v_ext': e['v'], 'a_ext': e['a'],
            'rho': e['rho'], 'admissible': ok, 'b': e['p'] if ok else None}


def tube(model, wbar, resid, budget, k3s=(0.0,)):
    """Grid search K = [k1, k2, k3] for the smallest b s.t. accel extent <= budget, v < VMAX, rho < 0.98;
    a 0.05 grid, then a 0.01 grid around the best."""
    def best(k1s, k2s, k3s):
        Ks = np.array([[a, b, c] for a in k1s for b in k2s for c in k3s])[:, :2 if model == 'hold' else 3]
        e = extents(model, Ks, wbar, resid)
        ok = (e['rho'] < 0.98) & (e['a'] <= budget) & (e['v'] < VMAX)
        return None if not ok.any() else Ks[np.argmin(np.where(ok, e['p'], np.inf))]
    K = best(np.arange(-4.0, 0.5001, 0.05), np.arange(-2.0, 0.5001, 0.05), k3s)
    if K is None:
        return None
    fine = np.arange(-0.05, 0.0501, 0.01)                    # refine, staying inside the stated box
    K = best(np.clip(K[0] + fine, -4.0, 0.5), np.clip(K[1] + fine, -2.0, 0.5), (K[2],) if len(K) > 2 else (0.0,))
    return design(model, K[None], wbar, resid, budget)


# ----------------------------------------------------------------------------- lower bounds (max RCI)
def period_problem(kind):
    """One kick period: x_T = A_T x + B_T z (z = the period's inputs), the path rows P [x; z] <= rhs(b)
    and the input bounds. 'di': double integrator, 30 accelerations; 'lag': lag model, 3 setpoints."""
    if kind == 'di':
        (A, B), T = zoh(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]), 0.01), 30
    else:
        (A, B), T = zoh(*plant('lag'), TICK), KICK_TICKS
    n = len(A); Ak, Bk = [np.eye(n)], [np.zeros((n, T))]
    for k in range(T):                                       # x_k = Ak[k] x + Bk[k] z
        Bn = A @ Bk[-1]; Bn[:, k:k + 1] += B; Bk.append(Bn); Ak.append(A @ Ak[-1])
    S = [np.c_[Ak[k], Bk[k]] for k in range(T + 1)]
    rows, kinds = [], []
    for k in range(1, T + 1):                                # |p_k| <= b (k = 0 is the set itself)
        rows += [S[k][0], -S[k][0]]; kinds += ['b', 'b']
    if kind == 'lag':                                        # |kp (u_k - p_k) - kd v_k| <= a_max per tick
        for k in range(T):
            r = -KP * S[k][0] - KD * S[k][1]; r[n + k] += KP
            rows += [r, -r]; kinds += ['a', 'a']
    bounds = [(None, None)] * n + ([(-AMAX, AMAX)] * T if kind == 'di' else [(None, None)] * T)
    return {'n': n, 'T': T, 'AB_T': S[T], 'P': np.array(rows), 'kinds': kinds, 'bounds': bounds}


def half_sphere(n, N):
    """One of each antipodal pair of N unit directions (the sets are symmetric, S = -S, so the support
    in -d equals that in d: half the LPs). Uniform angles in 2D, a Fibonacci lattice in 3D (+ the axes)."""
    if n == 2:
        t = np.arange(N // 2) * 2 * np.pi / N; return np.c_[np.cos(t), np.sin(t)]
    i = np.arange(N) + 0.5; ph = np.arccos(1 - 2 * i / N); th = np.pi * (1 + 5 ** 0.5) * i
    U = np.c_[np.cos(th) * np.sin(ph), np.sin(th) * np.sin(ph), np.cos(ph)]
    return np.r_[U[U[:, 2] > 0], np.eye(3)]


def max_rci(pp, U, b, w, warm=None, maxit=60, adapt=5, tol=1e-6):
    """Outer approximation of the maximal RCI set {x : |p| <= b, ...} as {|D x| <= c}; None = proven empty.
    S_{k+1} = S_k ∩ {x : exists z, path rows hold, x_T + [+-w; 0] in S_k}; the kick is removed exactly by
    shrinking each row by |D_i1| w, the projection by LP supports. The directions are whitened with the
    second moment of the LP maximisers for the first `adapt` iterations (the lag set is a thin slab in
    (v, a) that fixed directions approximate badly), then frozen. Any direction set gives an outer set,
    so emptiness is a proof; `warm` (an outer set for a larger b, hence containing this one) skips ahead.
    Returns (D, c, Z), Z the maximisers [x; z]: a maximiser still feasible for the next (smaller) LP
    keeps its value (support(S_k+1) <= support(S_k) = d x*), which saves most LPs near convergence."""
    n, T = pp['n'], pp['T']
    P = pp['P']; pr = np.array([b if k == 'b' else AMAX for k in pp['kinds']])
    E0 = np.zeros((2, n + T)); E0[0, 0], E0[1, 0] = 1.0, -1.0               # |p_0| <= b
    ET = np.r_[pp['AB_T'][:1], -pp['AB_T'][:1]]                              # |p_T| <= b - w
    if warm is None:
        D, H, g, prev, it0 = U, np.zeros((0, n)), np.zeros(0), None, 0
    else:
        D, c, Z = warm; fin = np.isfinite(c)
        H, g, prev, it0 = D[fin], c[fin], (c, Z), adapt
    for it in range(it0, maxit):
        Hs, gs = np.r_[H, -H], np.r_[g, g]                   # both sides of every row
        A_ub = np.r_[P, E0, ET, np.c_[Hs, np.zeros((len(Hs), T))], Hs @ pp['AB_T']]
        b_ub = np.r_[pr, [b, b, b - w, b - w], gs, gs - np.abs(Hs[:, 0]) * w]
        c, Z = np.full(len(D), np.inf), np.full((len(D), n + T), np.nan)
        for i, d in enumerate(D):
            if prev is not None and np.isfinite(prev[0][i]) and np.all(A_ub @ prev[1][i] <= b_ub + 1e-9):
                c[i], Z[i] = prev[0][i], prev[1][i]; continue
            r = linprog(-np.r_[d, np.zeros(T)], A_ub=A_ub, b_ub=b_ub, bounds=pp['bounds'],
                        method='highs-ds', options={'presolve': False})
            if r.status == 2 and linprog(np.zeros(n + T), A_ub=A_ub, b_ub=b_ub, bounds=pp['bounds'],
                                         method='highs').status == 2:   # re-check: emptiness is the proof
                return None
            if r.status == 0:                                # status 3 (unbounded): no row this way
                c[i], Z[i] = -r.fun + 1e-7, r.x              # small slack: keep it an outer set
                if prev is not None:
                    c[i] = min(c[i], prev[0][i])
        fin = np.isfinite(c)
        if it < adapt and fin.all():
            lam, V = np.linalg.eigh(Z[:, :n].T @ Z[:, :n] / len(Z))
            lam = np.maximum(lam, 1e-6 * lam.max())          # a flat set (b = w̄) must not collapse D
            Dn = U @ (V / np.sqrt(lam)) @ V.T                # d = Sigma^-1/2 u: uniform when whitened
            H, g, prev, D = D, c, None, Dn / np.linalg.norm(Dn, axis=1)[:, None]
            continue
        done = prev is not None and fin.all() and np.isfinite(prev[0]).all() and np.max(np.abs(prev[0] - c)) < tol
        H, g, prev = D[fin], c[fin], (c, Z)
        if done:
            break
    return D, c, Z


def lower_bound(job):
    """Largest b (on a 0.005 grid) at which the outer set is provably empty: b_min >= this."""
    kind, w, N = job
    pp = period_problem(kind); U = half_sphere(pp['n'], N)
    t0 = time.time()
    warm = max_rci(pp, U, w, w)
    if warm is not None:                                     # b >= w̄ is trivial (|p_T| <= b - w̄)
        return kind, w, w, w, time.time() - t0
    lo, step = w, 0.02 + 0.25 * w
    while True:                                              # bracket: hi non-empty
        hi = lo + step; warm = max_rci(pp, U, hi, w)
        if warm is not None:
            break
        lo, step = hi, 2 * step
    while hi - lo > 0.005:
        mid = 0.5 * (lo + hi); s = max_rci(pp, U, mid, w, warm=warm)
        if s is None:
            lo = mid
        else:
            hi, warm = mid, s
    return kind, w, lo, hi, time.time() - t0


# ----------------------------------------------------------------------------- output
def fmt(x, n=2):
    return '—' if x is None else f'{x:.{n}f}'


def cell(d):
    """b and d_safe + 2b; an inadmissible design shows — with its raw extent in brackets."""
    if d is None:
        return f"{'—':>14}"
    if not d['admissible']:
        return f"{'— [' + fmt(d['b_raw']) + ']':>14}"
    return f"{fmt(d['b']):>6} {fmt(DSAFE + 2 * d['b']):>7}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--accel-budget', type=float, default=3.0,
                    help='accel left for the error = a_max - what the nominal plan needs (default 3 of 6)')
    ap.add_argument('--quick', action='store_true', help='3 w̄ values, fewer directions, no JSON')
    ap.add_argument('--k3', action='store_true', help='also search k3 in {-0.3..0.3} (lag tube, coarse)')
    ap.add_argument('--mid-kick', action='store_true',
                    help='add the kick landing at the in-between tick to its accel error (off: as specified)')
    args = ap.parse_args()
    global MID_KICK
    MID_KICK = args.mid_kick
    t0 = time.time(); bud = args.accel_budget
    wbars = [0.05, 0.15, 0.5] if args.quick else WBARS
    ndir = {'di': 32 if args.quick else 128, 'lag': 60 if args.quick else 400}   # full sphere counts
    print('$ /usr/bin/python3 tools/robust_study/' + os.path.basename(sys.argv[0]) + ' ' + ' '.join(sys.argv[1:]))
    mk = ' ⊕ the kick landing there' if MID_KICK else ''
    k3txt = 'k3 in {-0.3..0.3}' if args.k3 else 'k3 = 0'
    print(f"""
Method. Designs: per axis and per 0.2 s update step the error between the measured state and the plan
obeys e+ = Phi_D e + w, Phi_D = (A + B K)^2 (exact ZOH per 0.1 s tick, u = r + K e at every tick), w in
W = hull of the kick [w̄; 0] at lag 0 and Phi [w̄; 0] at lag 1 ⊕ a residual box; b = position extent of
the minimal RPI set F_inf = ⊕ Phi_D^s W (summed supports). Admissible if the commanded-accel error
extent (max of the update instant, F_inf, and the tick between, Phi F_inf{mk}) <= {bud:g} m/s² and the
velocity extent < {VMAX:g} m/s. Tube: K by grid search (k1 in [-4, 0.5], k2 in [-2, 0.5], {k3txt},
rho(Phi) < 0.98). Lower bounds: maximal robust controlled invariant set of the post-kick state over one
0.3 s kick period (S <- S ∩ proj{{path constraints hold, x_T ± w̄ e1 in S}}), the kick removed exactly per
half-space, the projection by LP support functions in {ndir['di']} (2D) / {ndir['lag']} (3D, whitened) directions.
That is an OUTER approximation, so "empty" is a proof: the reported b is a valid LOWER bound (the largest
b of a 0.005 bisection proven empty, or the trivial b >= w̄) for every controller of the stated class
(LB1: any |a| <= {AMAX:g} piecewise constant over 0.01 s, |p| <= b at each 0.01 s; LB2: any setpoint sequence,
one per tick, through the lag autopilot, |a_cmd| <= {AMAX:g} and |p| <= b at the ticks).
""")
    z2, z3 = np.zeros((1, 2)), np.zeros((1, 3))      # sanity numbers of the brief (w̄ = 0.15)
    print('sanity (w̄ = 0.15): hold law, hold model b = %.3f (1.51); hold law, lag model b = %.3f (0.92); '
          'tube, lag model, budget 4: b = %.3f (0.64)\n' % (
              design('hold', z2, 0.15, RESID['hold'], bud)['b_raw'],
              design('lag', z3, 0.15, RESID['lag'], bud)['b_raw'], tube('lag', 0.15, RESID['lag'], 4.0)['b_raw']))
    jobs = sorted([(k, w, ndir[k]) for k in ('lag', 'di') for w in wbars], key=lambda j: -j[1])
    with multiprocessing.Pool(2) as pool:
        async_lb = pool.map_async(lower_bound, jobs, chunksize=1)
        rows = []
        for w in wbars:                                      # designs (cheap) while the LBs run
            row = {'wbar': w}
            for case, scale in (('identified', 1.0), ('kicks only', 0.0)):
                rh, rl = tuple(scale * np.array(RESID['hold'])), tuple(scale * np.array(RESID['lag']))
                row[case] = {
                    'hold law, hold model': design('hold', np.zeros((1, 2)), w, rh, bud),
                    'hold law, lag model': design('lag', np.zeros((1, 3)), w, rl, bud),
                    'tube, lag model': tube('lag', w, rl, bud,
                                            k3s=tuple(np.arange(-0.3, 0.301, 0.1)) if args.k3 else (0.0,))}
            rows.append(row)
        lbs = {(k, w): (lo, hi, t) for k, w, lo, hi, t in async_lb.get()}
    for row in rows:
        for k, name in (('di', 'LB1 a_max only'), ('lag', 'LB2 through autopilot')):
            lo, hi, t = lbs[(k, row['wbar'])]
            row[name] = {'b': lo, 'b_not_proven_empty': hi, 'd_safe_plus_2b': DSAFE + 2 * lo, 'seconds': t}

    hdr = (f"{'w̄':>5} | {'hold law/hold':>14} | {'hold law/lag':>14} | {'tube/lag':>14} {'K (k3 = 0)' if not args.k3 else 'K':>16} |"
           f" {'LB1 a_max':>14} | {'LB2 autopilot':>14}")
    for case in ('identified', 'kicks only'):
        res = 'residual hold (0.09, 0.31), lag (0.02, 0.045, 1.4)' if case == 'identified' else 'zero residual'
        print(f"\n== {case} ({res}); accel budget {bud:g} m/s²; each cell: b  d_safe+2b (m)")
        print(hdr); print('-' * len(hdr))
        for row in rows:
            d = row[case]; tb = d['tube, lag model']
            K = '' if tb is None else ' '.join(f'{k:.2f}' for k in (tb['K'] if abs(tb['K'][2]) > 1e-9 else tb['K'][:2]))
            lb = [row[n]['b'] for n in ('LB1 a_max only', 'LB2 through autopilot')]
            print(f"{row['wbar']:>5.2f} | {cell(d['hold law, hold model'])} | {cell(d['hold law, lag model'])} |"
                  f" {cell(tb)} {K:>16} | {lb[0]:>6.3f} {DSAFE + 2 * lb[0]:>7.2f} |"
                  f" {lb[1]:>6.3f} {DSAFE + 2 * lb[1]:>7.2f}")
    print("\n— = no admissible set ([x] = its position extent anyway). LB = valid lower bounds on b "
          "(outer approximation proven empty just below); d_safe = 0.5 m.")
    print(f'runtime {time.time() - t0:.1f} s')
    if not args.quick:
        out = {'command': ' '.join(['/usr/bin/python3', 'tools/robust_study/tube_study.py'] + sys.argv[1:]),
               'accel_budget': bud, 'a_max': AMAX, 'v_max': VMAX, 'd_safe': DSAFE, 'residual_boxes': RESID,
               'directions': ndir, 'lower_bound_note': 'outer approximation of the maximal RCI set; b is the '
               'largest value proven empty (valid lower bound), b_not_proven_empty the bisection upper end',
               'rows': rows, 'runtime_s': time.time() - t0}
        with open(os.path.join(HERE, 'tube_study_results.json'), 'w') as f:
            json.dump(out, f, indent=1, ensure_ascii=False)
        print('wrote tools/robust_study/tube_study_results.json')


if __name__ == '__main__':
    main()
