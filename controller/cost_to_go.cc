#include "controller/cost_to_go.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <queue>
#include <string>
#include <utility>

#include "controller/errors.h"

namespace skein::controller {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A face-line/plane intersection counts as a vertex if it violates no other face by more than
// this (metres). Looser than kCostToGoTolM because nearly parallel faces amplify the rounding of
// the intersection; a slightly wrong vertex is harmless (edges are checked exactly afterwards).
constexpr double kVertexTolM = 1e-7;
// Intersections closer than this (∞-norm, metres) are one vertex (three or more faces meeting).
constexpr double kMergeTolM = 1e-7;
// |det| of the unit normals below this: the faces are (nearly) parallel, no vertex.
constexpr double kMinDet = 1e-12;

std::string where_obstacle(size_t i, int id) {
  return "obstacles[" + std::to_string(i) + "] (id " + std::to_string(id) + ")";
}

std::string point_text(const Eigen::VectorXd& p) {
  std::string s = "(";
  for (Eigen::Index k = 0; k < p.size(); ++k) s += (k ? ", " : "") + num_text(p[k]);
  return s + ")";
}

// How deep p is inside {A p ≤ b}: min_f (b_f − a_f'p). > 0 inside, ≤ 0 outside or on the boundary.
double depth(const CostToGoObstacle& o, const Eigen::VectorXd& p) {
  return (o.b - o.A * p).minCoeff();
}

struct Vertex {
  Eigen::VectorXd x;
  std::vector<int> active;  // faces through x
};

// The vertices of {A p ≤ b}: every intersection of dims face lines/planes that satisfies all the
// faces, found once each, in the order of the first face tuple (i < j (< k)) that gives it.
std::vector<Vertex> vertices(const CostToGoObstacle& o, int dims) {
  const int F = static_cast<int>(o.A.rows());
  std::vector<Vertex> out;
  auto consider = [&](const Eigen::VectorXd& x) {
    if (((o.A * x) - o.b).maxCoeff() > kVertexTolM) return;  // cut off by another face
    for (const Vertex& v : out)
      if ((v.x - x).lpNorm<Eigen::Infinity>() <= kMergeTolM) return;
    Vertex v;
    v.x = x;
    for (int f = 0; f < F; ++f)
      if (std::abs(o.A.row(f).dot(x) - o.b[f]) <= kVertexTolM) v.active.push_back(f);
    out.push_back(std::move(v));
  };
  if (dims == 2) {
    for (int i = 0; i < F; ++i)
      for (int j = i + 1; j < F; ++j) {
        const double det = o.A(i, 0) * o.A(j, 1) - o.A(i, 1) * o.A(j, 0);
        if (std::abs(det) < kMinDet) continue;
        Eigen::VectorXd x(2);
        x << (o.b[i] * o.A(j, 1) - o.b[j] * o.A(i, 1)) / det,
            (o.A(i, 0) * o.b[j] - o.A(j, 0) * o.b[i]) / det;
        consider(x);
      }
  } else {
    for (int i = 0; i < F; ++i)
      for (int j = i + 1; j < F; ++j)
        for (int k = j + 1; k < F; ++k) {
          const Eigen::Vector3d ai = o.A.row(i).transpose(), aj = o.A.row(j).transpose(),
                                ak = o.A.row(k).transpose();
          const Eigen::Vector3d jk = aj.cross(ak), ki = ak.cross(ai), ij = ai.cross(aj);
          const double det = ai.dot(jk);
          if (std::abs(det) < kMinDet) continue;
          const Eigen::VectorXd x = (o.b[i] * jk + o.b[j] * ki + o.b[k] * ij) / det;
          consider(x);
        }
  }
  return out;
}

// True only if {A p ≤ b} is provably bounded, so that it lies in the box of its vertices. A pointed
// polyhedron is unbounded iff some edge from a vertex is a ray; so: every vertex simple (exactly
// dims active faces; a degenerate one answers "unknown" = false, which only costs the box filter)
// and every edge leaving it (along dims − 1 of its faces, away from the remaining one) hits some
// other face (a_f'd > 0 for some f).
bool is_bounded(const CostToGoObstacle& o, const std::vector<Vertex>& vs, int dims) {
  if (vs.empty()) return false;  // no vertex: a half-space, slab, strip or prism without ends
  for (const Vertex& v : vs) {
    if (static_cast<int>(v.active.size()) != dims) return false;
    for (int drop = 0; drop < dims; ++drop) {
      Eigen::VectorXd d(dims);
      const Eigen::VectorXd ai = o.A.row(v.active[drop]).transpose();
      if (dims == 2) {
        const Eigen::VectorXd aj = o.A.row(v.active[1 - drop]).transpose();
        d << aj[1], -aj[0];
      } else {
        const Eigen::Vector3d aj = o.A.row(v.active[(drop + 1) % 3]).transpose(),
                              ak = o.A.row(v.active[(drop + 2) % 3]).transpose();
        d = aj.cross(ak);
      }
      if (ai.dot(d) > 0) d = -d;  // leave face `drop` into the polytope
      if (!((o.A * d).maxCoeff() > 1e-12)) return false;
    }
  }
  return true;
}

}  // namespace

