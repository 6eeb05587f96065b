#!/usr/bin/python3
"""Largest per-step velocity residual r_v (beyond the kicks, position residual r_p fixed) for which a
terminal hover set exists at case 3 (w̄ = 0.3 m, a_max 6, 0.2 s, N = 8, K_f = K), for K = 0 and for the
best K on a grid; and whether the 'raw' identified W (0.087 m, 0.43 m/s) admits any K.
    /usr/bin/python3 tools/robust_study/wv_threshold.py"""
import numpy as np
import robust_study as rs

Z = np.zeros((1, 2))


def G_of(wbar, rp, rv):
    g1 = 0.5 * (np.array([1.0, 0.0]) + rs.KICK_LATE) * wbar
    g2 = 0.5 * (np.array([1.0, 0.0]) - rs.KICK_LATE) * wbar
    return np.column_stack([g1, g2, [rp, 0.0], [0.0, rv]])


def exists(G, K):
    return rs.Design([0.2] * 8, K, K, G).rho_min() < float('inf')


K, ep, ev, ea, rho = rs._batch_extents(0.2, G_of(0.3, 0.02, 0.1), rs.K1S[::4], rs.K2S[::4])
grid = [np.array([[k[0], k[1]]]) for k, r in zip(K, rho) if r < 0.98]
for rp in (0.02, 0.04, 0.09):
    for name, Ks in (('K=0', [Z]), ('best K on a 0.1 grid', grid)):
        lo, hi = 0.0, 1.0
        while hi - lo > 0.005:
            mid = 0.5 * (lo + hi)
            G = G_of(0.3, rp, mid)
            # cheap screen first: F_inf accel extent must be below a_max
            ok = False
            for Kc in Ks:
                if rs.f_inf(Kc, 0.2, G, iters=80)['a'] < rs.AMAX and exists(G, Kc):
                    ok = True; break
            if ok: lo = mid
            else: hi = mid
        print(f'w̄ 0.3 m, r_p {rp:.2f} m: terminal set exists for r_v up to {lo:.3f} m/s ({name})')
