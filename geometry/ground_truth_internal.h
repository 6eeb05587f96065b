// Internal to skein::geometry (not installed): the state GroundTruth shares between its files.
//   ground_truth.cc               construction, step() (validation, broadphase, the pair loop),
//                                 the queries
//   ground_truth_narrowphase.cc   FCL signed distance and the exact penetration depths (Body)
//   ground_truth_certificates.cc  poses between steps, path lengths, the swept certificate
//   ground_truth_episodes.cc      per-pair minima and contact episodes, min_clearances()
// The broadphase, the narrowphase and the certificate share one per-pair state (PairState:
// episodes, minima, last evaluation) that step() updates pair by pair; GroundTruth::Impl holds it.
#pragma once

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/math/bv/OBBRSS.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "geometry/ground_truth.h"

namespace skein::geometry {
namespace internal {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One shape of a pair, as the narrowphase sees it. A sphere is handed to FCL as its centre point
// (an FCL sphere of radius 0) and the radius is subtracted afterwards: FCL's GJK on a curved
// sphere stops up to ~1.3e-6 m short of the true distance even at distance_tolerance 1e-10,
// while the point query is exact to rounding (measured, docs/geometry.md).
// An obstacle with an exact solid (GroundTruth::set_exact_solid) keeps its polytope as `poly`
// (the bound: the inside test's first reject, the overlap depth) and is given to FCL as a BVH
// model of `solid`'s triangles.
struct Body {
  bool is_sphere = true;
  double radius_m = 0.0;
  const ConvexPolytope* poly = nullptr;           // local frame (nullptr for a sphere)
  std::shared_ptr<fcl::CollisionGeometryd> geom;  // FCL point, Convex or BVH model
  std::vector<Eigen::Vector3d> edge_dirs;     // unique edge directions (local), for the SAT depth
  std::shared_ptr<const TriangleMesh> solid;  // the exact closed surface, or null
};

Body make_sphere_body(double r);
Body make_poly_body(const ConvexPolytope* P);
// `P` is the bound of `solid` (every vertex inside it)
Body make_solid_body(const ConvexPolytope* P, std::shared_ptr<const TriangleMesh> solid);
// An FCL BVH model of a triangle mesh's triangles (make_solid_body's, pocket_depth's)
void build_bvh(const TriangleMesh& m, fcl::BVHModel<fcl::OBBRSSd>& bvh);
// Whether p (the solid's frame) is inside the closed surface: outside the bound is outside;
// else ray parity along three fixed directions, the majority
bool inside_solid(const Body& b, const Eigen::Vector3d& p);

// Signed clearance between two bodies at their poses: FCL distance when apart; when FCL reports
// an overlap (-1) the exact depth (sphere: from the half-spaces; polytopes: sat_depth). NaN if
// FCL failed. Never throws (ground_truth_narrowphase.cc).
double body_clearance(const Body& a, const fcl::Transform3d& Ta, const Body& b,
                      const fcl::Transform3d& Tb);

// A broadphase proxy whose world AABB is set directly (the swept box of the step, grown by half
// the cutoff), instead of being computed from a shape.
class Proxy : public fcl::CollisionObjectd {
 public:
  // fcl::CollisionObject takes its geometry by const reference (and copies it)
  Proxy(const std::shared_ptr<fcl::CollisionGeometryd>& g, int index, bool is_vehicle)
      : fcl::CollisionObjectd(g), index_(index), is_vehicle_(is_vehicle) {}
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

// What the swept certificate found for one pair over one step (ground_truth_certificates.cc).
struct SweptCheck {
  double bound = 0.0;                        // certified lower bound on the clearance along it
  double hit_s = -1.0, hit_c = 0.0;          // first negative bisection sample (s, clearance)
  double sub_min_c = kInf, sub_min_s = 1.0;  // smallest bisection sample
};

}  // namespace internal

struct GroundTruth::Impl {
  using Body = internal::Body;
  using PairState = internal::PairState;
  using Proxy = internal::Proxy;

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

  void vehicle_box(int v, const Eigen::Vector3d& p, Eigen::Vector3d* lo,
                   Eigen::Vector3d* hi) const {
    const double r = vehicle_rho[v];
    *lo = p.array() - r;
    *hi = p.array() + r;
  }

  // ground_truth.cc: step()'s stages before the pair loop.
  // True when the poses fit the vehicles and every number is finite (step() reports bad_input).
  bool poses_valid(const VehiclePoses& poses, double time_s, double physics_step_s) const;
  // The end poses become cur_*, the previous ones prev_* (both the same on the first call).
  void advance_poses(const VehiclePoses& poses);
  // 1. broadphase over the swept boxes: the candidate pairs, sorted, into `candidates`.
  void broadphase(double physics_step_s);

  // ground_truth_certificates.cc (each explained there): the clearance of pair k at s in [0, 1]
  // between the previous and the end poses, its relative path length bound over the step, the
  // bisection of the swept certificate.
  double clearance_at(int k, double s) const;
  double path_length(int k, double dt) const;
  double certify(int k, double s0, double s1, double c0, double c1, double D, int depth,
                 int* queries, double* hit_s, double* hit_c, bool* gave_up, double* min_c,
                 double* min_s) const;
  // 3. the swept certificate of pair k over the step ending at clearance c1 (counts into rep).
  internal::SweptCheck swept_check(int k, const PairState& st, double c1, double physics_step_s,
                                   StepReport* rep) const;

  // ground_truth_episodes.cc: the pair's minimum over the sampled poses, its swept bound and its
  // contact episodes after this step's evaluation (new episodes into rep->new_events).
  void record(int k, PairState& st, double c1, const internal::SweptCheck& sw, int64_t physics_step,
              double time_s, StepReport* rep);
};

}  // namespace skein::geometry
