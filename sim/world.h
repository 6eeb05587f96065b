// A Bullet world of quadrotors, each with its own PD autopilot, motors and wind.
//
// One step() is one fixed physics step of WorldParams::physics_step_s, in this order for every
// vehicle (in index order): autopilot update from the vehicle's current setpoint and state ->
// first-order motor lag -> rotor thrusts at the rotor positions, rotor drag torques, linear
// aerodynamic drag and wind applied to the body (and, when switched on, downwash from the
// vehicles above, ground effect on each rotor's thrust, Dryden turbulence) -> one Bullet step
// (exactly one internal step).
// Time is counted in integer steps; time_s() = step_count() * physics_step_s.
//
// Frames: W is ENU (x east, y north, z up), gravity -z.
// Collisions (issue 13): in a solid world (WorldParams::solid) every vehicle is a Bullet sphere of
// its collision radius that collides with the other vehicles, with the static convex obstacles of
// add_obstacle() and with the ground plane of add_ground(); contacts() lists the touching pairs of
// the last step. Without `solid` nothing collides (the shapes only give Bullet an AABB). Either way
// FCL in geometry/ measures the clearances (the ground truth). A body that touches nothing flies
// bit-identically in both (World.SolidWithoutContactIsBitIdenticalToGhost).
// Deterministic: same params, same calls, same seed -> bit-identical states. No globals: any number
// of worlds can coexist in one process (one thread per world at most).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "sim/aero.h"
#include "sim/autopilot.h"
#include "sim/disturbance.h"
#include "sim/quadrotor.h"

namespace skein::sim {

struct WorldParams {
  double physics_step_s = 1.0 / 400.0;
  double gravity_mps2 = 9.81;
  std::uint64_t seed = 0;  // wind of vehicle i is seeded from (seed, i)
  // Vehicles collide with each other, with add_obstacle()'s bodies and add_ground()'s plane
  // (Bullet contact response: no restitution, friction; see docs/sim.md "Solid world").
  bool solid = false;
  // Aerodynamic interaction (sim/aero.h, docs/sim.md "Aerodynamic interaction"), both off by
  // default (then the world applies exactly the forces it did without them): the downwash of
  // every vehicle on the vehicles below it, and the ground effect on every rotor.
  DownwashParams downwash{};
  GroundEffectParams ground_effect{};
};

// What a vehicle touched.
enum class ContactBody { vehicle, obstacle, ground };
const char* to_string(ContactBody body);

// One touching pair of the last step (solid worlds). Bullet finds contacts at the start of a step,
// from the poses the previous step ended at (after any kick), and its solver answers them in the
// step; a pair is listed when a contact point penetrates (distance < 0) or the solver pushed on it
// (impulse > 0: a contact found just before the surface and stopped there).
struct Contact {
  int vehicle = -1;  // vehicle index (the smaller one of a vehicle-vehicle pair)
  ContactBody other_kind = ContactBody::obstacle;
  int other = -1;         // obstacle index (add_obstacle order), the second vehicle, -1: ground
  double distance_m = 0;  // Bullet's smallest signed distance over the pair's contact points
  double impulse_Ns = 0;  // normal impulse Bullet's solver applied to the pair in the step
  friend bool operator==(const Contact&, const Contact&) = default;
};

// Throws std::invalid_argument naming the field: physics_step_s not in (0, 0.1], gravity < 0 or
// non-finite, invalid downwash or ground-effect parameters.
void validate(const WorldParams& params);

class World {
 public:
  explicit World(const WorldParams& params = {});
  ~World();
  // Movable (a moved-from World may only be destroyed or assigned to); not copyable.
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Adds a vehicle at rest at position_W_m with the given yaw, rotors spinning at hover speed, its
  // setpoint = {position_W_m, 0, 0, yaw_rad} (so it hovers). Returns its index 0, 1, 2, ...
  // Its collision shape is a sphere of collision_radius_m about the centre of mass (0: the
  // preset's bounding_radius_m); the co-simulation passes the FCL sphere's radius, so that Bullet's
  // contacts and FCL's collisions are about the same body. The shape has no effect on the
  // dynamics (mass and inertia come from `vehicle`).
  // Throws std::invalid_argument on invalid parameters, a non-finite pose, a collision radius
  // that is negative or not finite, or a vehicle that cannot hover in this gravity
  // (thrust-to-weight <= 1).
  int add_vehicle(const QuadrotorParams& vehicle, const AutopilotParams& autopilot,
                  const Eigen::Vector3d& position_W_m, double yaw_rad, const WindParams& wind = {},
                  double collision_radius_m = 0.0);

