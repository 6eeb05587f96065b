#!/usr/bin/env python3
"""Test meshes as users have them (issue 24; docs/benchmarks.md "Large meshes").

  make_meshes.py sphere  FACES OUT.stl   convex: the hull of FACES/2 + 2 Fibonacci points on the
                                         ellipsoid with semi-axes 0.5, 0.45, 0.4 m (binary STL)
  make_meshes.py shuffled FACES OUT.stl  the same hull with every other triangle's winding reversed
                                         (a CAD export whose faces are not consistently wound)
  make_meshes.py torus   FACES OUT.stl   non-convex, one connected closed surface: a torus, major
                                         radius 0.35 m, minor 0.15 m, about FACES triangles
  make_meshes.py gate    OUT.obj         a gate frame as three bodies in one OBJ (two posts, a beam):
                                         posts 0.5 x 0.5 x 5 m with inner faces at y = +-2.5 m, a beam
                                         0.5 x 6 x 0.5 m on top; the opening is 5 m wide and 4.5 m
                                         tall; z from 0 (assets/gate.obj)
  make_meshes.py gate_fused OUT.obj [LEVELS]
                                         the same frame as ONE closed surface (posts and beam fused:
                                         an inverted U, posts 0.5 m square, beam 0.5 m deep on top,
                                         the same 5 m x 4.5 m opening; assets/gate_fused.obj), each
                                         triangle split in 4 LEVELS times (0: 28 triangles; 4: 7 168,
                                         5: 28 672: the same solid as a large non-convex mesh)
  make_meshes.py ring_gate OUT.obj       a ring gate: a torus standing in the plane x = 0 (axis x),
                                         major radius 2.5 m, tube radius 0.25 m, 64 x 12 quads
                                         (1 536 triangles), centre z = 2.75 (so z from 0 to 5.5);
                                         the opening is a disc of radius 2.25 m (assets/ring_gate.obj)

Deterministic (no random numbers). Needs numpy (but gate, gate_fused, ring_gate), and scipy for
`sphere`/`shuffled`.
"""
import struct
import sys

try:
    import numpy as np
except ImportError:  # gate, gate_fused and ring_gate need only the standard library
    np = None


def write_stl(path, vertices, triangles):
    v = np.asarray(vertices, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64)
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    n = np.cross(b - a, c - a)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    rec = np.zeros(len(t), dtype=[("n", "<f4", 3), ("a", "<f4", 3), ("b", "<f4", 3),
                                  ("c", "<f4", 3), ("attr", "<u2")])
    rec["n"], rec["a"], rec["b"], rec["c"] = n, a, b, c
    with open(path, "wb") as f:
        f.write(b"skein test mesh".ljust(80, b" "))
        f.write(struct.pack("<I", len(t)))
        f.write(rec.tobytes())


