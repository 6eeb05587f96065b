// Exact convex decomposition by plane cuts through reflex edges (docs/geometry.md "Convex
// decomposition"). A part is always a closed, outward-oriented triangle mesh: a cut clips every
// triangle against the plane (crossing points computed once per edge, so both sides share them)
// and closes each side with a cap triangulated from the cut's boundary loops. Keeping the caps
// as triangles matters: a part's hull needs the corners where later cut planes meet inside the
// solid, and only the caps carry them (the clipped surface alone misses them).
#include "geometry/decompose.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <utility>

#include "geometry/hull_internal.h"
#include "geometry/polytope.h"

namespace skein::geometry {

namespace {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
using Tri = std::array<int, 3>;

uint64_t key(int a, int b) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

// Sorted directed edges (a -> b, triangle): the neighbour across (a, b) runs (b, a).
std::vector<std::pair<uint64_t, int>> directed(const std::vector<Tri>& tris) {
  std::vector<std::pair<uint64_t, int>> e;
  e.reserve(3 * tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k) e.emplace_back(key(tris[t][k], tris[t][(k + 1) % 3]), int(t));
  std::sort(e.begin(), e.end());
  return e;
}

// The triangle running a -> b (-1 if none, -2 if more than one: not a manifold edge).
int find_edge(const std::vector<std::pair<uint64_t, int>>& e, int a, int b) {
  const uint64_t k = key(a, b);
  auto it =
      std::lower_bound(e.begin(), e.end(), std::make_pair(k, std::numeric_limits<int>::min()));
  if (it == e.end() || it->first != k) return -1;
  if (it + 1 != e.end() && (it + 1)->first == k) return -2;
  return it->second;
}

struct Plane {
  Vec3 n;          // unit
  double d = 0.0;  // n'x = d
};

struct Reflex {
  int t = 0, u = 0;    // the triangle and its neighbour across the edge
  int a = 0, b = 0;    // the edge, as t runs it
  double score = 0.0;  // depth below the part's hull (metres)
};

// --- cap triangulation (2D: outer loops counter-clockwise, holes clockwise) ------------------

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double loop_area(const std::vector<int>& loop, const std::vector<Vec2>& xy) {
  double a = 0.0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Vec2& p = xy[static_cast<std::size_t>(loop[i])];
    const Vec2& q = xy[static_cast<std::size_t>(loop[(i + 1) % loop.size()])];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

bool inside_loop(const Vec2& p, const std::vector<int>& loop, const std::vector<Vec2>& xy) {
  bool in = false;
  for (std::size_t i = 0, j = loop.size() - 1; i < loop.size(); j = i++) {
    const Vec2& a = xy[static_cast<std::size_t>(loop[i])];
    const Vec2& b = xy[static_cast<std::size_t>(loop[j])];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

// Segments pq and rs share a point (touching counts), in exact orientation tests on doubles.
bool segments_meet(const Vec2& p, const Vec2& q, const Vec2& r, const Vec2& s) {
  const double d1 = cross2(p, q, r), d2 = cross2(p, q, s), d3 = cross2(r, s, p),
               d4 = cross2(r, s, q);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  auto on = [](const Vec2& a, const Vec2& b, const Vec2& c, double d) {
    return d == 0 && std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) &&
           std::min(a.y(), b.y()) <= c.y() && c.y() <= std::max(a.y(), b.y());
  };
  return on(p, q, r, d1) || on(p, q, s, d2) || on(r, s, p, d3) || on(r, s, q, d4);
}

// Joins a hole into the outer polygon by a bridge from the hole's rightmost vertex to the
// nearest outer vertex it sees (Eberly, "Triangulation by ear clipping" §3: one exists to the
// right). The bridge is walked both ways, so the result is one weakly simple polygon.
bool bridge(std::vector<int>& outer, const std::vector<int>& hole,
            const std::vector<std::vector<int>>& others, const std::vector<Vec2>& xy) {
  std::size_t m = 0;
  for (std::size_t i = 1; i < hole.size(); ++i) {
    const Vec2& a = xy[static_cast<std::size_t>(hole[i])];
    const Vec2& b = xy[static_cast<std::size_t>(hole[m])];
    if (a.x() > b.x() || (a.x() == b.x() && a.y() > b.y())) m = i;
  }
  const int M = hole[m];
  const Vec2& pm = xy[static_cast<std::size_t>(M)];
  std::vector<std::pair<double, std::size_t>> cand;
  for (std::size_t j = 0; j < outer.size(); ++j) {
    const Vec2& p = xy[static_cast<std::size_t>(outer[j])];
    cand.emplace_back((p - pm).squaredNorm() + (p.x() < pm.x() ? 1e300 : 0.0), j);
  }
  std::sort(cand.begin(), cand.end());
  auto blocked = [&](const std::vector<int>& loop, int P) {
    const Vec2& pp = xy[static_cast<std::size_t>(P)];
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const int a = loop[i], b = loop[(i + 1) % loop.size()];
      if (a == M || b == M || a == P || b == P) continue;
      if (segments_meet(pm, pp, xy[static_cast<std::size_t>(a)], xy[static_cast<std::size_t>(b)]))
        return true;
    }
    return false;
  };
  for (const auto& [d2, j] : cand) {
    const int P = outer[j];
    if (blocked(outer, P) || blocked(hole, P)) continue;
    bool ok = true;
    for (const auto& o : others) ok = ok && !blocked(o, P);
    if (!ok) continue;
    std::vector<int> out(outer.begin(), outer.begin() + static_cast<std::ptrdiff_t>(j) + 1);
    for (std::size_t k = 0; k <= hole.size(); ++k) out.push_back(hole[(m + k) % hole.size()]);
    out.push_back(P);
    out.insert(out.end(), outer.begin() + static_cast<std::ptrdiff_t>(j) + 1, outer.end());
    outer = std::move(out);
    return true;
  }
  return false;
}

// Ear clipping of a (weakly) simple counter-clockwise polygon. An ear is a strictly convex
// corner whose closed triangle holds no other vertex, so a vertex on a diagonal (collinear
// points of a straight cap edge) is never skipped: every loop vertex is used and the cap meets
// the clipped surface without T-junctions.
// A triangle's height over its longest side (0 for coincident corners).
double sliver_height(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  return longest > 0 ? std::abs(cross2(a, b, c)) / longest : 0.0;
}

bool ear_clip(std::vector<int> poly, const std::vector<Vec2>& xy, std::vector<Tri>& out) {
  auto P = [&](int id) -> const Vec2& { return xy[static_cast<std::size_t>(id)]; };
  // degenerate means thinner than rounding: 1e-12 of the polygon's extent
  Vec2 lo = P(poly.front()), hi = lo;
  for (const int id : poly) {
    lo = lo.cwiseMin(P(id));
    hi = hi.cwiseMax(P(id));
  }
  const double height_tol = 1e-12 * (hi - lo).norm();
  std::size_t start = 0;
  while (poly.size() > 3) {
    bool found = false;
    const std::size_t n = poly.size();
    for (std::size_t s = 0; s < n && !found; ++s) {
      const std::size_t i = (start + s) % n, ip = (i + n - 1) % n, in = (i + 1) % n;
      const int a = poly[ip], b = poly[i], c = poly[in];
      if (!(cross2(P(a), P(b), P(c)) > 0)) continue;
      bool ear = true;
      for (std::size_t k = 0; k < n && ear; ++k) {
        const int r = poly[k];
        if (r == a || r == b || r == c) continue;
        const Vec2& q = P(r);
        if (q == P(a) || q == P(b) || q == P(c)) continue;  // a pinch: the same point twice
        ear = !(cross2(P(a), P(b), q) >= 0 && cross2(P(b), P(c), q) >= 0 &&
                cross2(P(c), P(a), q) >= 0);
      }
      if (!ear) continue;
      out.push_back({a, b, c});
      poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(i));
      start = i;
      found = true;
    }
    if (!found) {
      // no strict ear: a corner that is degenerate up to rounding (a float-rounded file's cut
      // crosses nearly collinear or coincident points) is cut off as a sliver, which keeps the
      // cap closed (its two edges stay matched) and adds no area; anything else is a failure
      std::size_t flat = n;
      double flattest = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < n; ++i) {
        const double h = sliver_height(P(poly[(i + n - 1) % n]), P(poly[i]), P(poly[(i + 1) % n]));
        if (h <= height_tol && h < flattest) {
          flattest = h;
          flat = i;
        }
      }
      if (flat == n) return false;
      out.push_back({poly[(flat + n - 1) % n], poly[flat], poly[(flat + 1) % n]});
      poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(flat));
      start = flat;
    }
  }
  if (poly.size() == 3) {
    // the last corner: counter-clockwise, or degenerate up to rounding (a sliver, as above)
    const Vec2 &a = P(poly[0]), &b = P(poly[1]), &c = P(poly[2]);
    if (!(cross2(a, b, c) > 0) && !(sliver_height(a, b, c) <= height_tol)) return false;
    out.push_back({poly[0], poly[1], poly[2]});
  }
  return true;
}