CostToGoGraph CostToGoGraph::build(int dims, const Eigen::VectorXd& target,
                                   const std::vector<CostToGoObstacle>& obstacles, double push_m) {
  const std::string fn = "CostToGoGraph::build: ";
  if (dims != 2 && dims != 3) throw_invalid(fn + "dims", dims, "must be 2 or 3");
  if (target.size() != dims)
    throw_invalid(fn + "target.size()", static_cast<double>(target.size()),
                  "must equal dims = " + std::to_string(dims));
  if (!target.allFinite()) throw_invalid(fn + "target", point_text(target), "must be finite");
  if (!std::isfinite(push_m) || push_m < 0.0)
    throw_invalid(fn + "push_m", push_m, "must be finite and >= 0");
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const CostToGoObstacle& o = obstacles[i];
    const std::string w = fn + where_obstacle(i, o.id);
    if (o.A.rows() == 0) throw_invalid(w + ".A.rows()", 0.0, "an obstacle needs at least one face");
    if (o.A.cols() != dims)
      throw_invalid(w + ".A.cols()", static_cast<double>(o.A.cols()),
                    "must equal dims = " + std::to_string(dims));
    if (o.b.size() != o.A.rows())
      throw_invalid(w + ".b.size()", static_cast<double>(o.b.size()),
                    "must equal A.rows() = " + std::to_string(o.A.rows()));
    if (!o.A.allFinite()) throw_invalid(w + ".A", "non-finite entry", "must be finite");
    if (!o.b.allFinite()) throw_invalid(w + ".b", "non-finite entry", "must be finite");
    for (Eigen::Index r = 0; r < o.A.rows(); ++r) {
      const double nr = o.A.row(r).norm();
      if (std::abs(nr - 1.0) > 1e-6)
        throw_invalid(w + ".A.row(" + std::to_string(r) + ").norm()", nr, "must be 1");
    }
    const double d = depth(o, target);
    if (d > kCostToGoTolM)
      throw_invalid(fn + "target", point_text(target),
                    "strictly inside " + where_obstacle(i, o.id) + " (by " + num_text(d) +
                        " m); project it out of the inflated obstacle first");
  }

  CostToGoGraph g;
  g.dims_ = dims;
  auto shared = std::make_shared<Shared>();
  shared->obstacles = obstacles;
  std::vector<std::vector<Vertex>> verts;
  for (const CostToGoObstacle& o : obstacles) {
    verts.push_back(vertices(o, dims));
    Faces f;
    f.count = static_cast<int>(o.A.rows());
    f.a.resize(static_cast<size_t>(f.count) * dims);
    f.b.resize(f.count);
    for (int r = 0; r < f.count; ++r) {
      for (int c = 0; c < dims; ++c) f.a[static_cast<size_t>(r) * dims + c] = o.A(r, c);
      f.b[r] = o.b[r];
    }
    if (is_bounded(o, verts.back(), dims)) {
      f.has_box = true;
      for (int c = 0; c < dims; ++c) {
        f.lo[c] = kInf;
        f.hi[c] = -kInf;
        for (const Vertex& v : verts.back()) {
          f.lo[c] = std::min(f.lo[c], v.x[c] - kVertexTolM);
          f.hi[c] = std::max(f.hi[c], v.x[c] + kVertexTolM);
        }
      }
    }
    shared->faces.push_back(std::move(f));
  }
  shared->grid = make_grid(dims, shared->faces);
  g.s_ = shared;  // (its len is filled below, through `shared`)

  // Nodes: the target, then the pushed vertices that are outside every obstacle.
  std::vector<Eigen::VectorXd> pts{target};
  for (size_t k = 0; k < obstacles.size(); ++k) {
    const CostToGoObstacle& o = obstacles[k];
    for (const Vertex& v : verts[k]) {
      Eigen::VectorXd n = Eigen::VectorXd::Zero(dims);
      for (int f : v.active) n += o.A.row(f).transpose();
      const double nn = n.norm();
      // A zero sum only for a flat (lower-dimensional) polytope: no interior to go around.
      if (!(nn > 1e-12)) continue;
      const Eigen::VectorXd p = v.x + (push_m / nn) * n;
      bool inside = false;
      for (const CostToGoObstacle& q : obstacles)
        if (depth(q, p) > kCostToGoTolM) {
          inside = true;
          break;
        }
      if (!inside) pts.push_back(p);
    }
  }

  const int V = static_cast<int>(pts.size());
  g.nodes_.resize(V);
  for (int i = 0; i < V; ++i) {
    g.nodes_[i].p = pts[i];
    g.set_clear_faces(g.nodes_[i]);
  }

  // Edges (symmetric): V²/2 clipping tests; the lengths with them.
  auto& adj = shared->adj;
  adj.assign(static_cast<size_t>(V), {});
  g.len0_.assign(static_cast<size_t>(V), kInf);
  for (int i = 0; i < V; ++i)
    for (int j = i + 1; j < V; ++j)
      if (g.visible_unchecked(pts[i].data(), pts[j].data())) {
        const double l = (pts[i] - pts[j]).norm();
        if (i == 0) {
          g.len0_[static_cast<size_t>(j)] = l;
        } else {
          // (each list comes out ascending: j's entries from the rows i < j first, then its own)
          adj[static_cast<size_t>(i)].emplace_back(j, l);
          adj[static_cast<size_t>(j)].emplace_back(i, l);
        }
      }
  g.shortest_paths();
  return g;
}