  // A static obstacle: the convex hull of vertices_W_m (world frame, at least 4 points, not flat),
  // exactly that polytope (no collision margin). Returns its index 0, 1, 2, ... (the order of
  // calls). In a world that is not solid it is inert. Throws std::invalid_argument on fewer than 4
  // points or a non-finite one.
  int add_obstacle(const std::vector<Eigen::Vector3d>& vertices_W_m);
  // A static obstacle that is not convex: the closed triangle surface (world frame), exactly
  // (Bullet's BVH triangle mesh, no margin; a piece of an approximate convex decomposition,
  // whose part the FCL ground truth checks too). Indexed with add_obstacle()'s. Throws
  // std::invalid_argument on no triangles, a non-finite vertex or a triangle naming a vertex
  // that does not exist.
  int add_obstacle_mesh(const std::vector<Eigen::Vector3d>& vertices_W_m,
                        const std::vector<std::array<int, 3>>& triangles);
  // The ground: a static plane z = z_m (normal +z). At most one; throws std::logic_error on a
  // second call, std::invalid_argument on a non-finite height.
  void add_ground(double z_m = 0.0);
  int obstacle_count() const;
  bool has_ground() const;

  // Cuts the vehicle's motors from the next step on: the autopilot is no longer consulted, the
  // rotors are commanded to 0 and spin down through the motor lag, so the body falls under
  // gravity, drag and wind (a crash). For good: there is no restart. Throws std::out_of_range.
  void stop_motors(int vehicle);
  bool motors_stopped(int vehicle) const;

  // A rotor fault from the next step on: the rotor delivers `factor` of its thrust k_f w^2 and of
  // its drag torque k_m w^2 (0: the rotor is gone, e.g. a broken propeller; 1: healthy, the
  // default). The autopilot is not told: it keeps commanding the four rotors as if they were
  // healthy, so the vehicle degrades or tumbles as the physics says. Can be set again (e.g. back to
  // 1 at a fault's end). Throws std::out_of_range on a bad vehicle or rotor index,
  // std::invalid_argument on a factor outside [0, 1] or NaN.
  void set_rotor_thrust_factor(int vehicle, int rotor, double factor);
  double rotor_thrust_factor(int vehicle, int rotor) const;

  // The touching pairs of the last step, sorted by (vehicle, other_kind, other); empty before the
  // first step and in a world that is not solid.
  const std::vector<Contact>& contacts() const;

  // Held until the next call. A non-finite setpoint is stored but refused by the autopilot each
  // step (it holds position; see refused_steps()). Throws std::out_of_range on a bad index.
  void set_setpoint(int vehicle, const Setpoint& setpoint);
  const Setpoint& setpoint(int vehicle) const;

  // Moves the vehicle by dp_W_m (attitude, velocity, body rates, rotor speeds unchanged).
  // Returns false, and moves nothing, when dp_W_m is not finite (never injected into Bullet).
  bool apply_position_kick(int vehicle, const Eigen::Vector3d& dp_W_m);

  void step();
  void step(std::int64_t count);  // count times step()

  std::int64_t step_count() const;
  double time_s() const;
  double physics_step_s() const;
  const WorldParams& params() const;

  int vehicle_count() const;
  VehicleState state(int vehicle) const;
  std::vector<VehicleState> states() const;
  // The autopilot output applied during the last step (default-constructed before the first).
  const AutopilotOutput& last_output(int vehicle) const;
  // Wind force applied during the last step, N in W.
  Eigen::Vector3d wind_force_W_N(int vehicle) const;
  // Downwash force from the vehicles above applied during the last step, N in W (0 when off).
  Eigen::Vector3d downwash_force_W_N(int vehicle) const;
  // The turbulence model's air velocity (mean wind + gust) during the last step, m/s in W (0 when
  // off); the vehicle felt R diag(c) R^T times it.
  Eigen::Vector3d turbulence_wind_W_mps(int vehicle) const;
  const QuadrotorParams& vehicle_params(int vehicle) const;
  const Autopilot& autopilot(int vehicle) const;
  // Steps in which this vehicle's autopilot refused a non-finite input.
  std::int64_t refused_steps(int vehicle) const;
  // Internal steps Bullet reports having taken; equals step_count() (checked by the tests).
  std::int64_t bullet_internal_steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skein::sim