// The region bounded by the loops (outer counter-clockwise, holes clockwise) as triangles.
bool triangulate(const std::vector<std::vector<int>>& loops, const std::vector<Vec2>& xy,
                 std::vector<Tri>& out) {
  std::vector<std::vector<int>> outers, holes;
  std::vector<double> outer_area;
  for (const auto& l : loops) {
    const double a = loop_area(l, xy);
    if (a > 0) {
      outers.push_back(l);
      outer_area.push_back(a);
    } else if (a < 0) {
      holes.push_back(l);
    }
  }
  std::vector<std::vector<std::vector<int>>> holes_of(outers.size());
  for (const auto& h : holes) {
    // the smallest outer loop containing the hole (a hole's vertices are on no outer loop)
    std::size_t best = outers.size();
    for (std::size_t o = 0; o < outers.size(); ++o) {
      bool in = false;
      for (const int v : h) {
        bool on_outer = std::find(outers[o].begin(), outers[o].end(), v) != outers[o].end();
        if (on_outer) continue;
        in = inside_loop(xy[static_cast<std::size_t>(v)], outers[o], xy);
        break;
      }
      if (in && (best == outers.size() || outer_area[o] < outer_area[best])) best = o;
    }
    if (best == outers.size()) return false;
    holes_of[best].push_back(h);
  }
  for (std::size_t o = 0; o < outers.size(); ++o) {
    auto& hs = holes_of[o];
    auto max_x = [&](const std::vector<int>& l) {
      double m = -std::numeric_limits<double>::infinity();
      for (const int v : l) m = std::max(m, xy[static_cast<std::size_t>(v)].x());
      return m;
    };
    std::sort(hs.begin(), hs.end(),
              [&](const auto& a, const auto& b) { return max_x(a) > max_x(b); });
    std::vector<int> poly = outers[o];
    for (std::size_t h = 0; h < hs.size(); ++h) {
      const std::vector<std::vector<int>> rest(hs.begin() + static_cast<std::ptrdiff_t>(h) + 1,
                                               hs.end());
      if (!bridge(poly, hs[h], rest, xy)) return false;
    }
    if (!ear_clip(std::move(poly), xy, out)) return false;
  }
  return true;
}

