// FCL ground truth: broadphase over swept AABBs, FCL signed distance for the candidates, and a
// swept certificate with bisection so that nothing is missed between physics steps.
// Why one file of ~620 lines: the broadphase, the narrowphase and the certificate share one
// per-pair state (episodes, minima, subdivision) that the step function updates together; the
// FCL workarounds below are about all three.
//
// FCL 0.7 pitfalls handled here (../shared/design/dependencies.md): libccd solver with
// distance_tolerance = 1e-10 (at the default 1e-6 Convex distances are wrong in ~2% of poses);
// signed distance, because unsigned distance returns -1 on overlap; never GST_INDEP (wrong
// penetration depths); fcl::Convex built with throw_if_invalid = true; FCL exceptions caught,
// because nothing may throw inside step().
#include "geometry/ground_truth.h"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace skein::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::shared_ptr<fcl::Convexd> make_convex(const ConvexPolytope& P) {
  auto verts = std::make_shared<std::vector<fcl::Vector3d>>();
  for (const auto& v : P.vertices()) verts->push_back(v);
  auto faces = std::make_shared<std::vector<int>>();
  for (const auto& f : P.face_vertices()) {
    faces->push_back(static_cast<int>(f.size()));
    for (int i : f) faces->push_back(i);
  }
  return std::make_shared<fcl::Convexd>(verts, P.num_faces(), faces, /*throw_if_invalid=*/true);
}

fcl::DistanceRequestd distance_request() {
  return fcl::DistanceRequestd(/*enable_nearest_points=*/false, /*enable_signed_distance=*/true,
                               /*rel_err=*/0.0, /*abs_err=*/0.0,
                               /*distance_tolerance=*/1e-10, fcl::GST_LIBCCD);
}

// FCL signed distance; NaN if FCL failed (it throws on some degenerate configurations).
double fcl_distance(const fcl::CollisionGeometryd* g1, const fcl::Transform3d& tf1,
                    const fcl::CollisionGeometryd* g2, const fcl::Transform3d& tf2) {
  try {
    fcl::DistanceResultd res;
    fcl::distance(g1, tf1, g2, tf2, distance_request(), res);
    return res.min_distance;
  } catch (const std::exception&) {
    return std::numeric_limits<double>::quiet_NaN();
  }
}

// One shape of a pair, as the narrowphase sees it. A sphere is handed to FCL as its centre point
// (an FCL sphere of radius 0) and the radius is subtracted afterwards: FCL's GJK on a curved
// sphere stops up to ~1.3e-6 m short of the true distance even at distance_tolerance 1e-10,
// while the point query is exact to rounding (measured, docs/geometry.md).
struct Body {
  bool is_sphere = true;
  double radius_m = 0.0;
  const ConvexPolytope* poly = nullptr;           // local frame (nullptr for a sphere)
  std::shared_ptr<fcl::CollisionGeometryd> geom;  // FCL point or Convex
  std::vector<Eigen::Vector3d> edge_dirs;  // unique edge directions (local), for the SAT depth
};

std::vector<Eigen::Vector3d> edge_directions(const ConvexPolytope& P) {
  std::vector<Eigen::Vector3d> dirs;
  for (const auto& f : P.face_vertices()) {
    for (std::size_t k = 0; k < f.size(); ++k) {
      const int a = f[k], b = f[(k + 1) % f.size()];
      if (a > b)
        continue;  // each edge once (it appears as (a,b) in one face and (b,a) in the other)
      const Eigen::Vector3d d = (P.vertices()[b] - P.vertices()[a]).normalized();
      bool dup = false;
      for (const auto& e : dirs) dup = dup || std::abs(e.dot(d)) > 1.0 - 1e-12;
      if (!dup) dirs.push_back(d);
    }
  }
  return dirs;
}

