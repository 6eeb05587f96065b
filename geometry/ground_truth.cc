// FCL ground truth: broadphase over swept AABBs, FCL signed distance for the candidates, and a
// swept certificate with bisection so that nothing is missed between physics steps. This file
// holds the construction, step() and the queries; the narrowphase, the certificate and the
// episodes are in their own files (ground_truth_internal.h lists them). FCL pitfalls: see
// ground_truth_narrowphase.cc.
#include "geometry/ground_truth.h"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/sphere.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry/ground_truth_internal.h"

namespace skein::geometry {
namespace {

using internal::body_clearance;
using internal::kInf;
using internal::make_poly_body;
using internal::make_sphere_body;
using internal::PairState;
using internal::Proxy;

struct CandidateCollector {
  std::vector<int>* pairs;
  int num_obstacles;
  int num_vehicles;
  bool vehicle_vehicle;
};

}  // namespace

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

bool GroundTruth::Impl::poses_valid(const VehiclePoses& poses, double time_s,
                                    double physics_step_s) const {
  bool ok = poses.positions_W_m.size() == static_cast<std::size_t>(nv) &&
            (poses.orientations_W.empty() ||
             poses.orientations_W.size() == static_cast<std::size_t>(nv)) &&
            std::isfinite(time_s) && std::isfinite(physics_step_s) && physics_step_s > 0;
  if (ok) {
    for (int v = 0; v < nv && ok; ++v) {
      ok = poses.positions_W_m[v].allFinite() &&
           (poses.orientations_W.empty() || poses.orientations_W[v].allFinite());
    }
  }
  return ok;
}

void GroundTruth::Impl::advance_poses(const VehiclePoses& poses) {
  prev_p.swap(cur_p);
  prev_q.swap(cur_q);
  for (int v = 0; v < nv; ++v) {
    cur_p[v] = poses.positions_W_m[v];
    cur_q[v] = poses.orientations_W.empty()
                   ? Eigen::Quaterniond::Identity()
                   : Eigen::Quaterniond(poses.orientations_W[v]).normalized();
  }
  if (!have_prev) {
    prev_p = cur_p;
    prev_q = cur_q;
  }
}

void GroundTruth::Impl::broadphase(double physics_step_s) {
  const double half_cut = 0.5 * options.clearance_cutoff_m;
  for (int v = 0; v < nv; ++v) {
    Eigen::Vector3d lo0, hi0, lo1, hi1;
    vehicle_box(v, prev_p[v], &lo0, &hi0);
    vehicle_box(v, cur_p[v], &lo1, &hi1);
    // a path longer than the straight line (speed bound) can bulge out by half the excess
    double bulge = 0.0;
    if (!options.max_speed_mps.empty() && have_prev) {
      bulge = 0.5 * std::max(0.0, options.max_speed_mps[v] * physics_step_s -
                                      (cur_p[v] - prev_p[v]).norm());
    }
    const Eigen::Vector3d lo = lo0.cwiseMin(lo1).array() - half_cut - bulge;
    const Eigen::Vector3d hi = hi0.cwiseMax(hi1).array() + half_cut + bulge;
    vehicle_proxies[v]->set_box(lo, hi);
  }
  vehicle_tree.update();

  candidates.clear();
  CandidateCollector col{&candidates, no, nv, options.check_vehicle_vehicle};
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
  if (no > 0) vehicle_tree.collide(&obstacle_tree, &col, vo_cb);
  if (options.check_vehicle_vehicle && nv > 1) vehicle_tree.collide(&col, vv_cb);
  std::sort(candidates.begin(), candidates.end());  // deterministic order
}

StepReport GroundTruth::step(int64_t physics_step, double time_s, const VehiclePoses& poses,
                             double physics_step_s) {
  Impl& m = *impl_;
  StepReport rep;
  rep.min_clearance_m = kInf;

  // validate (no throwing inside the loop: a status)
  if (!m.poses_valid(poses, time_s, physics_step_s)) {
    rep.status = StepStatus::bad_input;
    return rep;
  }
  m.advance_poses(poses);

  // 1. broadphase over swept boxes grown by half the cutoff each
  m.broadphase(physics_step_s);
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
    const internal::SweptCheck sw = m.swept_check(k, st, c1, physics_step_s, &rep);
    m.record(k, st, c1, sw, physics_step, time_s, &rep);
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

void GroundTruth::set_exact_solid(int obstacle, const TriangleMesh& solid_W) {
  Impl& m = *impl_;
  const std::string what = "GroundTruth::set_exact_solid: obstacle " + std::to_string(obstacle);
  if (obstacle < 0 || obstacle >= m.no) throw std::invalid_argument(what + " out of range");
  if (solid_W.triangles.empty())
    throw std::invalid_argument(what + ": the surface has no triangles");
  const ConvexPolytope& P = m.obstacles[obstacle];
  const double tol = 1e-6 * std::max(1.0, P.bounding_box().diagonal().norm());
  for (std::size_t k = 0; k < solid_W.vertices_m.size(); ++k) {
    const Eigen::Vector3d& v = solid_W.vertices_m[k];
    if (!v.allFinite())
      throw std::invalid_argument(what + ": vertex " + std::to_string(k) + " is not finite");
    const double out = (P.A() * v - P.b()).maxCoeff();
    if (out > tol)
      throw std::invalid_argument(what + ": vertex " + std::to_string(k) + " lies " +
                                  std::to_string(out) + " m outside the obstacle's polytope");
  }
  for (const auto& t : solid_W.triangles)
    for (int i : t)
      if (i < 0 || static_cast<std::size_t>(i) >= solid_W.vertices_m.size())
        throw std::invalid_argument(what + ": a triangle names vertex " + std::to_string(i) +
                                    " of " + std::to_string(solid_W.vertices_m.size()));
  m.obstacle_bodies[obstacle] = internal::make_solid_body(
      &m.obstacles[obstacle], std::make_shared<const TriangleMesh>(solid_W));
}

bool GroundTruth::has_exact_solid(int obstacle) const {
  return obstacle >= 0 && obstacle < impl_->no && impl_->obstacle_bodies[obstacle].solid != nullptr;
}

const std::vector<CollisionEvent>& GroundTruth::events() const { return impl_->events; }
int GroundTruth::num_vehicles() const { return impl_->nv; }
int GroundTruth::num_obstacles() const { return impl_->no; }
const std::vector<ConvexPolytope>& GroundTruth::obstacles() const { return impl_->obstacles; }

}  // namespace skein::geometry