// --- cutting ---------------------------------------------------------------------------------

// A closed mesh's connected pieces (joined across manifold edges), vertices renumbered.
std::vector<TriangleMesh> components(const std::vector<Vec3>& V, const std::vector<Tri>& T) {
  std::vector<int> parent(T.size());
  for (std::size_t i = 0; i < T.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x)
      x = parent[static_cast<std::size_t>(x)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  const auto e = directed(T);
  for (const auto& [k, t] : e) {
    const int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu);
    if (a > b) continue;
    const int u = find_edge(e, b, a);
    if (u < 0 || find_edge(e, a, b) < 0) continue;
    const int ra = find(t), rb = find(u);
    if (ra != rb) parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
  }
  std::map<int, std::size_t> label;
  std::vector<TriangleMesh> out;
  std::vector<std::vector<int>> index;
  for (std::size_t t = 0; t < T.size(); ++t) {
    const int r = find(static_cast<int>(t));
    auto [it, fresh] = label.emplace(r, out.size());
    if (fresh) {
      out.emplace_back();
      index.emplace_back(V.size(), -1);
    }
    TriangleMesh& m = out[it->second];
    std::vector<int>& ix = index[it->second];
    Tri nt{};
    for (int k = 0; k < 3; ++k) {
      int& i = ix[static_cast<std::size_t>(T[t][k])];
      if (i < 0) {
        i = static_cast<int>(m.vertices_m.size());
        m.vertices_m.push_back(V[static_cast<std::size_t>(T[t][k])]);
      }
      nt[k] = i;
    }
    m.triangles.push_back(nt);
  }
  return out;
}