// Exact translational penetration depth of two overlapping convex polytopes: the distance from
// the origin to the boundary of the Minkowski difference A - B, i.e. the smallest support
// h_A(u) + h_B(-u) over its facet normals, which are among the face normals of A, of -B and the
// cross products of edge directions. Used instead of FCL's EPA: Debian's FCL aborts in EPA
// (an assert in ComputeVisiblePatch) on touching configurations, and libccd's MPR depth is off
// by decimetres (measured).
double sat_depth(const Body& a, const fcl::Transform3d& Ta, const Body& b,
                 const fcl::Transform3d& Tb) {
  std::vector<Eigen::Vector3d> va, vb;
  for (const auto& v : a.poly->vertices()) va.push_back(Ta * v);
  for (const auto& v : b.poly->vertices()) vb.push_back(Tb * v);
  auto h = [](const std::vector<Eigen::Vector3d>& vs, const Eigen::Vector3d& u) {
    double m = -kInf;
    for (const auto& v : vs) m = std::max(m, u.dot(v));
    return m;
  };
  double depth = kInf;
  auto consider = [&](const Eigen::Vector3d& u) { depth = std::min(depth, h(va, u) + h(vb, -u)); };
  for (Eigen::Index f = 0; f < a.poly->A().rows(); ++f)
    consider(Ta.linear() * a.poly->A().row(f).transpose());
  for (Eigen::Index f = 0; f < b.poly->A().rows(); ++f)
    consider(-(Tb.linear() * b.poly->A().row(f).transpose()));
  for (const auto& ea : a.edge_dirs) {
    const Eigen::Vector3d wa = Ta.linear() * ea;
    for (const auto& eb : b.edge_dirs) {
      Eigen::Vector3d c = wa.cross(Tb.linear() * eb);
      const double n = c.norm();
      if (n < 1e-9) continue;
      c /= n;
      consider(c);
      consider(-c);
    }
  }
  return std::max(0.0, depth);
}

// Signed clearance between two bodies at their poses: FCL distance when apart; when FCL reports
// an overlap (-1) the exact depth (sphere: from the half-spaces; polytopes: sat_depth).
double body_clearance(const Body& a, const fcl::Transform3d& Ta, const Body& b,
                      const fcl::Transform3d& Tb) {
  if (a.is_sphere && b.is_sphere) {
    return (Ta.translation() - Tb.translation()).norm() - a.radius_m - b.radius_m;
  }
  if (!a.is_sphere && b.is_sphere) return body_clearance(b, Tb, a, Ta);
  fcl::Transform3d Tpa = Ta;
  if (a.is_sphere) Tpa.linear().setIdentity();
  const double d = fcl_distance(a.geom.get(), Tpa, b.geom.get(), Tb);
  if (std::isnan(d)) return d;
  if (d > 0.0) return d - a.radius_m;
  if (a.is_sphere) {
    // centre inside (or on) polytope b: exactly max_f (a_f' c - b_f) <= 0 in b's frame
    const Eigen::Vector3d c = Tb.inverse() * Ta.translation();
    return (b.poly->A() * c - b.poly->b()).maxCoeff() - a.radius_m;
  }
  return -sat_depth(a, Ta, b, Tb);
}

Body make_sphere_body(double r) {
  Body b;
  b.is_sphere = true;
  b.radius_m = r;
  b.geom = std::make_shared<fcl::Sphered>(0.0);
  return b;
}

Body make_poly_body(const ConvexPolytope* P) {
  Body b;
  b.is_sphere = false;
  b.poly = P;
  b.geom = make_convex(*P);
  b.edge_dirs = edge_directions(*P);
  return b;
}

// A broadphase proxy whose world AABB is set directly (the swept box of the step, grown by half
// the cutoff), instead of being computed from a shape.
class Proxy : public fcl::CollisionObjectd {
 public:
  Proxy(std::shared_ptr<fcl::CollisionGeometryd> g, int index, bool is_vehicle)
      : fcl::CollisionObjectd(std::move(g)), index_(index), is_vehicle_(is_vehicle) {}
  void set_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    aabb.min_ = lo;
    aabb.max_ = hi;
  }
  int index() const { return index_; }
  bool is_vehicle() const { return is_vehicle_; }

 private:
  int index_;
  bool is_vehicle_;
};

