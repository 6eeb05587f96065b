#!/usr/bin/python3
"""Held-out check of the identified W (docs/robust_design.md §4 step 4): fit the lag coefficients on
one set of run folders, apply them to another, report how often the left-over exceeds the W lag box
(r_p 0.018 m, r_v 0.108 m/s) among steps with |a_k - a_{k-1}| < 4 m/s^2, and the raw residual (no fit)
against the W jerk box (0.032 m, 0.145 m/s).
Usage: residual_holdout.py --fit RUN... --test RUN..."""
import argparse, sys, os
import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from identify import residuals


def pooled(runs):
    rows = []
    for run in runs:
        for veh, rr in residuals(run).items():
            by = {}
            for r in rr:
                by.setdefault(r['axis'], []).append(r)
            for lst in by.values():
                for prev, cur in zip(lst[:-1], lst[1:]):
                    if cur['fallback'] or prev['fallback']:
                        continue
                    rows.append((cur['mp'], cur['mv'], cur['acc'], prev['acc']))
    return np.array(rows)


ap = argparse.ArgumentParser()
ap.add_argument('--fit', nargs='+', required=True); ap.add_argument('--test', nargs='+', required=True)
a = ap.parse_args()
F = pooled(a.fit); T = pooled(a.test)
X = lambda R: np.stack([R[:, 2] - R[:, 3], R[:, 2], np.ones(len(R))], axis=1)
cv, *_ = np.linalg.lstsq(X(F), F[:, 1], rcond=None)
cp, *_ = np.linalg.lstsq(X(F), F[:, 0], rcond=None)
s = np.abs(T[:, 2] - T[:, 3]) < 4.0
ev = T[:, 1] - X(T) @ cv; ep = T[:, 0] - X(T) @ cp
print(f'test: {len(T)} axis-steps, {s.sum()} with |Δa| < 4')
print(f'  lag fit (from the fit set) left-over: |r_p| max {abs(ep[s]).max():.3f}, |r_v| max {abs(ev[s]).max():.3f}; '
      f'outside W lag box (0.018, 0.108): {np.sum((abs(ep[s]) > 0.018) | (abs(ev[s]) > 0.108))}')
print(f'  raw: |r_p| max {abs(T[s, 0]).max():.3f}, |r_v| max {abs(T[s, 1]).max():.3f}; outside W jerk box (0.032, 0.145): '
      f'{np.sum((abs(T[s, 0]) > 0.032) | (abs(T[s, 1]) > 0.145))}')
print(f'  all steps (no |Δa| bound): lag left-over |r_v| max {abs(ev).max():.3f}, raw |r_v| max {abs(T[:, 1]).max():.3f}')