class CutError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The two sides of a closed mesh cut by a plane, each closed by its cap: [0] = {n'x <= d}, [1] =
// {n'x >= d}, each split into its connected parts. Throws CutError if a cap cannot be built.
std::array<std::vector<TriangleMesh>, 2> cut(const TriangleMesh& m, const Plane& pl, double eps) {
  const auto& V0 = m.vertices_m;
  std::vector<Vec3> V = V0;
  std::vector<int> sign(V0.size());
  std::vector<double> dist(V0.size());
  for (std::size_t i = 0; i < V0.size(); ++i) {
    dist[i] = pl.n.dot(V0[i]) - pl.d;
    sign[i] = dist[i] > eps ? 1 : dist[i] < -eps ? -1 : 0;
  }
  std::vector<char> on_plane(V0.size(), 0);
  for (std::size_t i = 0; i < V0.size(); ++i) on_plane[i] = sign[i] == 0;
  std::map<uint64_t, int> crossing;
  auto cross_at = [&](int a, int b) {
    const int lo = std::min(a, b), hi = std::max(a, b);
    auto [it, fresh] = crossing.emplace(key(lo, hi), 0);
    if (fresh) {
      const double dl = dist[static_cast<std::size_t>(lo)], dh = dist[static_cast<std::size_t>(hi)];
      const double t = dl / (dl - dh);
      V.push_back(V0[static_cast<std::size_t>(lo)] +
                  t * (V0[static_cast<std::size_t>(hi)] - V0[static_cast<std::size_t>(lo)]));
      on_plane.push_back(1);
      it->second = static_cast<int>(V.size()) - 1;
    }
    return it->second;
  };
  std::array<std::vector<Tri>, 2> side;
  auto emit = [&](int s, const std::vector<int>& poly) {
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      const Tri t{poly[0], poly[k], poly[k + 1]};
      if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        side[static_cast<std::size_t>(s)].push_back(t);
    }
  };
  for (const Tri& t : m.triangles) {
    const int s0 = sign[static_cast<std::size_t>(t[0])], s1 = sign[static_cast<std::size_t>(t[1])],
              s2 = sign[static_cast<std::size_t>(t[2])];
    const bool has_pos = s0 > 0 || s1 > 0 || s2 > 0, has_neg = s0 < 0 || s1 < 0 || s2 < 0;
    if (!has_pos && !has_neg) {
      // in the plane: it bounds the side its normal points away from
      const Vec3 nt =
          (V0[static_cast<std::size_t>(t[1])] - V0[static_cast<std::size_t>(t[0])])
              .cross(V0[static_cast<std::size_t>(t[2])] - V0[static_cast<std::size_t>(t[0])]);
      side[nt.dot(pl.n) > 0 ? 0 : 1].push_back(t);
      continue;
    }
    if (!has_pos) {
      side[0].push_back(t);
      continue;
    }
    if (!has_neg) {
      side[1].push_back(t);
      continue;
    }
    for (int s = 0; s < 2; ++s) {
      const int keep = s == 0 ? -1 : 1;
      std::vector<int> poly;
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        const int sa = sign[static_cast<std::size_t>(a)], sb = sign[static_cast<std::size_t>(b)];
        if (sa == keep || sa == 0) poly.push_back(a);
        if (sa * sb < 0) poly.push_back(cross_at(a, b));
      }
      emit(s, poly);
    }
  }
  // 2D frame on the plane: (u, v, n) right-handed; axis-aligned planes project exactly
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(pl.n(i)) < std::abs(pl.n(axis))) axis = i;
  const Vec3 u = Vec3::Unit(axis).cross(pl.n).normalized();
  const Vec3 v = pl.n.cross(u);
  std::vector<Vec2> xy(V.size());
  for (std::size_t i = 0; i < V.size(); ++i) xy[i] = Vec2(V[i].dot(u), V[i].dot(v));
  std::vector<Vec2> xy_flip(V.size());
  for (std::size_t i = 0; i < V.size(); ++i) xy_flip[i] = Vec2(xy[i].y(), xy[i].x());

  std::array<std::vector<TriangleMesh>, 2> out;
  for (int s = 0; s < 2; ++s) {
    std::vector<Tri>& T = side[static_cast<std::size_t>(s)];
    if (T.empty()) continue;
    // the cap's edges: the side's unmatched edges, reversed
    const auto e = directed(T);
    std::multimap<int, int> next;
    for (const auto& [k, t] : e) {
      const int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu);
      if (find_edge(e, b, a) != -1) continue;
      if (!on_plane[static_cast<std::size_t>(a)] || !on_plane[static_cast<std::size_t>(b)])
        throw CutError("an open edge off the cut plane (the part is not closed)");
      next.emplace(b, a);
    }
    std::vector<std::vector<int>> loops;
    while (!next.empty()) {
      std::vector<int> loop;
      auto it = next.begin();
      const int first = it->first;
      int at = first;
      for (;;) {
        loop.push_back(at);
        it = next.find(at);
        if (it == next.end()) throw CutError("the cut's boundary does not close into loops");
        const int to = it->second;
        next.erase(it);
        at = to;
        if (at == first) break;
      }
      loops.push_back(std::move(loop));
    }
    // side 0's cap faces +n (counter-clockwise in (u, v)); side 1's faces -n: swap the axes
    std::vector<Tri> cap;
    if (!triangulate(loops, s == 0 ? xy : xy_flip, cap))
      throw CutError("the cut's cross-section could not be triangulated");
    T.insert(T.end(), cap.begin(), cap.end());
    out[static_cast<std::size_t>(s)] = components(V, T);
  }
  return out;
}

// --- reflex edges and the choice of the cut ----------------------------------------------------

Vec3 normal(const TriangleMesh& m, const Tri& t) {
  const auto& V = m.vertices_m;
  return (V[static_cast<std::size_t>(t[1])] - V[static_cast<std::size_t>(t[0])])
      .cross(V[static_cast<std::size_t>(t[2])] - V[static_cast<std::size_t>(t[0])]);
}

// Edges where the surface folds inwards by more than tol. A sliver (height below tol) has no
// reliable plane; its neighbours decide, as in load_mesh's convexity check.
std::vector<Reflex> reflex_edges(const TriangleMesh& m, double tol) {
  const auto e = directed(m.triangles);
  const auto& V = m.vertices_m;
  std::vector<Reflex> out;
  auto height_ok = [&](const Tri& t, const Vec3& n) {
    double longest = 0.0;
    for (int k = 0; k < 3; ++k)
      longest = std::max(
          longest,
          (V[static_cast<std::size_t>(t[(k + 1) % 3])] - V[static_cast<std::size_t>(t[k])]).norm());
    return longest > 0 && n.norm() / longest > tol;
  };
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Tri& tr = m.triangles[t];
    const Vec3 n = normal(m, tr);
    if (!height_ok(tr, n)) continue;
    const Vec3 nu = n.normalized();
    for (int k = 0; k < 3; ++k) {
      const int a = tr[k], b = tr[(k + 1) % 3];
      const int u = find_edge(e, b, a);
      if (u < 0) continue;
      const Tri& ot = m.triangles[static_cast<std::size_t>(u)];
      const Vec3 no = normal(m, ot);
      if (!height_ok(ot, no)) continue;
      double h = 0.0;
      for (const int c : ot)
        h = std::max(h, nu.dot(V[static_cast<std::size_t>(c)] - V[static_cast<std::size_t>(a)]));
      // each edge once: from its lower-numbered triangle, or from a sliver's neighbour
      if (h > tol && static_cast<int>(t) < u) out.push_back({static_cast<int>(t), u, a, b, h});
    }
  }
  return out;
}