CostToGoGraph CostToGoGraph::with_target(const Eigen::VectorXd& target) const {
  const std::string fn = "CostToGoGraph::with_target: ";
  check_point(target, "target");
  const std::vector<CostToGoObstacle>& obstacles = this->obstacles();
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const double d = depth(obstacles[i], target);
    if (d > kCostToGoTolM)
      throw_invalid(fn + "target", point_text(target),
                    "strictly inside " + where_obstacle(i, obstacles[i].id) + " (by " +
                        num_text(d) + " m); project it out of the inflated obstacle first");
  }
  CostToGoGraph g = *this;
  const int V = static_cast<int>(g.nodes_.size());
  g.nodes_[0].p = target;
  g.set_clear_faces(g.nodes_[0]);
  for (int j = 1; j < V; ++j) {
    const Eigen::VectorXd& q = g.nodes_[j].p;
    g.len0_[static_cast<size_t>(j)] =
        g.visible_unchecked(target.data(), q.data()) ? (target - q).norm() : kInf;
  }
  g.shortest_paths();
  return g;
}

const std::vector<CostToGoObstacle>& CostToGoGraph::obstacles() const {
  static const std::vector<CostToGoObstacle> kNone;
  return s_ ? s_->obstacles : kNone;
}

void CostToGoGraph::set_clear_faces(CostToGoNode& node) const {
  const std::vector<CostToGoObstacle>& obs = obstacles();
  std::vector<std::vector<int>> lists(obs.size());
  for (size_t k = 0; k < obs.size(); ++k) {
    const CostToGoObstacle& o = obs[k];
    for (Eigen::Index f = 0; f < o.A.rows(); ++f)
      if (o.A.row(f).dot(node.p) >= o.b[f] - kCostToGoTolM) lists[k].push_back(static_cast<int>(f));
  }
  node.clear_faces = FaceLists(std::move(lists));
}