struct PairState {
  double last_c = kInf;         // clearance at the last evaluation
  int64_t last_eval_call = -1;  // call counter of that evaluation
  bool in_contact = false;      // last evaluation (or a sample in its step) was negative
  int open_event = -1;          // index into events_ of the episode in progress
  double min_c = kInf;
  int64_t min_step = -1;
  double min_time_s = 0.0;
  double min_bound = kInf;
  bool touched = false;
};

struct CandidateCollector {
  std::vector<int>* pairs;
  int num_obstacles;
  int num_vehicles;
  bool vehicle_vehicle;
};

}  // namespace

struct GroundTruth::Impl {
  std::vector<ConvexPolytope> obstacles;
  std::vector<VehicleShape> vehicles;
  GroundTruthOptions options;
  int nv = 0, no = 0;

  std::vector<Body> obstacle_bodies;  // point into `obstacles` / `vehicles` (stable: never resized)
  std::vector<Body> vehicle_bodies;
  std::vector<double> vehicle_rho;  // bounding radius about the body origin
  std::shared_ptr<fcl::CollisionGeometryd> proxy_geom;
  std::vector<std::unique_ptr<Proxy>> vehicle_proxies, obstacle_proxies;
  fcl::DynamicAABBTreeCollisionManagerd vehicle_tree, obstacle_tree;

  std::vector<PairState> pairs;  // vo pairs: v * no + o; vv pairs: nv * no + v * nv + w (v < w)
  std::vector<bool> retired;     // retire_vehicle()
  std::vector<CollisionEvent> events;

  bool have_prev = false;
  int64_t call = 0;
  int64_t prev_step = 0;
  double prev_time_s = 0.0;
  std::vector<Eigen::Vector3d> prev_p, cur_p;
  std::vector<Eigen::Quaterniond> prev_q, cur_q;
  std::vector<int> candidates;

  int pair_index(const PairId& id) const {
    return id.kind == PairKind::vehicle_obstacle ? id.vehicle * no + id.other
                                                 : nv * no + id.vehicle * nv + id.other;
  }
  PairId pair_id(int k) const {
    if (k < nv * no) return {PairKind::vehicle_obstacle, k / no, k % no};
    k -= nv * no;
    return {PairKind::vehicle_vehicle, k / nv, k % nv};
  }

  fcl::Transform3d tf(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) const {
    fcl::Transform3d t = fcl::Transform3d::Identity();
    t.linear() = q.toRotationMatrix();
    t.translation() = p;
    return t;
  }

  // signed clearance of pair k at interpolation s in [0, 1] between prev and cur poses
  double clearance_at(int k, double s) const {
    const PairId id = pair_id(k);
    auto pose = [&](int v) {
      const Eigen::Vector3d p = (s >= 1.0 || !have_prev)
                                    ? cur_p[v]
                                    : Eigen::Vector3d(prev_p[v] + s * (cur_p[v] - prev_p[v]));
      const Eigen::Quaterniond q =
          (s >= 1.0 || !have_prev) ? cur_q[v] : prev_q[v].slerp(s, cur_q[v]);
      return tf(p, q);
    };
    if (id.kind == PairKind::vehicle_obstacle) {
      return body_clearance(vehicle_bodies[id.vehicle], pose(id.vehicle), obstacle_bodies[id.other],
                            fcl::Transform3d::Identity());
    }
    return body_clearance(vehicle_bodies[id.vehicle], pose(id.vehicle), vehicle_bodies[id.other],
                          pose(id.other));
  }