// The volume of the points' convex hull from Qhull's facets (sum of offset × area / 3), without
// building a ConvexPolytope: candidate cuts are only compared by it. Throws
// std::invalid_argument for flat points.
double hull_volume(const std::vector<Vec3>& pts) {
  const internal::RawHull h = internal::qhull_3d(pts);
  double v = 0.0;
  std::vector<std::pair<double, int>> ring;
  for (std::size_t f = 0; f < h.normals.size(); ++f) {
    const auto& ids = h.facet_vertices[f];
    if (ids.size() < 3) continue;
    const Vec3& n = h.normals[f];
    Vec3 c = Vec3::Zero();
    for (const int i : ids) c += h.vertices[static_cast<std::size_t>(i)];
    c /= static_cast<double>(ids.size());
    // the facet's vertices in angular order about its centre (Qhull gives them unordered)
    const Vec3 e1 = (h.vertices[static_cast<std::size_t>(ids[0])] - c).normalized();
    const Vec3 e2 = n.cross(e1);
    ring.clear();
    for (const int i : ids) {
      const Vec3 d = h.vertices[static_cast<std::size_t>(i)] - c;
      ring.emplace_back(std::atan2(d.dot(e2), d.dot(e1)), i);
    }
    std::sort(ring.begin(), ring.end());
    double area = 0.0;
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const Vec3& a = h.vertices[static_cast<std::size_t>(ring[k].second)];
      const Vec3& b = h.vertices[static_cast<std::size_t>(ring[(k + 1) % ring.size()].second)];
      area += 0.5 * n.dot((a - c).cross(b - c));
    }
    v += h.offsets[f] * area / 3.0;
  }
  return v;
}

struct Evaluated {
  std::vector<TriangleMesh> parts;
  double hull_sum = std::numeric_limits<double>::infinity();
};

double mesh_area(const TriangleMesh& m) {
  double a = 0.0;
  for (const Tri& t : m.triangles) a += 0.5 * normal(m, t).norm();
  return a;
}

std::optional<Evaluated> evaluate(const TriangleMesh& m, const Plane& pl, double eps,
                                  double min_volume, double min_thickness) {
  std::array<std::vector<TriangleMesh>, 2> sides;
  try {
    sides = cut(m, pl, eps);
  } catch (const CutError&) {
    return std::nullopt;
  }
  if (sides[0].empty() || sides[1].empty()) return std::nullopt;  // the plane missed the part
  Evaluated ev;
  ev.hull_sum = 0.0;
  for (auto& s : sides)
    for (auto& p : s) {
      if (!mesh_is_closed_and_oriented(p) || !(mesh_volume(p) > min_volume)) return std::nullopt;
      // nor a part thinner than min_thickness (volume over surface area is half a slab's
      // thickness): FCL refuses a sliver's hull as a Convex ("Found errors in the Convex mesh")
      if (!(mesh_volume(p) > min_thickness * mesh_area(p))) return std::nullopt;
      try {
        ev.hull_sum += hull_volume(p.vertices_m);
      } catch (const std::invalid_argument&) {
        return std::nullopt;  // a flat sliver
      }
      ev.parts.push_back(std::move(p));
    }
  return ev;
}

// The deepest reflex edge offers its planes per cut (the plane of either triangle and the two
// planes through the edge between them); the cut whose parts' hulls have the least total volume
// wins (ties: the first, so the result is deterministic). The next edges are tried only when none
// of those planes cuts cleanly (kFallbackEdges): evaluating the two deepest edges' planes every
// time doubled the work per cut and changed no result in the tests.
constexpr std::size_t kCandidateEdges = 1;
constexpr std::size_t kFallbackEdges = 16;
// Parts above this many triangles score only their kScoredEdges most folded reflex edges by
// depth (below it every edge is: every shipped and tested decomposition is below it).
constexpr std::size_t kScoreAllTriangles = 20000;
constexpr std::size_t kScoredEdges = 256;

