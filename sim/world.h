// A Bullet world of quadrotors, each with its own PD autopilot, motors and wind.
//
// One step() is one fixed physics step of WorldParams::physics_step_s, in this order for every
// vehicle (in index order): autopilot update from the vehicle's current setpoint and state ->
// first-order motor lag -> rotor thrusts at the rotor positions, rotor drag torques, linear
// aerodynamic drag and wind applied to the body -> one Bullet step (exactly one internal step).
// Time is counted in integer steps; time_s() = step_count() * physics_step_s.
//
// Frames: W is ENU (x east, y north, z up), gravity -z. Vehicles do not collide with each other
// (nor with anything) in Bullet: collisions are measured by FCL in geometry/, the ground truth.
// Deterministic: same params, same calls, same seed -> bit-identical states. No globals: any number
// of worlds can coexist in one process (one thread per world at most).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "sim/autopilot.h"
#include "sim/disturbance.h"
#include "sim/quadrotor.h"

namespace skein::sim {

struct WorldParams {
  double physics_step_s = 1.0 / 400.0;
  double gravity_mps2 = 9.81;
  std::uint64_t seed = 0;  // wind of vehicle i is seeded from (seed, i)
};

// Throws std::invalid_argument naming the field: physics_step_s not in (0, 0.1], gravity < 0 or
// non-finite.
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
  // Throws std::invalid_argument on invalid parameters, a non-finite pose, or a vehicle that
  // cannot hover in this gravity (thrust-to-weight <= 1).
  int add_vehicle(const QuadrotorParams& vehicle, const AutopilotParams& autopilot,
                  const Eigen::Vector3d& position_W_m, double yaw_rad, const WindParams& wind = {});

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