  // relative path length bound over the whole step (Lipschitz constant 1 in relative position,
  // rho * angle per rotating body)
  double path_length(int k, double dt) const {
    const PairId id = pair_id(k);
    auto rot = [&](int v) { return vehicle_rho[v] * prev_q[v].angularDistance(cur_q[v]); };
    auto speed_path = [&](int v) {
      return options.max_speed_mps.empty() ? 0.0 : options.max_speed_mps[v] * dt;
    };
    if (id.kind == PairKind::vehicle_obstacle) {
      const double lin =
          std::max((cur_p[id.vehicle] - prev_p[id.vehicle]).norm(), speed_path(id.vehicle));
      return lin + rot(id.vehicle);
    }
    const Eigen::Vector3d rel =
        (cur_p[id.vehicle] - prev_p[id.vehicle]) - (cur_p[id.other] - prev_p[id.other]);
    const double lin = std::max(rel.norm(), speed_path(id.vehicle) + speed_path(id.other));
    return lin + rot(id.vehicle) + rot(id.other);
  }

  // Bisection of [s0, s1] with end clearances c0, c1 >= 0 and path length D over it. Returns the
  // certified lower bound; sets *hit_s / *hit_c at the first (leftmost) negative sample found.
  double certify(int k, double s0, double s1, double c0, double c1, double D, int depth,
                 int* queries, double* hit_s, double* hit_c, bool* gave_up, double* min_c,
                 double* min_s) const {
    const double bound = 0.5 * (c0 + c1 - D);
    if (bound >= 0.0) return bound;
    if (depth >= options.max_subdivision_depth) {
      *gave_up = true;
      return bound;
    }
    const double sm = 0.5 * (s0 + s1);
    const double cm = clearance_at(k, sm);
    ++*queries;
    if (cm < *min_c) {
      *min_c = cm;
      *min_s = sm;
    }
    if (!(cm >= 0.0)) {  // negative (or FCL failed: treat as not certified, stop here)
      if (std::isnan(cm)) {
        *gave_up = true;
        return bound;
      }
      *hit_s = sm;
      *hit_c = cm;
      return cm;
    }
    const double left = certify(k, s0, sm, c0, cm, 0.5 * D, depth + 1, queries, hit_s, hit_c,
                                gave_up, min_c, min_s);
    if (*hit_s >= 0.0) return left;
    const double right = certify(k, sm, s1, cm, c1, 0.5 * D, depth + 1, queries, hit_s, hit_c,
                                 gave_up, min_c, min_s);
    return std::min(left, right);
  }

  void vehicle_box(int v, const Eigen::Vector3d& p, Eigen::Vector3d* lo,
                   Eigen::Vector3d* hi) const {
    const double r = vehicle_rho[v];
    *lo = p.array() - r;
    *hi = p.array() + r;
  }
};