// Orders a part's reflex edges deepest first (see the comments inside).
void deepest_first(std::vector<Reflex>& reflex, const TriangleMesh& mesh,
                   const ConvexPolytope& hull) {
  // deepest first: a reflex edge's depth below the part's hull (its midpoint's slack), O(R·F).
  // A large part (a scanned rock's: tens of thousands of reflex edges against as many hull
  // faces) has only its kScoredEdges most folded edges (their local height, the score
  // reflex_edges gives) scored that way; the cut is taken from the deepest of those.
  if (mesh.triangles.size() > kScoreAllTriangles && reflex.size() > kScoredEdges) {
    std::partial_sort(reflex.begin(), reflex.begin() + kScoredEdges, reflex.end(),
                      [](const Reflex& x, const Reflex& y) {
                        return x.score > y.score || (x.score == y.score && x.t < y.t);
                      });
    reflex.resize(kScoredEdges);
  }
  const auto& A = hull.A();
  const auto& b = hull.b();
  for (auto& r : reflex) {
    const Vec3 mid = 0.5 * (mesh.vertices_m[static_cast<std::size_t>(r.a)] +
                            mesh.vertices_m[static_cast<std::size_t>(r.b)]);
    r.score = (b - A * mid).minCoeff();
  }
  std::stable_sort(reflex.begin(), reflex.end(),
                   [](const Reflex& x, const Reflex& y) { return x.score > y.score; });
}

}  // namespace

ConvexDecomposition decompose_convex(const TriangleMesh& solid,
                                     const ConvexDecompositionOptions& options) {
  if (!mesh_is_closed_and_oriented(solid))
    throw std::invalid_argument("decompose_convex: the surface is not closed and oriented");
  ConvexDecomposition out;
  out.solid_volume_m3 = mesh_volume(solid);
  if (!(out.solid_volume_m3 > 0))
    throw std::invalid_argument("decompose_convex: the surface encloses no volume");
  const auto [lo, hi] = mesh_bounds(solid);
  const double diag = (hi - lo).norm();
  const double tol = options.reflex_tol_m > 0 ? options.reflex_tol_m : 1e-6 * diag;
  const double eps = options.plane_tol_m > 0 ? options.plane_tol_m : 1e-7 * diag;
  // a cut leaving a part smaller than this is refused: a sliver of rounding, not a piece (its
  // hull is nearly flat, and Qhull may refuse it once placed)
  const double min_volume = 1e-6 * out.solid_volume_m3;
  const double min_thickness = 1e-4 * diag;

  struct Pending {
    TriangleMesh mesh;
    std::shared_ptr<const ConvexPolytope> hull;
    double excess_m3 = 0.0;  // hull volume − part volume (most_concave_first's order)
  };
  std::deque<Pending> todo;
  const auto pending = [](TriangleMesh m) {
    auto hull = std::make_shared<const ConvexPolytope>(ConvexPolytope::from_points(m.vertices_m));
    const double excess = hull->volume() - mesh_volume(m);
    return Pending{std::move(m), std::move(hull), excess};
  };
  todo.push_back(pending(solid));
  // the next part to work on: the oldest, or (most_concave_first) the one whose hull gives away
  // the most volume (the oldest of those on a tie: deterministic)
  const auto next = [&]() {
    auto it = todo.begin();
    if (options.most_concave_first)
      for (auto j = todo.begin(); j != todo.end(); ++j)
        if (j->excess_m3 > it->excess_m3) it = j;
    Pending p = std::move(*it);
    todo.erase(it);
    return p;
  };
  auto finish = [&](Pending& p, bool convex) {
    ConvexPiece piece;
    piece.part_volume_m3 = mesh_volume(p.mesh);
    piece.hull_volume_m3 = p.hull->volume();
    piece.part = std::move(p.mesh);
    piece.hull = std::move(p.hull);
    piece.convex = convex;
    out.pieces.push_back(std::move(piece));
  };
  while (!todo.empty()) {
    options.stop.check(options.stage);
    Pending part = next();
    std::vector<Reflex> reflex = reflex_edges(part.mesh, tol);
    // convex: no reflex edge, or only folds so shallow that the hull adds at most
    // volume_rel_tol of the part (load_mesh's convexity test allows the same: a float-rounded
    // file's flat quads fold by ~1e-7 of its size, and such folds cannot be cut cleanly)
    if (reflex.empty() || part.hull->volume() - mesh_volume(part.mesh) <=
                              options.volume_rel_tol * part.hull->volume()) {
      finish(part, true);
      continue;
    }
    if (out.pieces.size() + todo.size() + 2 > options.max_pieces) {
      // no room for another cut: the part stays as its hull, and the decomposition is incomplete
      finish(part, false);
      continue;
    }
    if (options.concavity_m > 0) {
      // a pocket shallower than the threshold is not worth a piece: the part stays as its hull
      // (measured on a grid of half its spacing, so a filled pocket is at most ~1.43 × it deep;
      // after the limit's test, since a part the limit keeps as its hull need not be measured)
      const PocketDepth pd = pocket_depth(part.mesh, *part.hull, 0.5 * options.concavity_m,
                                          options.concavity_m, options.stop, options.stage);
      if (pd.depth_m <= options.concavity_m) {
        ++out.filled;
        out.filled_depth_m = std::max(out.filled_depth_m, pd.depth_m);
        finish(part, false);
        continue;
      }
    }
    deepest_first(reflex, part.mesh, *part.hull);
    // the deepest edge's planes; the next edges' only if none of those cuts cleanly (a cap that
    // cannot be triangulated, a sliver part), at most kFallbackEdges of them
    std::optional<Evaluated> best;
    for (std::size_t k = 0; k < std::min(kFallbackEdges, reflex.size()); ++k) {
      if (best && k >= kCandidateEdges) break;
      const Reflex& r = reflex[k];
      const Vec3 p = part.mesh.vertices_m[static_cast<std::size_t>(r.a)];
      const Vec3 nt =
          normal(part.mesh, part.mesh.triangles[static_cast<std::size_t>(r.t)]).normalized();
      const Vec3 nu =
          normal(part.mesh, part.mesh.triangles[static_cast<std::size_t>(r.u)]).normalized();
      for (const Vec3& n : {nt, nu, Vec3(nt - nu), Vec3(nt + nu)}) {
        if (!(n.norm() > 1e-9)) continue;
        const Vec3 nn = n.normalized();
        options.stop.check(options.stage);
        std::optional<Evaluated> ev =
            evaluate(part.mesh, {nn, nn.dot(p)}, eps, min_volume, min_thickness);
        if (ev && (!best || ev->hull_sum < best->hull_sum)) best = std::move(ev);
      }
    }
    if (!best) {
      out.stopped_because = "no plane through a reflex edge splits a part cleanly";
      finish(part, false);
      continue;
    }
    if (options.most_concave_first &&
        out.pieces.size() + todo.size() + best->parts.size() > options.max_pieces) {
      // a cut into more than two parts (the plane meets the part in several places) that would
      // pass the limit: the part stays as its hull (the approximation never passes the limit)
      finish(part, false);
      continue;
    }
    ++out.cuts;
    for (auto& p : best->parts) todo.push_back(pending(std::move(p)));
  }
  out.complete = std::all_of(out.pieces.begin(), out.pieces.end(),
                             [](const ConvexPiece& p) { return p.convex; });
  out.pieces_needed = out.pieces.size();
  for (const auto& p : out.pieces) out.pieces_volume_m3 += p.hull_volume_m3;
  return out;
}

