#!/usr/bin/python3
"""The tube with memory: a finite-impulse-response (FIR) disturbance feedback against the static gain K.

docs/robust_design.md §9.7. Per axis, the lag model [p, v, a] of §9.2 (exact ZOH per tick). Today's
tube (§9.3) corrects the error with a static gain, u_t = r + K (x_t - [r; 0; 0]): one kick's error
then decays as (A + B K)^s, a fixed exponential, and its acceleration is spent in proportion to the
error at every tick. The law studied here remembers the disturbances it measured:

    u_t = r_t + sum_{s=0}^{M-1} H_s w^_{t-s},     w^_t = x_t - (A x_{t-1} + B u_{t-1}),

w^ the one-tick model residual the vehicle measures (kicks, the physics' residual, all of it), and the
rows H_s chosen OFFLINE by one linear program so that every disturbance's error response T_s
(T_0 = I, T_{s+1} = A T_s + B H_s) is exactly zero after M ticks (deadbeat: T_M = 0). That makes the
error set a FINITE Minkowski sum (M terms, no F_inf series), and b, the tightening and the
acceleration the error takes are finite sums of |c T_s g| over the disturbance's generators g — the
"system level disturbance reachable sets" of Sieber, Zanelli, Bennani & Zeilinger (2022), computed
offline; the LP is the l1 design of Dahleh & Pearson (1987) over FIR responses. A static K is the
special case H_s = K T_s, so the LP's b can only be smaller.

Disturbance model (as the C++ W, robust_design.md §1.1): per update step (g ticks) one position kick
of |w| <= w̄ landing at any tick of the step (the hull of its lags) and the identified residual box
(p, v, a) once per step; --kick-every k instead places the kicks exactly every k ticks (the
scenario's schedule; less conservative). The error's extents are the worst over the phases of the
disturbances relative to the tick looked at (every tick, not only the update instants).

    /usr/bin/python3 tools/robust_study/fir_tube_study.py                     # case 3's timing (~20 s)
    /usr/bin/python3 tools/robust_study/fir_tube_study.py --step-ticks 5 --memory 15 --residual 0.03 0.06 1.6
    /usr/bin/python3 tools/robust_study/fir_tube_study.py --check             # + a simulated check

--check simulates the closed loop of the designed law on the linear model: 2000 random disturbance
sequences (vertices of W, random phases) and, per design, the sign-matched worst sequence for the
position row. No simulated |p| may exceed b (b is the support of the finite sum) and the worst
sequence must reach it (b is tight); it prints both.
"""
import argparse, os, sys
import numpy as np
from scipy.optimize import linprog

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tube_study as ts  # noqa: E402  (zoh, plant, the case-3 constants)

A, B = ts.zoh(*ts.plant('lag'), ts.TICK)
N_X = 3
B = B[:, 0]
CP = np.eye(N_X)[0]
CV = np.eye(N_X)[1]
CA_OPEN = -np.array([ts.KP, ts.KD, 0.0])    # a_cmd error = kp (v_corr - p) - kd v  (v_corr = H w)


def generators(wbar, resid, step_ticks):
    """(kind, generator, period, lags): a generator g enters at ticks t ≡ lag (mod period) for one lag
    of `lags` — the kick at any tick of the step (its lags, hull), the residual once per step."""
    gens = [('kick', np.array([wbar, 0.0, 0.0]))]
    gens += [('resid', resid[j] * np.eye(N_X)[j]) for j in range(N_X) if resid[j] > 0]
    return gens