GroundTruth::GroundTruth(std::vector<ConvexPolytope> obstacles_W,
                         std::vector<VehicleShape> vehicles, GroundTruthOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (vehicles.empty()) throw std::invalid_argument("GroundTruth: vehicles is empty");
  if (!(options.clearance_cutoff_m >= 0.0) || !std::isfinite(options.clearance_cutoff_m)) {
    throw std::invalid_argument(
        "GroundTruth: options.clearance_cutoff_m must be finite and >= 0, got " +
        std::to_string(options.clearance_cutoff_m));
  }
  if (options.max_subdivision_depth < 0 || options.max_subdivision_depth > 30) {
    throw std::invalid_argument(
        "GroundTruth: options.max_subdivision_depth must be in [0, 30], got " +
        std::to_string(options.max_subdivision_depth));
  }
  if (!options.max_speed_mps.empty() && options.max_speed_mps.size() != vehicles.size()) {
    throw std::invalid_argument("GroundTruth: options.max_speed_mps has " +
                                std::to_string(options.max_speed_mps.size()) + " entries for " +
                                std::to_string(vehicles.size()) + " vehicles");
  }
  for (std::size_t i = 0; i < options.max_speed_mps.size(); ++i) {
    if (!(options.max_speed_mps[i] >= 0) || !std::isfinite(options.max_speed_mps[i])) {
      throw std::invalid_argument("GroundTruth: options.max_speed_mps[" + std::to_string(i) +
                                  "] must be finite and >= 0, got " +
                                  std::to_string(options.max_speed_mps[i]));
    }
  }
  m.obstacles = std::move(obstacles_W);
  m.vehicles = std::move(vehicles);
  m.options = std::move(options);
  m.nv = static_cast<int>(m.vehicles.size());
  m.no = static_cast<int>(m.obstacles.size());

  m.proxy_geom = std::make_shared<fcl::Sphered>(1.0);
  const double half_cut = 0.5 * m.options.clearance_cutoff_m;
  for (int o = 0; o < m.no; ++o) {
    m.obstacle_bodies.push_back(make_poly_body(&m.obstacles[o]));
    auto proxy = std::make_unique<Proxy>(m.proxy_geom, o, false);
    const Eigen::AlignedBox3d b = m.obstacles[o].bounding_box();
    proxy->set_box(b.min().array() - half_cut, b.max().array() + half_cut);
    m.obstacle_tree.registerObject(proxy.get());
    m.obstacle_proxies.push_back(std::move(proxy));
  }
  m.obstacle_tree.setup();
  for (int v = 0; v < m.nv; ++v) {
    const VehicleShape& s = m.vehicles[v];
    if (s.body) {
      m.vehicle_bodies.push_back(make_poly_body(&*s.body));
      m.vehicle_rho.push_back(s.body->max_radius());
    } else {
      if (!(s.radius_m > 0) || !std::isfinite(s.radius_m)) {
        throw std::invalid_argument("GroundTruth: vehicles[" + std::to_string(v) +
                                    "].radius_m must be > 0, got " + std::to_string(s.radius_m));
      }
      m.vehicle_bodies.push_back(make_sphere_body(s.radius_m));
      m.vehicle_rho.push_back(s.radius_m);
    }
    auto proxy = std::make_unique<Proxy>(m.proxy_geom, v, true);
    proxy->set_box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    m.vehicle_tree.registerObject(proxy.get());
    m.vehicle_proxies.push_back(std::move(proxy));
  }
  m.vehicle_tree.setup();
  m.pairs.resize(static_cast<std::size_t>(m.nv) * m.no + static_cast<std::size_t>(m.nv) * m.nv);
  m.retired.assign(m.nv, false);
  m.prev_p.assign(m.nv, Eigen::Vector3d::Zero());
  m.cur_p = m.prev_p;
  m.prev_q.assign(m.nv, Eigen::Quaterniond::Identity());
  m.cur_q = m.prev_q;
}

GroundTruth::~GroundTruth() = default;
GroundTruth::GroundTruth(GroundTruth&&) noexcept = default;
GroundTruth& GroundTruth::operator=(GroundTruth&&) noexcept = default;