namespace {

constexpr std::size_t kLookAheadTriangles = 20000;

// The pieces of a decomposition of body `r`, in order, appended to `out` (the hull warning, kept
// last by load_mesh, dropped: the pieces replace the hull; the other notes said once, on the
// first). `why`: why the pieces are not exact ("" when they are).
void append_pieces(std::vector<MeshPiece>& out, const MeshLoadResult& r,
                   const ConvexDecomposition& dec, const std::string& body,
                   const std::string& why) {
  std::vector<std::string> notes = r.warnings;
  if (!notes.empty()) notes.pop_back();
  for (std::size_t k = 0; k < dec.pieces.size(); ++k) {
    const ConvexPiece& p = dec.pieces[k];
    MeshPiece q;
    q.load.hull = p.hull;
    q.load.mesh = p.hull->mesh();
    q.load.source_mesh = p.part;
    q.load.source_was_convex = p.convex;
    q.load.hulled = false;
    q.load.source_volume_m3 = p.part_volume_m3;
    q.load.hull_volume_m3 = p.hull_volume_m3;
    q.load.volume_growth_fraction =
        p.convex ? 0.0 : (p.hull_volume_m3 - p.part_volume_m3) / p.part_volume_m3;
    q.load.flipped_inwards = r.flipped_inwards;
    if (k == 0) q.load.warnings = notes;
    q.piece = static_cast<int>(k) + 1;
    q.pieces = static_cast<int>(dec.pieces.size());
    q.body_label = body;
    q.body_volume_m3 = dec.solid_volume_m3;
    q.body_pieces_volume_m3 = dec.pieces_volume_m3;
    q.body_cuts = dec.cuts;
    q.approximate = !p.convex;
    q.not_decomposed_because = why;
    q.body_hull_volume_m3 = r.hull_volume_m3;
    q.body_filled = dec.filled;
    q.body_filled_depth = dec.filled_depth_m;
    out.push_back(std::move(q));
  }
}

}  // namespace

bool faces_close(const ConvexPolytope& P) { return P.faces_close(); }

