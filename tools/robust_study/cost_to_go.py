#!/usr/bin/python3
"""Case 3 cost-to-go (docs/robust_design.md §3): visibility graph over the obstacle vertices inflated by
r_v + box (box = terminal hover box half-width, the actual-position extent rho + m_N), Dijkstra to each
target, and what the leader's straight-line cost does at wall 1 versus the cost-to-go.
    /usr/bin/python3 tools/robust_study/cost_to_go.py"""
import heapq, math
import numpy as np

RV = 0.0397 + 0.0231348 + 0.1
WALLS = {'wall1': (6.0, 12.0, 0.3, 3.3), 'wall2': (21.0, 25.0, -0.2, 2.8)}   # x0, x1, y0, y1 (case3.yaml)
EPS = 0.05


def inflate(w, d):
    x0, x1, y0, y1 = w
    return (x0 - d, x1 + d, y0 - d, y1 + d)


def seg_hits_box(p, q, b):
    """does the open segment p-q enter the open box b (Liang-Barsky)"""
    x0, x1, y0, y1 = b
    t0, t1 = 0.0, 1.0
    dx, dy = q[0] - p[0], q[1] - p[1]
    for pp, qq in ((-dx, p[0] - x0), (dx, x1 - p[0]), (-dy, p[1] - y0), (dy, y1 - p[1])):
        if abs(pp) < 1e-12:
            if qq <= 0: return False
        else:
            t = qq / pp
            if pp < 0: t0 = max(t0, t)
            else: t1 = min(t1, t)
    return t1 - t0 > 1e-9


def visible(p, q, boxes):
    return not any(seg_hits_box(p, q, b) for b in boxes)


def graph(delta, target):
    boxes = [inflate(w, delta) for w in WALLS.values()]
    nodes = [tuple(target)]
    for w in WALLS.values():
        x0, x1, y0, y1 = inflate(w, delta + EPS)
        nodes += [(x0, y0), (x0, y1), (x1, y0), (x1, y1)]
    # Dijkstra from the target over visible pairs
    n = len(nodes)
    dist = [math.inf] * n; dist[0] = 0.0; nxt = [None] * n
    pq = [(0.0, 0)]
    while pq:
        d, i = heapq.heappop(pq)
        if d > dist[i]: continue
        for j in range(n):
            if j != i and visible(nodes[i], nodes[j], boxes):
                nd = d + math.dist(nodes[i], nodes[j])
                if nd < dist[j]:
                    dist[j] = nd; nxt[j] = i; heapq.heappush(pq, (nd, j))
    return nodes, dist, nxt, boxes


def ctg(p, nodes, dist, boxes):
    best = (math.inf, None)
    for j, r in enumerate(nodes):
        if dist[j] < math.inf and visible(p, r, boxes):
            best = min(best, (math.dist(p, r) + dist[j], j))
    return best


def main():
    for name, box in (('today K=0, W position-only (code ρ 1.37 m; the doubling gives 2 m)', 2.0),
                      ('K=0, W position-only (exact)', 1.37), ('K=0, W lag (recommended)', 1.60),
                      ('nominal (no box)', 0.0)):
        delta = RV + box
        print(f'== {name}: inflation r_v + box = {delta:.2f} m ==')
        for tname, start, target in (('target 1', (0.0, 0.0), (16.0, 0.0)), ('target 2', (16.0, 0.0), (30.0, -1.0))):
            nodes, dist, nxt, boxes = graph(delta, target)
            c, j = ctg(start, nodes, dist, boxes)
            path = [start]; k = j
            while k is not None:
                path.append(nodes[k]); k = nxt[k]
            straight = math.dist(start, target)
            blocked = not visible(start, target, boxes)
            ymin = min(p[1] for p in path)
            print(f'  {tname}: straight line {"BLOCKED" if blocked else "clear"}; shortest path {c:.2f} m vs straight '
                  f'{straight:.2f} m (+{100*(c/straight-1):.1f} %); via ' + ' -> '.join(f'({x:.2f}, {y:.2f})' for x, y in path[1:-1])
                  + f'; lowest y {ymin:.2f}')
        # the stall at wall 1 with the straight-line cost: leader at (4, 0) — best terminal point a few m ahead
        nodes, dist, nxt, boxes = graph(delta, (16.0, 0.0))
        # points the leader could choose as a hover point 2-4 m ahead; the straight-line cost sum over the
        # horizon is ~ N * ||p - target||^2: compare "stop at the wall" with "dip under it"
        stop = (6.0 - delta - EPS, 0.0)
        dip = (6.0 + 0.5, 0.3 - delta - EPS)
        for label, q in (('stop in front of wall 1', stop), ('dip under wall 1', dip)):
            ok = not any(b[0] < q[0] < b[1] and b[2] < q[1] < b[3] for b in boxes)
            sl = math.dist(q, (16, 0)) ** 2
            cg = ctg(q, nodes, dist, boxes)[0]
            print(f'  hover point {label} {q[0]:.2f}, {q[1]:.2f} ({"valid" if ok else "INSIDE"}): '
                  f'straight-line ||p - p_f||^2 {sl:.1f}, cost-to-go {cg:.2f} m')


if __name__ == '__main__':
    main()