// Dijkstra from the target over the edge lists (a binary heap, O(E log V): a city's visibility
// graph is far from complete): settle the unsettled node of least distance, lowest index on ties
// (the heap's order is (distance, index)), and relax with a strict < so the first settled
// predecessor keeps a tie. Deterministic by construction; the same settling order, hence the
// same doubles, as the dense O(V²) scan it replaced.
void CostToGoGraph::shortest_paths() {
  const int V = static_cast<int>(nodes_.size());
  for (CostToGoNode& n : nodes_) {
    n.dist_m = kInf;
    n.next = -1;
  }
  if (V == 0) return;
  std::vector<char> settled(static_cast<size_t>(V), 0);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  nodes_[0].dist_m = 0.0;
  heap.emplace(0.0, 0);
  auto relax = [&](int u, int j, double l) {
    if (settled[static_cast<size_t>(j)] || l == kInf) return;
    const double d = nodes_[static_cast<size_t>(u)].dist_m + l;
    if (d < nodes_[static_cast<size_t>(j)].dist_m) {
      nodes_[static_cast<size_t>(j)].dist_m = d;
      nodes_[static_cast<size_t>(j)].next = u;
      heap.emplace(d, j);
    }
  };
  while (!heap.empty()) {
    const auto [du, u] = heap.top();
    heap.pop();
    if (settled[static_cast<size_t>(u)] || du != nodes_[static_cast<size_t>(u)].dist_m) continue;
    settled[static_cast<size_t>(u)] = 1;
    if (u == 0) {
      for (int j = 1; j < V; ++j) relax(0, j, len0_[static_cast<size_t>(j)]);
    } else {
      // (the edge back to node 0 never relaxes: node 0 is settled first)
      for (const auto& [j, l] : s_->adj[static_cast<size_t>(u)]) relax(u, j, l);
    }
  }
}

void CostToGoGraph::check_point(const Eigen::VectorXd& p, const char* name) const {
  if (p.size() != dims_)
    throw_invalid(std::string("CostToGoGraph: ") + name + ".size()", static_cast<double>(p.size()),
                  "must equal dims = " + std::to_string(dims_));
  if (!p.allFinite())
    throw_invalid(std::string("CostToGoGraph: ") + name, point_text(p), "must be finite");
}

// Cyrus–Beck: the open segment x(t) = a + t (b − a), t ∈ (0, 1), meets the open polytope eroded by
// kCostToGoTolM, {x : a_f'x < b_f − tol ∀f}, iff the intersection of the open t-intervals of all
// faces is non-empty. Exits at the first face that empties it (far obstacles: the first face that
// has both ends outside).
bool CostToGoGraph::enters(const Faces& F, const double* a, const double* d, const double* slo,
                           const double* shi) const {
  const int D = dims_;
  if (F.has_box) {
    bool apart = false;
    for (int c = 0; c < D; ++c) apart = apart || shi[c] < F.lo[c] || slo[c] > F.hi[c];
    if (apart) return false;
  }
  double lo = 0.0, hi = 1.0;
  for (int f = 0; f < F.count; ++f) {
    const double* n = &F.a[static_cast<size_t>(f) * D];
    double na = 0.0, nd = 0.0;
    for (int c = 0; c < D; ++c) {
      na += n[c] * a[c];
      nd += n[c] * d[c];
    }
    const double num = F.b[f] - kCostToGoTolM - na;  // need t·nd < num
    if (nd == 0.0) {
      if (num <= 0.0) return false;
      continue;
    }
    const double t = num / nd;
    if (nd > 0.0) {
      if (t < hi) hi = t;
    } else if (t > lo) {
      lo = t;
    }
    if (lo >= hi) return false;
  }
  return true;
}