StepReport GroundTruth::step(int64_t physics_step, double time_s, const VehiclePoses& poses,
                             double physics_step_s) {
  Impl& m = *impl_;
  StepReport rep;
  rep.min_clearance_m = kInf;

  // validate (no throwing inside the loop: a status)
  bool ok = poses.positions_W_m.size() == static_cast<std::size_t>(m.nv) &&
            (poses.orientations_W.empty() ||
             poses.orientations_W.size() == static_cast<std::size_t>(m.nv)) &&
            std::isfinite(time_s) && std::isfinite(physics_step_s) && physics_step_s > 0;
  if (ok) {
    for (int v = 0; v < m.nv && ok; ++v) {
      ok = poses.positions_W_m[v].allFinite() &&
           (poses.orientations_W.empty() || poses.orientations_W[v].allFinite());
    }
  }
  if (!ok) {
    rep.status = StepStatus::bad_input;
    return rep;
  }

  m.prev_p.swap(m.cur_p);
  m.prev_q.swap(m.cur_q);
  for (int v = 0; v < m.nv; ++v) {
    m.cur_p[v] = poses.positions_W_m[v];
    m.cur_q[v] = poses.orientations_W.empty()
                     ? Eigen::Quaterniond::Identity()
                     : Eigen::Quaterniond(poses.orientations_W[v]).normalized();
  }
  if (!m.have_prev) {
    m.prev_p = m.cur_p;
    m.prev_q = m.cur_q;
  }

  // 1. broadphase over swept boxes grown by half the cutoff each
  const double half_cut = 0.5 * m.options.clearance_cutoff_m;
  for (int v = 0; v < m.nv; ++v) {
    Eigen::Vector3d lo0, hi0, lo1, hi1;
    m.vehicle_box(v, m.prev_p[v], &lo0, &hi0);
    m.vehicle_box(v, m.cur_p[v], &lo1, &hi1);
    // a path longer than the straight line (speed bound) can bulge out by half the excess
    double bulge = 0.0;
    if (!m.options.max_speed_mps.empty() && m.have_prev) {
      bulge = 0.5 * std::max(0.0, m.options.max_speed_mps[v] * physics_step_s -
                                      (m.cur_p[v] - m.prev_p[v]).norm());
    }
    const Eigen::Vector3d lo = lo0.cwiseMin(lo1).array() - half_cut - bulge;
    const Eigen::Vector3d hi = hi0.cwiseMax(hi1).array() + half_cut + bulge;
    m.vehicle_proxies[v]->set_box(lo, hi);
  }
  m.vehicle_tree.update();

  m.candidates.clear();
  CandidateCollector col{&m.candidates, m.no, m.nv, m.options.check_vehicle_vehicle};
  auto vo_cb = [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
    auto* c = static_cast<CandidateCollector*>(data);
    auto* pa = static_cast<Proxy*>(a);
    auto* pb = static_cast<Proxy*>(b);
    if (!pa->is_vehicle()) std::swap(pa, pb);
    const int v = pa->index();
    const int o = pb->index();
    c->pairs->push_back(v * c->num_obstacles + o);
    return false;
  };
  auto vv_cb = [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
    auto* c = static_cast<CandidateCollector*>(data);
    int v = static_cast<Proxy*>(a)->index();
    int w = static_cast<Proxy*>(b)->index();
    if (v > w) std::swap(v, w);
    c->pairs->push_back(c->num_vehicles * c->num_obstacles + v * c->num_vehicles + w);
    return false;
  };
  if (m.no > 0) m.vehicle_tree.collide(&m.obstacle_tree, &col, vo_cb);
  if (m.options.check_vehicle_vehicle && m.nv > 1) m.vehicle_tree.collide(&col, vv_cb);
  std::sort(m.candidates.begin(), m.candidates.end());  // deterministic order
  rep.num_candidate_pairs = static_cast<int>(m.candidates.size());

  // 2. narrowphase at the end pose, 3. swept certificate over the step
  for (int k : m.candidates) {
    PairState& st = m.pairs[k];
    if (const PairId id = m.pair_id(k);
        m.retired[id.vehicle] && (id.kind == PairKind::vehicle_obstacle || m.retired[id.other])) {
      st.in_contact = false;  // a wreck's pair: not evaluated (retire_vehicle)
      continue;
    }
    const double c1 = m.clearance_at(k, 1.0);
    ++rep.num_narrowphase_queries;
    if (std::isnan(c1)) {
      // FCL failed on this pose: nothing is known; the next step must not assume the cutoff
      ++rep.num_uncertified_pairs;
      st.last_c = c1;
      st.last_eval_call = m.call;
      st.in_contact = false;
      continue;
    }
    rep.min_clearance_m = std::min(rep.min_clearance_m, c1);

    double hit_s = -1.0, hit_c = 0.0;
    double sub_min_c = kInf, sub_min_s = 1.0;  // smallest bisection sample
    double bound = c1;
    bool gave_up = false;
    if (m.have_prev) {
      // c0: exact if this pair was evaluated at the previous call; otherwise it was culled then,
      // so its clearance at the previous pose exceeded the cutoff.
      const double c0 =
          (st.last_eval_call == m.call - 1) ? st.last_c : m.options.clearance_cutoff_m;
      const double D = m.path_length(k, physics_step_s);
      if (std::isnan(c0)) {
        ++rep.num_uncertified_pairs;  // the previous end pose was not evaluated: no certificate
        bound = c1;
      } else if (c0 >= 0.0 && c1 >= 0.0) {
        if (0.5 * (c0 + c1 - D) < 0.0) ++rep.num_subdivided_pairs;
        bound = m.certify(k, 0.0, 1.0, c0, c1, D, 0, &rep.num_narrowphase_queries, &hit_s, &hit_c,
                          &gave_up, &sub_min_c, &sub_min_s);
        if (gave_up && hit_s < 0.0) ++rep.num_uncertified_pairs;
      } else {
        bound = std::min(c0, c1);  // in contact at an end: the step is a collision anyway
      }
    }

    // bookkeeping: minimum clearance over the sampled poses, swept bound, contact episodes
    st.touched = true;
    const bool contact_end = c1 < 0.0;
    const bool contact_between = hit_s >= 0.0;
    double sample_c = c1, sample_t = time_s;
    if (sub_min_c < c1) {
      sample_c = sub_min_c;
      sample_t = m.prev_time_s + sub_min_s * (time_s - m.prev_time_s);
    }
    if (sample_c < st.min_c) {
      st.min_c = sample_c;
      st.min_step = physics_step;
      st.min_time_s = sample_t;
    }
    st.min_bound = std::min(st.min_bound, bound);

    if (contact_end || contact_between) {
      const bool continuing =
          st.in_contact && st.last_eval_call == m.call - 1 && st.open_event >= 0;
      const double depth = -(contact_between ? hit_c : c1);
      if (continuing) {
        CollisionEvent& e = m.events[st.open_event];
        e.last_physics_step = physics_step;
        e.max_penetration_depth_m = std::max(e.max_penetration_depth_m, std::max(depth, -c1));
      } else {
        CollisionEvent e;
        e.pair = m.pair_id(k);
        e.physics_step = physics_step;
        e.time_s = contact_between ? m.prev_time_s + hit_s * (time_s - m.prev_time_s) : time_s;
        e.penetration_depth_m = depth;
        e.between_steps = contact_between;
        e.last_physics_step = physics_step;
        e.max_penetration_depth_m = std::max(depth, -c1);
        st.open_event = static_cast<int>(m.events.size());
        m.events.push_back(e);
        rep.new_events.push_back(e);
      }
      // an episode found only between steps ends with this step (the end pose is clear)
      st.in_contact = contact_end;
    } else {
      st.in_contact = false;
    }
    st.last_c = c1;
    st.last_eval_call = m.call;
  }
  if (rep.num_uncertified_pairs > 0) rep.status = StepStatus::uncertified;

  m.have_prev = true;
  m.prev_step = physics_step;
  m.prev_time_s = time_s;
  ++m.call;
  return rep;
}