std::vector<MeshPiece> load_mesh_pieces(const std::string& path, const MeshLoadOptions& options,
                                        bool decompose, std::size_t max_pieces,
                                        bool hull_if_not_exact, double concavity_m) {
  std::vector<MeshLoadResult> bodies = load_mesh_bodies(path, options);
  std::vector<MeshPiece> out;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    MeshLoadResult& r = bodies[b];
    // a closed body encloses volume and has a finite growth; an open one is hulled (or refused)
    const bool closed_solid = r.source_volume_m3 > 0 && std::isfinite(r.volume_growth_fraction);
    if (!decompose || r.source_was_convex || !closed_solid) {
      MeshPiece q;
      q.load = std::move(r);
      out.push_back(std::move(q));
      continue;
    }
    const std::string body =
        bodies.size() > 1 ? "body " + std::to_string(b + 1) + " of " + std::to_string(bodies.size())
                          : "";
    const std::string what = body.empty() ? "" : body + ": ";
    ConvexDecompositionOptions d;
    // look past the limit (to twice it) so that a refusal can say how many are needed; not for a
    // large body, whose refusal would take longer (a 100 k-face torus: 28.6 s against 20.6 s, load
    // average 8)
    d.max_pieces =
        r.source_mesh.triangles.size() <= kLookAheadTriangles ? 2 * max_pieces : max_pieces;
    d.stop = options.stop;
    d.stage = "decomposing mesh file '" + path + "'";
    // a failed exact decomposition: refused, or (hull_if_not_exact) the body is flown as the
    // pieces of an approximate one (the most concave part cut first, up to max_pieces parts), or,
    // where even that fails or gives a single piece, as its hull
    // (`done`: the approximation already made, by a large body's single pass)
    const auto not_exact = [&](const std::string& why, const std::string& advice,
                               const ConvexDecomposition* done = nullptr) {
      if (!hull_if_not_exact) throw MeshLoadError(path, what + why + advice);
      std::string because = why;  // why the body is its hull, if it ends up so
      ConvexDecompositionOptions a = d;
      a.max_pieces = max_pieces;
      a.most_concave_first = true;
      a.concavity_m = concavity_m;
      a.stage = "approximating mesh file '" + path + "' by convex pieces";
      try {
        ConvexDecomposition made;
        if (!done) made = decompose_convex(r.source_mesh, a);
        const ConvexDecomposition& dec = done ? *done : made;
        const bool usable = dec.pieces.size() >= 2 &&
                            std::all_of(dec.pieces.begin(), dec.pieces.end(),
                                        [](const ConvexPiece& p) { return faces_close(*p.hull); });
        if (usable) {
          append_pieces(out, r, dec, body, why);
          return;
        }
        // the whole body within concavity_m of its hull: not cut at all, and the hull says why
        if (dec.pieces.size() == 1 && dec.filled == 1)
          because += "; its hull lies within concavity_m of it, so it was not cut";
      } catch (const std::invalid_argument&) {
        // not decomposable at all (the exact attempt said why): the hull below
      }
      MeshPiece q;
      q.load = std::move(r);
      q.not_decomposed_because = because;
      out.push_back(std::move(q));
    };
    // A large body (a scanned rock) is cut once, most concave part first, to max_pieces: if that
    // completes it is an exact decomposition (the same parts, in another order), and if not its
    // pieces are the approximation not_exact would make again (an exact attempt first, then the
    // approximation, took 2 × ~20 s for a 100 k-face torus)
    // With hull_if_not_exact that pass also stops at concavity_m: a scan is never cut exactly
    // within the limit, and its pockets narrower than a vehicle are not worth its pieces.
    const bool large = r.source_mesh.triangles.size() > kLookAheadTriangles;
    if (large) d.most_concave_first = true;
    if (large && hull_if_not_exact) d.concavity_m = concavity_m;
    ConvexDecomposition dec;
    try {
      dec = decompose_convex(r.source_mesh, d);
    } catch (const std::invalid_argument& e) {
      not_exact(std::string("cannot be decomposed: ") + e.what(), "");
      continue;
    }
    if (!dec.complete || dec.pieces.size() > max_pieces) {
      std::string need;
      if (dec.filled > 0) {
        not_exact("not convex, and cut only where its pockets are deeper than concavity_m", "",
                  &dec);
        continue;
      }
      if (dec.complete)
        need = "needs " + std::to_string(dec.pieces.size()) + " convex pieces";
      else if (!dec.stopped_because.empty())
        need = "could not be completed (" + dec.stopped_because + ")";
      else
        need = "needs more than " + std::to_string(d.max_pieces) + " convex pieces";
      not_exact("not convex, and its exact convex decomposition " + need + "; the limit is " +
                    std::to_string(max_pieces) + " (max_pieces)",
                ": raise max_pieces, or take its convex hull (pieces: hull)",
                large ? &dec : nullptr);
      continue;
    }
    bool degenerate = false;
    for (std::size_t k = 0; k < dec.pieces.size() && !degenerate; ++k)
      if (!faces_close(*dec.pieces[k].hull)) {
        not_exact("not convex, and piece " + std::to_string(k + 1) +
                      " of its convex decomposition has a degenerate hull (too thin for the "
                      "ground truth's FCL Convex)",
                  ": take its convex hull (pieces: hull)", large ? &dec : nullptr);
        degenerate = true;
      }
    if (degenerate) continue;
    append_pieces(out, r, dec, body, "");
  }
  return out;
}

}  // namespace skein::geometry