CostToGoGraph::Grid CostToGoGraph::make_grid(int dims, const std::vector<Faces>& faces) {
  // a grid pays only for a field of obstacles; below that the plain loop is as fast
  constexpr size_t kMinObstacles = 16;
  constexpr int kMaxCellsPerAxis = 256;
  Grid G;
  const int D = dims;
  double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
  size_t bounded = 0;
  for (size_t k = 0; k < faces.size(); ++k) {
    const Faces& F = faces[k];
    if (!F.has_box) {
      G.unbounded.push_back(static_cast<int>(k));
      continue;
    }
    ++bounded;
    for (int c = 0; c < D; ++c) {
      lo[c] = std::min(lo[c], F.lo[c]);
      hi[c] = std::max(hi[c], F.hi[c]);
    }
  }
  if (bounded < kMinObstacles) return G;
  // cubic cells, about two per obstacle over the field's box (an axis of no extent: one cell)
  double volume = 1.0;
  int spread = 0;
  for (int c = 0; c < D; ++c)
    if (hi[c] - lo[c] > 0.0) {
      volume *= hi[c] - lo[c];
      ++spread;
    }
  if (spread == 0) return G;
  const double side = std::pow(volume / (2.0 * static_cast<double>(bounded)), 1.0 / spread);
  size_t cells = 1;
  for (int c = 0; c < D; ++c) {
    const double ext = hi[c] - lo[c];
    G.n[c] =
        ext > 0.0 ? std::clamp(static_cast<int>(std::ceil(ext / side)), 1, kMaxCellsPerAxis) : 1;
    G.origin[c] = lo[c];
    G.cell[c] = ext > 0.0 ? ext / G.n[c] : 1.0;
    cells *= static_cast<size_t>(G.n[c]);
  }
  // each obstacle in every cell its box, grown by a millionth of a cell, overlaps (a box that
  // ends on a cell boundary is listed on both sides of it)
  auto range = [&](const Faces& F, int c, int* first, int* last) {
    const double g = 1e-6 * G.cell[c];
    *first = std::clamp(static_cast<int>(std::floor((F.lo[c] - g - G.origin[c]) / G.cell[c])), 0,
                        G.n[c] - 1);
    *last = std::clamp(static_cast<int>(std::floor((F.hi[c] + g - G.origin[c]) / G.cell[c])), 0,
                       G.n[c] - 1);
  };
  std::vector<int> count(cells, 0);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      G.start.assign(cells + 1, 0);
      for (size_t c = 0; c < cells; ++c) G.start[c + 1] = G.start[c] + count[c];
      G.items.assign(static_cast<size_t>(G.start[cells]), -1);
      std::fill(count.begin(), count.end(), 0);
    }
    for (size_t k = 0; k < faces.size(); ++k) {
      const Faces& F = faces[k];
      if (!F.has_box) continue;
      int f[3] = {0, 0, 0}, l[3] = {0, 0, 0};
      for (int c = 0; c < D; ++c) range(F, c, &f[c], &l[c]);
      for (int z = f[2]; z <= l[2]; ++z)
        for (int y = f[1]; y <= l[1]; ++y)
          for (int x = f[0]; x <= l[0]; ++x) {
            const size_t cell = (static_cast<size_t>(z) * G.n[1] + y) * G.n[0] + x;
            if (pass == 1)
              G.items[static_cast<size_t>(G.start[cell]) + static_cast<size_t>(count[cell])] =
                  static_cast<int>(k);
            ++count[cell];
          }
    }
  }
  G.on = true;
  return G;
}