def windows(step_ticks, kick_every, S):
    """For each observation phase: per generator kind, the windows of ages (ticks since the
    disturbance entered) that one disturbance can have. The C++ W (kick_every = 0): one kick and
    one residual per update step, at any tick of the step -- seen q ticks after an update, the
    current step's disturbance has an age in [0, q], the one of j steps back an age in
    [q + 1 + (j - 1) g, q + j g]; each window contributes its worst age (the hull over the lag, as
    the C++ W). kick_every = k: kicks exactly every k ticks, one age per window, every phase."""
    g = step_ticks
    out = []
    if kick_every:
        k = kick_every
        for pk in range(k):
            for q in range(g):
                # at most one kick in any k consecutive ticks (any spacing >= k): one kick per window
                # of k ages, anywhere in it -- a superset of every such sequence, the scenario's fixed
                # schedule included
                kick = [list(range(max(0, pk + (j - 1) * k + 1), min(S, pk + j * k + 1)))
                        for j in range(0, S // k + 2)]
                kick = [w for w in kick if w]
                res = [list(range(0, q + 1))] + [list(range(q + 1 + (j - 1) * g, min(S, q + j * g + 1)))
                                                 for j in range(1, S // g + 2)]
                out.append({'kick': kick, 'resid': [w for w in res if w]})
        return out
    for q in range(g):
        win = [list(range(0, q + 1))] + [list(range(q + 1 + (j - 1) * g, min(S, q + j * g + 1)))
                                         for j in range(1, S // g + 2)]
        win = [w for w in win if w]
        out.append({'kick': win, 'resid': win})
    return out


def design(wbar, resid, budget, step_ticks=2, memory=15, kick_every=0, vmax=ts.VMAX):
    """The LP: minimize b over H_0..H_{M-1} s.t. T_M = 0, accel extent <= budget, velocity extent <
    vmax. Returns dict(b, a_ext, v_ext, H (M x 3), status)."""
    M = memory
    S = M + 1                           # T_s = 0 for s >= M
    gens = generators(wbar, resid, step_ticks)
    Ap = [np.linalg.matrix_power(A, s) for s in range(S + 1)]
    nv = M * N_X

    def lin(c, s, g, accel):
        """c T_s g (+ kp H_s g for the accel row) as const + coef . vec(H)."""
        const = c @ Ap[s] @ g
        coef = np.zeros(nv)
        for k in range(min(s, M)):
            coef[k * N_X:(k + 1) * N_X] += (c @ Ap[s - 1 - k] @ B) * g
        if accel and s < M:
            coef[s * N_X:(s + 1) * N_X] += ts.KP * g
        return const, coef

    rows = {'p': (CP, False), 'v': (CV, False), 'a': (CA_OPEN, True)}
    terms = [(r, gi, s) for r in rows for gi in range(len(gens)) for s in range(S)]
    idx = {t: i for i, t in enumerate(terms)}
    wins = windows(step_ticks, kick_every, S)
    maxes = [(r, qi, gi, wi) for r in rows for qi, ph in enumerate(wins) for gi, (kind, _) in enumerate(gens)
             for wi in range(len(ph[kind]))]
    midx = {m: i for i, m in enumerate(maxes)}
    nt, nm = len(terms), len(maxes)
    nvar = nv + nt + nm + 1
    Aub, bub = [], []
    for i, (r, gi, s) in enumerate(terms):
        c, acc = rows[r]
        c0, cf = lin(c, s, gens[gi][1], acc)
        for sign in (1.0, -1.0):        # |c0 + cf.h| <= t_i
            row = np.zeros(nvar)
            row[:nv] = sign * cf
            row[nv + i] = -1.0
            Aub.append(row)
            bub.append(-sign * c0)
    for (r, qi, gi, wi), mi in midx.items():   # window max >= every age's term
        for s in wins[qi][gens[gi][0]][wi]:
            row = np.zeros(nvar)
            row[nv + idx[(r, gi, s)]] = 1.0
            row[nv + nt + mi] = -1.0
            Aub.append(row)
            bub.append(0.0)
    for qi, ph in enumerate(wins):
        for r in rows:
            row = np.zeros(nvar)
            for gi, (kind, _) in enumerate(gens):
                for wi in range(len(ph[kind])):
                    row[nv + nt + midx[(r, qi, gi, wi)]] = 1.0
            if r == 'p':
                row[-1] = -1.0
                bub.append(0.0)
            else:
                bub.append(budget if r == 'a' else vmax)
            Aub.append(row)
    Aeq, beq = [], []                   # T_M = 0 (deadbeat): A^M + sum_k A^{M-1-k} B H_k = 0
    for i in range(N_X):
        for j in range(N_X):
            row = np.zeros(nvar)
            for k in range(M):
                row[k * N_X + j] = (Ap[M - 1 - k] @ B)[i]
            Aeq.append(row)
            beq.append(-Ap[M][i, j])
    cost = np.zeros(nvar)
    cost[-1] = 1.0
    bounds = [(-50, 50)] * nv + [(0, None)] * (nt + nm) + [(0, None)]
    res = linprog(cost, A_ub=np.array(Aub), b_ub=np.array(bub), A_eq=np.array(Aeq),
                  b_eq=np.array(beq), bounds=bounds, method='highs')
    if res.status != 0:
        return {'status': res.status, 'b': None}
    H = res.x[:nv].reshape(M, N_X)
    e = extents_fir(H, gens, step_ticks, kick_every)
    return {'status': 0, 'b': e['p'], 'a_ext': e['a'], 'v_ext': e['v'], 'H': H}


def responses(H):
    """T_s, s = 0..M (T_M = 0 for a deadbeat design) and the accel rows kp H_s - [kp, kd, 0] T_s."""
    T = [np.eye(N_X)]
    for Hs in H:
        T.append(A @ T[-1] + np.outer(B, Hs))
    return T


def extents_fir(H, gens, step_ticks, kick_every):
    """p, v, a_cmd extents of the error (worst phase; per window its worst age), any H: for a static
    K pass H_s = K T_s with enough terms for the tail to vanish."""
    T = responses(H)
    M = len(H)
    S = len(T)
    out = {'p': 0.0, 'v': 0.0, 'a': 0.0}
    for ph in windows(step_ticks, kick_every, S):
        tot = {'p': 0.0, 'v': 0.0, 'a': 0.0}
        for kind, g in gens:
            for win in ph[kind]:
                tot['p'] += max(abs(CP @ T[s] @ g) for s in win)
                tot['v'] += max(abs(CV @ T[s] @ g) for s in win)
                tot['a'] += max(abs(ts.KP * (H[s] @ g if s < M else 0.0) + CA_OPEN @ T[s] @ g) for s in win)
        for k in out:
            out[k] = max(out[k], tot[k])
    return out


def static_K(wbar, resid, budget, step_ticks=2, kick_every=0, vmax=ts.VMAX, horizon=150):
    """Best static gain K = [k1, k2, 0] under the SAME disturbance model and tick-wise extents
    (H_s = K T_s, T_s = (A + B K)^s): a 0.25 x 0.1 grid over k1 in [-4, 0.5], k2 in [-2, 0.5],
    then a 0.05 x 0.025 grid around the best."""
    gens = generators(wbar, resid, step_ticks)

    def evaluate(K):
        Phi = A + np.outer(B, K)
        if np.max(np.abs(np.linalg.eigvals(Phi))) >= 0.98:
            return None
        T = [np.eye(N_X)]
        for _ in range(horizon):
            T.append(Phi @ T[-1])
        e = extents_fir(np.array([K @ t for t in T[:-1]]), gens, step_ticks, kick_every)
        return e if e['a'] <= budget and e['v'] < vmax else None

    def search(k1s, k2s, best):
        for k1 in k1s:
            for k2 in k2s:
                K = np.array([k1, k2, 0.0])
                e = evaluate(K)
                if e is not None and (best is None or e['p'] < best['b']):
                    best = {'b': e['p'], 'a_ext': e['a'], 'v_ext': e['v'], 'K': K}
        return best

    best = search(np.arange(-4.0, 0.5001, 0.25), np.arange(-2.0, 0.5001, 0.1), None)
    if best is None:
        return None
    k1, k2 = best['K'][:2]
    return search(np.clip(np.arange(k1 - 0.25, k1 + 0.2501, 0.05), -4, 0.5),
                  np.clip(np.arange(k2 - 0.1, k2 + 0.1001, 0.025), -2, 0.5), best)


def disturbance_plan(rng, T, gens, step_ticks, kick_every, ticks, worst_at=None):
    """Per tick the disturbance vector: random (lags and signs) or, with worst_at = (t*, q-phase),
    for every window the age and sign that push p(t*) furthest (the LP's worst case, realised)."""
    g = step_ticks
    W = np.zeros((ticks, N_X))
    for kind, gen in gens:
        if kind == 'kick' and kick_every:
            starts = range(int(rng.integers(kick_every)), ticks, kick_every)
            lag_of = {t: t for t in starts}
        else:
            lag_of = {}
            for step0 in range(0, ticks, g):
                lag_of[step0] = step0 + int(rng.integers(g))
        for t in sorted(lag_of.values()):
            if t >= ticks:
                continue
            W[t] += gen * rng.choice([-1.0, 1.0])
    if worst_at is None:
        return W
    tstar = worst_at
    W = np.zeros((ticks, N_X))
    best_tot, best_pick = -1.0, None    # one observation phase for every generator (as the extents)
    for ph in windows(step_ticks, kick_every, len(T)):
        tot, pick = 0.0, []
        for kind, gen in gens:
            for win in ph[kind]:
                s = max(win, key=lambda s: abs(CP @ T[s] @ gen))
                tot += abs(CP @ T[s] @ gen)
                pick.append((s, gen))
        if tot > best_tot:
            best_tot, best_pick = tot, pick
    for s, gen in best_pick:
        if 0 <= tstar - s < ticks:
            W[tstar - s] += gen * np.sign(CP @ T[s] @ gen)
    return W


def closed_loop(H, W):
    """Simulate u_t = sum_s H_s w^_{t-s} on the linear model (the disturbance lands, then the vehicle
    measures and commands): per tick |p| and |a_cmd|. w^ is measured as x_t - (A x_{t-1} + B u_{t-1})."""
    M = len(H)
    x_pred = np.zeros(N_X)
    x = np.zeros(N_X)
    hist = [np.zeros(N_X) for _ in range(M)]
    P, Acmd = [], []
    for w in W:
        x = x + w
        what = x - x_pred
        hist = [what] + hist[:-1]
        u = sum(H[s] @ hist[s] for s in range(M))
        Acmd.append(ts.KP * (u - x[0]) - ts.KD * x[1])
        P.append(x[0])
        x = A @ x + B * u
        x_pred = x.copy()
    return np.array(P), np.array(Acmd)


def simulate_check(H, wbar, resid, step_ticks, kick_every, runs=500, ticks=200, seed=1):
    """Random disturbance sequences at the vertices of W (random lags): the largest |p|, |a_cmd|;
    and the realised worst sequence for p at tick 150: |p(150)| (must equal b)."""
    rng = np.random.default_rng(seed)
    gens = generators(wbar, resid, step_ticks)
    mp = ma = 0.0
    for _ in range(runs):
        P, Ac = closed_loop(H, disturbance_plan(rng, None, gens, step_ticks, kick_every, ticks))
        mp, ma = max(mp, np.abs(P).max()), max(ma, np.abs(Ac).max())
    T = responses(H)
    P, _ = closed_loop(H, disturbance_plan(rng, T, gens, step_ticks, kick_every, ticks, worst_at=150))
    return mp, ma, abs(P[150])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--step-ticks', type=int, default=2, help='ticks per update step (case 3: 2, case 2: 5)')
    ap.add_argument('--memory', type=int, default=15, help='M, ticks of memory (<= the horizon in ticks)')
    ap.add_argument('--kick-every', type=int, default=0,
                    help='at most one kick in any k consecutive ticks (default 0: one per update step at any lag, as the C++ W)')
    ap.add_argument('--residual', type=float, nargs=3, default=list(ts.RESID['lag']),
                    metavar=('P', 'V', 'A'), help='residual box per step (default case 3, lag: 0.02 0.045 1.4)')
    ap.add_argument('--budgets', type=float, nargs='+', default=[3.0, 4.0],
                    help='accel left for the error (m/s^2)')
    ap.add_argument('--wbars', type=float, nargs='+', default=[0.05, 0.1, 0.15, 0.2, 0.3, 0.5])
    ap.add_argument('--check', action='store_true', help='simulate every FIR design (slower)')
    ap.add_argument('--no-static', action='store_true', help='skip the static-K grid search (the slow part)')
    args = ap.parse_args()
    print('$ /usr/bin/python3 tools/robust_study/fir_tube_study.py ' + ' '.join(sys.argv[1:]))
    print(f"lag model kp {ts.KP:g}, kd {ts.KD:g}, lag {ts.TAU_L:g} s, tick {ts.TICK:g} s; step {args.step_ticks} "
          f"ticks; kicks {'at most one per %d ticks' % args.kick_every if args.kick_every else 'one per step, any lag'}; "
          f"residual {args.residual}; memory M = {args.memory} ticks (deadbeat T_M = 0)")
    print(f"{'w̄':>5} {'budget':>6} | {'static K: b':>11} {'d+2b':>5} {'K':>12} | {'FIR: b':>7} {'d+2b':>5} {'a_ext':>5}"
          + (f" | {'sim max|p|':>10} {'worst seq':>9} {'sim max|a|':>10}" if args.check else ''))
    for w in args.wbars:
        for bud in args.budgets:
            sk = None if args.no_static else static_K(w, args.residual, bud, args.step_ticks, args.kick_every)
            fd = design(w, args.residual, bud, args.step_ticks, args.memory, args.kick_every)
            s_sk = '—'.rjust(11) + ' ' + '—'.rjust(5) + ' ' + ''.rjust(12) if sk is None else \
                f"{sk['b']:>11.3f} {ts.DSAFE + 2 * sk['b']:>5.2f} {'(%.1f, %.2f)' % (sk['K'][0], sk['K'][1]):>12}"
            s_fd = '—'.rjust(7) + ' ' + '—'.rjust(5) + ' ' + '—'.rjust(5) if fd['b'] is None else \
                f"{fd['b']:>7.3f} {ts.DSAFE + 2 * fd['b']:>5.2f} {fd['a_ext']:>5.2f}"
            line = f"{w:>5.2f} {bud:>6.1f} | {s_sk} | {s_fd}"
            if args.check and fd['b'] is not None:
                sp, sa, wp = simulate_check(fd['H'], w, args.residual, args.step_ticks, args.kick_every)
                line += f" | {sp:>10.3f} {wp:>9.3f} {sa:>10.2f}"
            print(line, flush=True)


if __name__ == '__main__':
    main()
