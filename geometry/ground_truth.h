// The FCL ground truth (mission.md: "a collision is what FCL says, not what the controller
// believes"). Obstacles are static convex polytopes in the world frame; each vehicle is a sphere
// (or a convex body) whose pose changes every physics step. Each `step`:
//  1. broadphase (FCL dynamic AABB tree) over the swept AABBs of the step, grown by the
//     clearance cutoff: pairs it does not report have clearance > cutoff over the whole step
//     (their clearance is bounded below by the AABB gap) and need no narrowphase;
//  2. narrowphase for the remaining pairs at the step's end pose: FCL distance (libccd GJK,
//     distance_tolerance 1e-10) while apart; a sphere is queried as its centre point and the
//     radius subtracted (exact, where GJK on the curved sphere is off by ~1e-6 m); on overlap
//     (FCL returns -1) the exact penetration depth: for a sphere from the half-spaces, for two
//     polytopes by the separating-axis support over the Minkowski difference's facet normals
//     (FCL's EPA asserts and aborts in Debian's build on touching poses; libccd's MPR depth is
//     off by decimetres — both measured, see docs/geometry.md);
//  3. a swept certificate that nothing was missed between the previous and this step: the signed
//     clearance of translating shapes is 1-Lipschitz in their relative position, so with end
//     clearances c0, c1 and relative path length D the clearance along the step is
//     >= (c0 + c1 - D) / 2 (rotation adds rho * angle per body). If that bound is negative the
//     step is bisected (poses interpolated: linear position, slerp orientation) and checked again,
//     down to options.max_subdivision_depth; a collision found in between is reported.
// Pairs and events come out in a deterministic order (vehicle-obstacle before vehicle-vehicle,
// then by indices). Nothing throws inside `step`: bad per-step input is reported in the status.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "geometry/polytope.h"

namespace skein::geometry {

struct VehicleShape {
  double radius_m = 0.15;              // sphere radius (used when `body` is empty)
  std::optional<ConvexPolytope> body;  // convex body in the vehicle frame B (origin = body origin)
};

struct GroundTruthOptions {
  // Pairs whose swept-AABB gap exceeds this get no narrowphase; their minimum clearance is then
  // only known to be above the gap. Larger = more exact minima, more work.
  double clearance_cutoff_m = 0.5;
  bool check_vehicle_vehicle = true;
  int max_subdivision_depth = 12;  // bisection levels of the swept certificate (2^12 sub-steps)
  // Optional per-vehicle speed bound (m/s, one per vehicle or empty). When given, the relative
  // path length over a step is taken as max(|relative displacement|, (v_i + v_j) dt): the
  // first-level certificate then holds for any path within the bound, not just the straight
  // one. Bisection samples the straight-line interpolation (the poses between physics steps are
  // not known), so a step certified only after bisection is certified for that path model.
  std::vector<double> max_speed_mps;
};

enum class PairKind { vehicle_obstacle = 0, vehicle_vehicle = 1 };

struct PairId {
  PairKind kind = PairKind::vehicle_obstacle;
  int vehicle = 0;  // vehicle index
  int other = 0;    // obstacle index, or the second vehicle (> vehicle) for vehicle-vehicle
  friend bool operator==(const PairId&, const PairId&) = default;
  friend auto operator<=>(const PairId&, const PairId&) = default;
};

// One contact episode of a pair: starts on the first step (or sub-step) with negative clearance,
// extends while the pair keeps overlapping on consecutive steps.
struct CollisionEvent {
  PairId pair;
  int64_t physics_step = 0;        // the step in which the contact was found (its end pose)
  double time_s = 0.0;             // time of the first negative sample (inside the step if between)
  double penetration_depth_m = 0;  // depth at that first sample (> 0)
  bool between_steps = false;     // found by the swept certificate's subdivision, not at a step end
  int64_t last_physics_step = 0;  // last step of the episode so far
  double max_penetration_depth_m = 0;  // deepest sample of the episode so far
};

struct PairClearance {
  PairId pair;
  // Smallest clearance seen over the run (metres, negative = penetration). When `exact` is false
  // the pair was never narrowphased and this is a lower bound (the swept AABB gap, > cutoff).
  // The minimum is over the sampled poses (step ends and bisection samples).
  double min_clearance_m = 0.0;
  bool exact = false;
  int64_t physics_step = -1;  // where the minimum occurred (-1: never narrowphased)
  double time_s = 0.0;
  // Smallest certified lower bound on the clearance along any step of the run (the swept
  // certificate, after subdivision): the continuous-time minimum is at least this.
  double min_swept_bound_m = 0.0;
};

enum class StepStatus {
  ok = 0,
  bad_input,    // wrong sizes or non-finite poses; nothing evaluated, state unchanged
  uncertified,  // some pair's certificate still failed at max subdivision depth (no collision
                // found)
};

struct StepReport {
  StepStatus status = StepStatus::ok;
  int num_candidate_pairs = 0;      // reported by the broadphase
  int num_narrowphase_queries = 0;  // FCL distance calls this step (subdivision included)
  int num_subdivided_pairs = 0;     // pairs whose certificate needed bisection
  int num_uncertified_pairs = 0;
  double min_clearance_m = 0.0;  // smallest exact clearance this step (+inf if no candidates)
  std::vector<CollisionEvent> new_events;  // episodes started this step
};

// Per-step input. orientations_W (R_WB per vehicle) may be empty: identity for every vehicle.
struct VehiclePoses {
  std::vector<Eigen::Vector3d> positions_W_m;
  std::vector<Eigen::Matrix3d> orientations_W;
};

class GroundTruth {
 public:
  // Throws std::invalid_argument for no vehicles, radius <= 0, or a max_speed list of the wrong
  // size.
  GroundTruth(std::vector<ConvexPolytope> obstacles_W, std::vector<VehicleShape> vehicles,
              GroundTruthOptions options = {});
  ~GroundTruth();
  GroundTruth(GroundTruth&&) noexcept;
  GroundTruth& operator=(GroundTruth&&) noexcept;
  GroundTruth(const GroundTruth&) = delete;
  GroundTruth& operator=(const GroundTruth&) = delete;