double GroundTruth::clearance(const PairId& pair) const {
  const Impl& m = *impl_;
  const bool valid =
      pair.vehicle >= 0 && pair.vehicle < m.nv &&
      (pair.kind == PairKind::vehicle_obstacle ? (pair.other >= 0 && pair.other < m.no)
                                               : (pair.other > pair.vehicle && pair.other < m.nv));
  if (!valid) throw std::invalid_argument("GroundTruth::clearance: no such pair");
  return m.clearance_at(m.pair_index(pair), 1.0);
}

double GroundTruth::vehicle_obstacle_clearance(int vehicle, const Eigen::Vector3d& p_W_m,
                                               const Eigen::Matrix3d& R_WB, int obstacle) const {
  const Impl& m = *impl_;
  if (vehicle < 0 || vehicle >= m.nv || obstacle < 0 || obstacle >= m.no) {
    throw std::invalid_argument("GroundTruth::vehicle_obstacle_clearance: index out of range");
  }
  return body_clearance(m.vehicle_bodies[vehicle],
                        m.tf(p_W_m, Eigen::Quaterniond(R_WB).normalized()),
                        m.obstacle_bodies[obstacle], fcl::Transform3d::Identity());
}

double GroundTruth::vehicle_vehicle_clearance(int vehicle, const Eigen::Vector3d& p_W_m,
                                              const Eigen::Matrix3d& R_WB, int other,
                                              const Eigen::Vector3d& q_W_m,
                                              const Eigen::Matrix3d& S_WC) const {
  const Impl& m = *impl_;
  if (vehicle < 0 || vehicle >= m.nv || other < 0 || other >= m.nv) {
    throw std::invalid_argument("GroundTruth::vehicle_vehicle_clearance: index out of range");
  }
  return body_clearance(m.vehicle_bodies[vehicle],
                        m.tf(p_W_m, Eigen::Quaterniond(R_WB).normalized()), m.vehicle_bodies[other],
                        m.tf(q_W_m, Eigen::Quaterniond(S_WC).normalized()));
}