bool CostToGoGraph::visible_unchecked(const double* a, const double* b) const {
  const int D = dims_;
  double d[3] = {0, 0, 0};
  for (int c = 0; c < D; ++c) d[c] = b[c] - a[c];
  double slo[3] = {0, 0, 0}, shi[3] = {0, 0, 0};
  for (int c = 0; c < D; ++c) {
    slo[c] = std::min(a[c], b[c]);
    shi[c] = std::max(a[c], b[c]);
  }
  if (!s_) return true;  // a default graph: no obstacles
  const std::vector<Faces>& faces = s_->faces;
  const Grid& G = s_->grid;
  if (!G.on) {
    for (const Faces& F : faces)
      if (enters(F, a, d, slo, shi)) return false;
    return true;
  }
  for (int k : G.unbounded)
    if (enters(faces[static_cast<size_t>(k)], a, d, slo, shi)) return false;
  // the part of the segment inside the grid's box (Liang–Barsky), then the cells it crosses
  // (Amanatides & Woo 1987), from a towards b
  double t0 = 0.0, t1 = 1.0;
  for (int c = 0; c < D; ++c) {
    const double lo = G.origin[c], hi = G.origin[c] + G.cell[c] * G.n[c];
    if (d[c] == 0.0) {
      if (a[c] < lo || a[c] > hi) return true;  // beside the grid: no bounded obstacle
      continue;
    }
    double ta = (lo - a[c]) / d[c], tb = (hi - a[c]) / d[c];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return true;
  int cell[3] = {0, 0, 0}, step[3] = {0, 0, 0};
  double tnext[3] = {kInf, kInf, kInf}, tdelta[3] = {kInf, kInf, kInf};
  for (int c = 0; c < D; ++c) {
    const double x = a[c] + t0 * d[c];
    cell[c] =
        std::clamp(static_cast<int>(std::floor((x - G.origin[c]) / G.cell[c])), 0, G.n[c] - 1);
    if (d[c] > 0.0) {
      step[c] = 1;
      tnext[c] = (G.origin[c] + (cell[c] + 1) * G.cell[c] - a[c]) / d[c];
      tdelta[c] = G.cell[c] / d[c];
    } else if (d[c] < 0.0) {
      step[c] = -1;
      tnext[c] = (G.origin[c] + cell[c] * G.cell[c] - a[c]) / d[c];
      tdelta[c] = -G.cell[c] / d[c];
    }
  }
  for (;;) {
    const size_t id = (static_cast<size_t>(cell[2]) * G.n[1] + cell[1]) * G.n[0] + cell[0];
    for (int s = G.start[id]; s < G.start[id + 1]; ++s)
      if (enters(faces[static_cast<size_t>(G.items[static_cast<size_t>(s)])], a, d, slo, shi))
        return false;
    int c = 0;
    for (int e = 1; e < D; ++e)
      if (tnext[e] < tnext[c]) c = e;
    if (tnext[c] > t1) return true;
    cell[c] += step[c];
    if (cell[c] < 0 || cell[c] >= G.n[c]) return true;
    tnext[c] += tdelta[c];
  }
}

bool CostToGoGraph::visible(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  check_point(a, "a");
  check_point(b, "b");
  return visible_unchecked(a.data(), b.data());
}

std::vector<int> CostToGoGraph::best_visible(const Eigen::VectorXd& p, int count) const {
  check_point(p, "p");
  if (count < 0) throw_invalid("CostToGoGraph::best_visible: count", count, "must be >= 0");
  std::vector<std::pair<double, int>> cand;
  for (int i = 0; i < static_cast<int>(nodes_.size()); ++i) {
    const CostToGoNode& n = nodes_[i];
    if (n.dist_m == kInf || !visible_unchecked(p.data(), n.p.data())) continue;
    cand.emplace_back((p - n.p).norm() + n.dist_m, i);
  }
  std::sort(cand.begin(), cand.end());  // (cost, index): ties by index
  std::vector<int> out;
  for (size_t k = 0; k < cand.size() && static_cast<int>(k) < count; ++k)
    out.push_back(cand[k].second);
  return out;
}

int CostToGoGraph::carrot(const Eigen::VectorXd& p) const {
  const std::vector<int> best = best_visible(p, 1);
  return best.empty() ? -1 : best[0];
}

double CostToGoGraph::cost_to_go(const Eigen::VectorXd& p) const {
  const int c = carrot(p);
  return c < 0 ? kInf : (p - nodes_[c].p).norm() + nodes_[c].dist_m;
}

}  // namespace skein::controller