  // Evaluate the poses at the end of physics step `physics_step` (time time_s), certifying the
  // interval from the previous call's poses (the first call has no interval). physics_step_s is
  // the step length (used for speed bounds and sub-step times).
  StepReport step(int64_t physics_step, double time_s, const VehiclePoses& poses,
                  double physics_step_s);

  // Obstacle `obstacle` is, exactly, the solid bounded by `solid_W` (world frame: a closed
  // surface, e.g. a non-convex part of a body that an approximate convex decomposition replaced
  // by its hull for the controller), which lies inside its polytope. From then on its
  // narrowphase is FCL's distance to that surface (an FCL BVH model, OBBRSS), signed by whether
  // the vehicle is inside the solid (ray parity over its triangles, only when inside the
  // polytope); on overlap the depth is the polytope's (an upper bound on the depth out of the
  // solid, which is inside the polytope): which pairs collide and when is exact, how deep is
  // conservative. The polytope stays the broadphase's bound. Throws std::invalid_argument for a
  // bad index, a surface without triangles, a non-finite vertex or one outside the polytope (by
  // more than 1e-6 of its size).
  void set_exact_solid(int obstacle, const TriangleMesh& solid_W);
  bool has_exact_solid(int obstacle) const;

  // Exact signed clearance of one pair at the last evaluated poses (FCL), metres.
  double clearance(const PairId& pair) const;
  // FCL signed clearance of vehicle v at an arbitrary pose against obstacle o (or vehicle w at
  // its own pose), without touching the run state: the same narrowphase as step(). NaN if FCL
  // failed. For tests and tools.
  double vehicle_obstacle_clearance(int vehicle, const Eigen::Vector3d& p_W_m,
                                    const Eigen::Matrix3d& R_WB, int obstacle) const;
  double vehicle_vehicle_clearance(int vehicle, const Eigen::Vector3d& p_W_m,
                                   const Eigen::Matrix3d& R_WB, int other,
                                   const Eigen::Vector3d& q_W_m, const Eigen::Matrix3d& S_WC) const;

  // A vehicle out of the run (a wreck after a crash, docs/cosim.md): from the next step on its
  // pairs with obstacles, and with other retired vehicles, are no longer evaluated (a wreck lying
  // against a wall is no new collision); its pairs with vehicles that still fly are (flying into a
  // wreck is one). Its minima so far are kept; an episode in progress ends. Throws
  // std::invalid_argument for a bad index.
  void retire_vehicle(int vehicle);
  bool is_retired(int vehicle) const;

  // All contact episodes so far, in order of discovery (then pair order).
  const std::vector<CollisionEvent>& events() const;
  // One entry per pair that was ever within the broadphase (plus culled pairs as lower bounds),
  // sorted by PairId.
  std::vector<PairClearance> min_clearances() const;

  int num_vehicles() const;
  int num_obstacles() const;
  const std::vector<ConvexPolytope>& obstacles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot signed clearance by the same narrowphase as GroundTruth (FCL distance when apart,
// exact depth when overlapping), world frame. Exposed for tests and tools. The last: a sphere
// against the closed surface `solid` (as set_exact_solid checks it), inside `bound`.
double fcl_signed_distance(const ConvexPolytope& a, const ConvexPolytope& b);
double fcl_signed_distance(const ConvexPolytope& a, const Eigen::Vector3d& sphere_center_m,
                           double radius_m);
double fcl_signed_distance(const TriangleMesh& solid, const ConvexPolytope& bound,
                           const Eigen::Vector3d& sphere_center_m, double radius_m);

}  // namespace skein::geometry