void GroundTruth::retire_vehicle(int vehicle) {
  if (vehicle < 0 || vehicle >= impl_->nv)
    throw std::invalid_argument("GroundTruth::retire_vehicle: vehicle " + std::to_string(vehicle) +
                                " out of range");
  impl_->retired[vehicle] = true;
}

bool GroundTruth::is_retired(int vehicle) const {
  return vehicle >= 0 && vehicle < impl_->nv && impl_->retired[vehicle];
}

const std::vector<CollisionEvent>& GroundTruth::events() const { return impl_->events; }

std::vector<PairClearance> GroundTruth::min_clearances() const {
  const Impl& m = *impl_;
  std::vector<PairClearance> out;
  const double cut = m.options.clearance_cutoff_m;
  auto emit = [&](int k) {
    const PairState& st = m.pairs[k];
    PairClearance pc;
    pc.pair = m.pair_id(k);
    if (st.touched && st.min_c <= cut) {
      pc.min_clearance_m = st.min_c;
      pc.exact = true;
      pc.physics_step = st.min_step;
      pc.time_s = st.min_time_s;
    } else {
      // never within the cutoff at a sample: only the lower bound is known
      pc.min_clearance_m = cut;
      pc.exact = false;
      pc.physics_step = st.touched ? st.min_step : -1;
      pc.time_s = st.touched ? st.min_time_s : 0.0;
    }
    pc.min_swept_bound_m = std::min(st.touched ? st.min_bound : kInf, cut);
    if (st.touched && st.min_bound < cut) pc.min_swept_bound_m = st.min_bound;
    out.push_back(pc);
  };
  for (int v = 0; v < m.nv; ++v) {
    for (int o = 0; o < m.no; ++o) emit(v * m.no + o);
  }
  if (m.options.check_vehicle_vehicle) {
    for (int v = 0; v < m.nv; ++v) {
      for (int w = v + 1; w < m.nv; ++w) emit(m.nv * m.no + v * m.nv + w);
    }
  }
  return out;
}

int GroundTruth::num_vehicles() const { return impl_->nv; }
int GroundTruth::num_obstacles() const { return impl_->no; }
const std::vector<ConvexPolytope>& GroundTruth::obstacles() const { return impl_->obstacles; }

double fcl_signed_distance(const ConvexPolytope& a, const ConvexPolytope& b) {
  return body_clearance(make_poly_body(&a), fcl::Transform3d::Identity(), make_poly_body(&b),
                        fcl::Transform3d::Identity());
}

double fcl_signed_distance(const ConvexPolytope& a, const Eigen::Vector3d& sphere_center_m,
                           double radius_m) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.translation() = sphere_center_m;
  return body_clearance(make_sphere_body(radius_m), t, make_poly_body(&a),
                        fcl::Transform3d::Identity());
}

}  // namespace skein::geometry