def sphere(faces):
    from scipy.spatial import ConvexHull
    n = max(4, faces // 2 + 2)
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    r = np.sqrt(1 - z * z)
    phi = np.pi * (1 + 5 ** 0.5) * i
    # float32 positions (what a binary STL holds), so the hull is of the points written
    p = (np.c_[r * np.cos(phi), r * np.sin(phi), z] * [0.5, 0.45, 0.4]).astype(np.float32)
    p = p.astype(np.float64)
    hull = ConvexHull(p)
    tri = hull.simplices.copy()
    # outward winding: the normal points away from the centre
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    flip = np.einsum("ij,ij->i", np.cross(b - a, c - a), a) < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    return p, tri


def torus(faces, R=0.35, r=0.15):
    m = max(3, int(round((faces / 2) ** 0.5 * 1.6)))  # around the major circle
    k = max(3, faces // (2 * m))                        # around the tube
    u = 2 * np.pi * np.arange(m) / m
    w = 2 * np.pi * np.arange(k) / k
    U, W = np.meshgrid(u, w, indexing="ij")
    p = np.c_[((R + r * np.cos(W)) * np.cos(U)).ravel(), ((R + r * np.cos(W)) * np.sin(U)).ravel(),
              (r * np.sin(W)).ravel()]
    idx = lambda a, b: (a % m) * k + (b % k)
    tri = []
    for a in range(m):
        for b in range(k):
            tri.append((idx(a, b), idx(a + 1, b), idx(a + 1, b + 1)))
            tri.append((idx(a, b), idx(a + 1, b + 1), idx(a, b + 1)))
    return p, np.array(tri)


def gate(path):
    # posts 0.5 x 0.5 x 5 m with inner faces at y = +-2.5, a beam 0.5 x 6 x 0.5 m on top (z 4.5-5):
    # an opening 5 m wide and 4.5 m tall; three closed boxes, the posts ending inside the beam
    # (z 4.75; touching bodies would come apart too, at their non-manifold edges)
    boxes = [((-0.25, -3.0, 0.0), (0.25, -2.5, 4.75)), ((-0.25, 2.5, 0.0), (0.25, 3.0, 4.75)),
             ((-0.25, -3.0, 4.5), (0.25, 3.0, 5.0))]
    names = ["post_left", "post_right", "beam"]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    with open(path, "w") as f:
        f.write("# gate frame: two posts and a beam, three closed bodies in one file\n")
        f.write("# (tools/meshes/make_meshes.py gate); opening 5 m wide (|y| < 2.5), 4.5 m tall\n")
        for n, (lo, hi) in enumerate(boxes):
            f.write(f"o {names[n]}\n")
            for c in range(8):
                x = hi[0] if c & 1 else lo[0]
                y = hi[1] if c & 2 else lo[1]
                z = hi[2] if c & 4 else lo[2]
                f.write(f"v {x} {y} {z}\n")
            for q in quads:
                f.write("f " + " ".join(str(8 * n + i + 1) for i in q) + "\n")


def gate_fused(path, levels=0):
    # the outline in (y, z), counter-clockwise seen from +x: an inverted U whose posts (|y| 2.5-3,
    # z 0-4.5) and beam (z 4.5-5) are one polygon, extruded over x in [-0.25, 0.25]
    yz = [(-3.0, 0.0), (-2.5, 0.0), (-2.5, 4.5), (2.5, 4.5), (2.5, 0.0), (3.0, 0.0), (3.0, 5.0),
          (-3.0, 5.0)]
    n = len(yz)
    v = [(-0.25, y, z) for y, z in yz] + [(0.25, y, z) for y, z in yz]
    # the outline's triangulation (no vertex of its own inside: the surface has no T-junction)
    cap = [(0, 1, 2), (0, 2, 7), (7, 2, 3), (3, 6, 7), (3, 4, 5), (3, 5, 6)]
    t = [(a + n, b + n, c + n) for a, b, c in cap]       # x = +0.25 faces +x: as the outline runs
    t += [(a, c, b) for a, b, c in cap]                   # x = -0.25 faces -x: reversed
    for i in range(n):
        j = (i + 1) % n
        t += [(i, j, j + n), (i, j + n, i + n)]           # the side walls, facing out of the U
    v = [tuple(map(float, p)) for p in v]
    for _ in range(levels):
        mid = {}
        def m(a, b):
            k = (min(a, b), max(a, b))
            if k not in mid:
                v.append(tuple((v[a][i] + v[b][i]) / 2 for i in range(3)))
                mid[k] = len(v) - 1
            return mid[k]
        nt = []
        for a, b, c in t:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            nt += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
        t = nt
    with open(path, "w") as f:
        f.write("# gate frame as ONE closed surface: posts and beam fused (an inverted U extruded)\n")
        f.write(f"# (tools/meshes/make_meshes.py gate_fused, {levels} levels); opening 5 m wide\n")
        f.write("# (|y| < 2.5), 4.5 m tall; posts 0.5 x 0.5 m, beam 0.5 m deep at z 4.5-5; z from 0\n")
        for p in v:
            f.write("v %r %r %r\n" % p)
        for a, b, c in t:
            f.write(f"f {a + 1} {b + 1} {c + 1}\n")


def ring_gate(path, R=2.5, r=0.25, m=64, k=12, zc=2.75):
    # the torus about the z axis, ((R + r cos w) cos u, (R + r cos w) sin u, r sin w), with its
    # coordinates permuted cyclically (z -> x, x -> y, y -> z: the orientation is kept, outward)
    import math
    v = []
    for a in range(m):
        for b in range(k):
            u, w = 2 * math.pi * a / m, 2 * math.pi * b / k
            q = ((R + r * math.cos(w)) * math.cos(u), (R + r * math.cos(w)) * math.sin(u),
                 r * math.sin(w))
            v.append((q[2], q[0], zc + q[1]))
    idx = lambda a, b: (a % m) * k + (b % k)
    t = []
    for a in range(m):
        for b in range(k):
            t += [(idx(a, b), idx(a + 1, b), idx(a + 1, b + 1)),
                  (idx(a, b), idx(a + 1, b + 1), idx(a, b + 1))]
    with open(path, "w") as f:
        f.write("# ring gate: a torus standing in the plane x = 0 (axis x), major radius %g m, tube\n" % R)
        f.write("# radius %g m, %d x %d quads, centre z = %g (tools/meshes/make_meshes.py ring_gate);\n"
                % (r, m, k, zc))
        f.write("# one closed curved non-convex surface; the opening is a disc of radius %g m\n" % (R - r))
        for p in v:
            f.write("v %.12f %.12f %.12f\n" % p)
        for a, b, c in t:
            f.write(f"f {a + 1} {b + 1} {c + 1}\n")


def main(argv):
    if len(argv) < 3 or argv[1] not in ("sphere", "shuffled", "torus", "gate", "gate_fused",
                                         "ring_gate"):
        sys.exit(__doc__)
    kind = argv[1]
    if kind == "gate":
        gate(argv[2])
        return
    if kind == "gate_fused":
        gate_fused(argv[2], int(argv[3]) if len(argv) > 3 else 0)
        return
    if kind == "ring_gate":
        ring_gate(argv[2])
        return
    if len(argv) != 4:
        sys.exit(__doc__)
    faces = int(argv[2])
    if kind == "torus":
        p, t = torus(faces)
    else:
        p, t = sphere(faces)
        if kind == "shuffled":
            t[1::2] = t[1::2][:, [0, 2, 1]]
    write_stl(argv[3], p, t)
    print(f"{argv[3]}: {len(p)} vertices, {len(t)} triangles")


if __name__ == "__main__":
    main(sys.argv)
