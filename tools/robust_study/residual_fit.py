#!/usr/bin/python3
"""How structured is the physics residual? Pools identify.py residuals over several run folders and
fits the velocity (and position) model residual of each step against the commanded model acceleration
at this update and at the previous one (a first-order attitude/thrust lag shows as r_v ~ alpha (a_k - a_{k-1})).
Usage: residual_fit.py RUN_DIR...   (docs/robust_design.md §4)"""
import sys
import numpy as np
sys.path.insert(0, __import__('os').path.dirname(__file__))
from identify import residuals

rows = []
fb = 0
for run in sys.argv[1:]:
    res = residuals(run)
    for veh, rr in res.items():
        by_axis = {}
        for r in rr:
            by_axis.setdefault(r['axis'], []).append(r)
        for a, lst in by_axis.items():
            for prev, cur in zip(lst[:-1], lst[1:]):
                if cur['fallback'] or prev['fallback']:
                    fb += 1; continue
                rows.append((cur['mp'], cur['mv'], cur['acc'], prev['acc']))
R = np.array(rows)
mp, mv, a, ap = R.T
print(f'{len(R)} steps pooled ({fb} next to a fallback excluded)')
print(f'model residual before fit: |r_p| max {abs(mp).max():.3f} p99 {np.percentile(abs(mp),99):.3f} m; '
      f'|r_v| max {abs(mv).max():.3f} p99 {np.percentile(abs(mv),99):.3f} m/s')
for name, y in (('r_v', mv), ('r_p', mp)):
    X = np.stack([a - ap, a, np.ones_like(a)], axis=1)
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    e = y - X @ coef
    r2 = 1 - e.var() / y.var()
    print(f'{name} ~ {coef[0]:+.4f} (a_k - a_k-1) {coef[1]:+.4f} a_k {coef[2]:+.4f}: R^2 {r2:.2f}; '
          f'left-over max {abs(e).max():.3f} p99 {np.percentile(abs(e),99):.3f}')
print(f'|a_k - a_k-1| max {abs(a-ap).max():.2f} p99 {np.percentile(abs(a-ap),99):.2f} m/s^2; |a_k| max {abs(a).max():.2f}')

# left-over (after the lag fit) by the size of the commanded-acceleration change: is the tail structured?
X = np.stack([a - ap, a, np.ones_like(a)], axis=1)
coef, *_ = np.linalg.lstsq(X, mv, rcond=None)
e = mv - X @ coef
da = abs(a - ap)
for lo, hi in ((0, 2), (2, 4), (4, 6), (6, 8), (8, 13)):
    s = (da >= lo) & (da < hi)
    if s.any():
        print(f'|a_k - a_k-1| in [{lo},{hi}): {s.sum():5d} steps, left-over |r_v| max {abs(e[s]).max():.3f} '
              f'p99 {np.percentile(abs(e[s]), 99):.3f}; raw |r_v| max {abs(mv[s]).max():.3f}')
Xp = np.stack([a - ap, a, np.ones_like(a)], axis=1)
cp, *_ = np.linalg.lstsq(Xp, mp, rcond=None)
ep_ = mp - Xp @ cp
for lim in (2, 4, 6, 13):
    s = da < lim
    print(f'|a_k - a_k-1| < {lim}: raw |r_p| max {abs(mp[s]).max():.3f}, |r_v| max {abs(mv[s]).max():.3f}; '
          f'after the lag fit |r_p| max {abs(ep_[s]).max():.3f}, |r_v| max {abs(e[s]).max():.3f}')
