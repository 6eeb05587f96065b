#!/usr/bin/python3
"""Random convex obstacle meshes nobody here drew (issue 10: "meshes nobody here made").

    random_meshes.py OUT_DIR [--count 20] [--seed 1] [--kind hull|prism] [--height 3] [--centred]

Each mesh is the convex hull of 6-24 points drawn in the unit box [-0.5, 0.5]^2 x [0, height],
turned by a random rotation about all three axes (kind hull: skewed solids such as tilted
octahedra and wedges, whose footprint changes with the altitude) or about z only (kind prism:
vertical prisms with random polygonal footprints), then scaled and shifted back into the same unit
box, so that a scenario's `position_m` and `scale` put it where the original obstacle stood
(--centred: z in [-height/2, height/2], like assets/obstacles/cube.obj; default [0, height], like
the prisms). Writes
OUT_DIR/rand_<kind>_<k>.obj (k = 1..count) with outward triangles, and prints their paths, comma
separated, for `skein sweep --grid obstacles.N.mesh=...`. Deterministic in --seed.
"""
import argparse
import os
import sys

import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation


def one_mesh(rng, kind, height, centred):
    n = int(rng.integers(6, 25))
    z0 = -height / 2 if centred else 0.0
    lo = np.array([-0.5, -0.5, z0])
    hi = np.array([0.5, 0.5, z0 + height])
    if kind == "prism":
        xy = rng.uniform(-0.5, 0.5, size=(n, 2))
        angle = rng.uniform(0, 2 * np.pi)
        c, s = np.cos(angle), np.sin(angle)
        xy = xy @ np.array([[c, -s], [s, c]]).T
        pts = np.vstack([np.c_[xy, np.full(n, lo[2])], np.c_[xy, np.full(n, hi[2])]])
    else:
        pts = rng.uniform(lo, hi, size=(n, 3)) - (lo + hi) / 2
        pts = Rotation.random(random_state=int(rng.integers(1 << 31))).apply(pts)
    # back into the unit box (per axis), so the scenario's scale means what it meant
    pmin, pmax = pts.min(axis=0), pts.max(axis=0)
    pts = lo + (pts - pmin) / (pmax - pmin) * (hi - lo)
    hull = ConvexHull(pts)
    centre = pts[hull.vertices].mean(axis=0)
    used = sorted(set(hull.simplices.flatten()))
    index = {v: i + 1 for i, v in enumerate(used)}
    faces = []
    for tri in hull.simplices:
        a, b, c = pts[tri[0]], pts[tri[1]], pts[tri[2]]
        if np.dot(np.cross(b - a, c - a), a - centre) < 0:  # outward normals
            tri = [tri[0], tri[2], tri[1]]
        faces.append([index[v] for v in tri])
    return [pts[v] for v in used], faces


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--count", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--kind", choices=["hull", "prism"], default="hull")
    ap.add_argument("--height", type=float, default=3.0)
    ap.add_argument("--centred", action="store_true")
    a = ap.parse_args()
    if a.count < 1 or not a.height > 0:
        sys.exit("random_meshes.py: --count must be >= 1 and --height > 0")
    os.makedirs(a.out, exist_ok=True)
    rng = np.random.default_rng(a.seed)
    paths = []
    for k in range(1, a.count + 1):
        verts, faces = one_mesh(rng, a.kind, a.height, a.centred)
        path = os.path.abspath(os.path.join(a.out, "rand_%s_%d.obj" % (a.kind, k)))
        with open(path, "w") as f:
            f.write("# random convex %s %d of seed %d (tools/robust_study/random_meshes.py)\n"
                    % (a.kind, k, a.seed))
            for v in verts:
                f.write("v %.6f %.6f %.6f\n" % tuple(v))
            for t in faces:
                f.write("f %d %d %d\n" % tuple(t))
        paths.append(path)
    print(",".join(paths))


if __name__ == "__main__":
    main()
