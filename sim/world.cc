#include "sim/world.h"

// Bullet stays in this file: sim/ links it PRIVATE and no public header includes it.
#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace skein::sim {
namespace {

btVector3 to_bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d from_bt(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// SplitMix64 finaliser: decorrelates the per-vehicle wind seeds drawn from one world seed.
std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct Vehicle {
  QuadrotorParams params;
  Autopilot autopilot;
  WindModel wind;
  double motor_blend;  // 1 - exp(-dt / tau_m): exact discretisation of the first-order lag
  std::array<Eigen::Vector3d, kRotorCount> rotor_B_m;
  std::unique_ptr<btCollisionShape> shape;
  std::unique_ptr<btRigidBody> body;
  Setpoint setpoint;
  std::array<double, kRotorCount> rotor_speed_radps{};
  AutopilotOutput last_output;
  Eigen::Vector3d last_wind_W_N = Eigen::Vector3d::Zero();
  std::int64_t refused_steps = 0;
};

}  // namespace

void validate(const WorldParams& p) {
  if (!std::isfinite(p.physics_step_s) || !(p.physics_step_s > 0.0) || p.physics_step_s > 0.1) {
    std::ostringstream s;
    s.precision(17);
    s << "WorldParams.physics_step_s = " << p.physics_step_s << ": must lie in (0, 0.1]";
    throw std::invalid_argument(s.str());
  }
  if (!std::isfinite(p.gravity_mps2) || p.gravity_mps2 < 0.0) {
    std::ostringstream s;
    s.precision(17);
    s << "WorldParams.gravity_mps2 = " << p.gravity_mps2 << ": must be finite and >= 0";
    throw std::invalid_argument(s.str());
  }
}

struct World::Impl {
  WorldParams params;
  std::int64_t steps = 0;
  std::int64_t bullet_steps = 0;
  // Bullet's world; declared in construction order so that members are destroyed in reverse.
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;
  std::vector<std::unique_ptr<Vehicle>> vehicles;

  explicit Impl(const WorldParams& p) : params(p) {
    collision_config = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    world = std::make_unique<btDiscreteDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                      solver.get(), collision_config.get());
    world->setGravity(btVector3(0.0, 0.0, -params.gravity_mps2));
  }

  ~Impl() {
    for (auto& v : vehicles) world->removeRigidBody(v->body.get());
    vehicles.clear();
    world.reset();
  }

  Vehicle& at(int i) {
    if (i < 0 || i >= static_cast<int>(vehicles.size())) {
      throw std::out_of_range("sim::World: vehicle index " + std::to_string(i) +
                              " out of range [0, " + std::to_string(vehicles.size()) + ")");
    }
    return *vehicles[i];
  }
  const Vehicle& at(int i) const { return const_cast<Impl*>(this)->at(i); }

  static VehicleState state_of(const Vehicle& v) {
    VehicleState s;
    const btTransform& X_WB = v.body->getWorldTransform();
    s.position_W_m = from_bt(X_WB.getOrigin());
    const btQuaternion q = X_WB.getRotation();
    s.q_WB = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
    s.velocity_W_mps = from_bt(v.body->getLinearVelocity());
    s.angular_velocity_B_radps =
        from_bt(X_WB.getBasis().transpose() * v.body->getAngularVelocity());
    s.rotor_speed_radps = v.rotor_speed_radps;
    return s;
  }

  // autopilot -> motor lag -> forces and torques on the body (Bullet integrates them afterwards)
  void drive(Vehicle& v) {
    const VehicleState s = state_of(v);
    v.last_output = v.autopilot.update(s, v.setpoint);
    if (v.last_output.status == AutopilotStatus::refused_nan) ++v.refused_steps;
    for (int i = 0; i < kRotorCount; ++i) {
      v.rotor_speed_radps[i] +=
          v.motor_blend * (v.last_output.rotor_speed_cmd_radps[i] - v.rotor_speed_radps[i]);
    }
    v.last_wind_W_N = v.wind.step();

    const btMatrix3x3& R = v.body->getWorldTransform().getBasis();
    const btVector3 z_W = R.getColumn(2);
    const double kf = v.params.thrust_coeff_N_per_radps2;
    const double km = v.params.drag_torque_coeff_Nm_per_radps2;
    double yaw_torque_B = 0.0;
    for (int i = 0; i < kRotorCount; ++i) {
      const double w2 = v.rotor_speed_radps[i] * v.rotor_speed_radps[i];
      // thrust at the rotor hub (rel. position in W axes), so the arm torque comes from Bullet
      v.body->applyForce(z_W * (kf * w2), R * to_bt(v.rotor_B_m[i]));
      yaw_torque_B -= rotor_spin_direction(i) * km * w2;
    }
    v.body->applyTorque(z_W * yaw_torque_B);
    // linear aerodynamic drag in body axes, F_B = -diag(c) v_B
    const btVector3 v_B = R.transpose() * v.body->getLinearVelocity();
    const Eigen::Vector3d drag_B = -v.params.linear_drag_B_Nspmps.cwiseProduct(from_bt(v_B));
    v.body->applyCentralForce(R * to_bt(drag_B));
    v.body->applyCentralForce(to_bt(v.last_wind_W_N));
  }
};

World::World(const WorldParams& params) {
  validate(params);
  impl_ = std::make_unique<Impl>(params);
}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

int World::add_vehicle(const QuadrotorParams& vehicle, const AutopilotParams& autopilot,
                       const Eigen::Vector3d& position_W_m, double yaw, const WindParams& wind) {
  validate(vehicle);
  validate(autopilot);
  validate(wind);
  if (!position_W_m.allFinite() || !std::isfinite(yaw)) {
    throw std::invalid_argument("sim::World::add_vehicle: position_W_m and yaw_rad must be finite");
  }
  const double g = impl_->params.gravity_mps2;
  if (g > 0.0 && !(thrust_to_weight(vehicle, g) > 1.0)) {
    std::ostringstream s;
    s << "QuadrotorParams.rotor_speed_max_radps = " << vehicle.rotor_speed_max_radps
      << ": thrust-to-weight " << thrust_to_weight(vehicle, g) << " <= 1, \"" << vehicle.name
      << "\" cannot hover at g = " << g;
    throw std::invalid_argument(s.str());
  }
  if (hover_rotor_speed_radps(vehicle, g) < vehicle.rotor_speed_min_radps) {
    std::ostringstream s;
    s << "QuadrotorParams.rotor_speed_min_radps = " << vehicle.rotor_speed_min_radps
      << ": above the hover speed " << hover_rotor_speed_radps(vehicle, g) << ", cannot hover";
    throw std::invalid_argument(s.str());
  }

  const int index = static_cast<int>(impl_->vehicles.size());
  const double dt = impl_->params.physics_step_s;
  auto v = std::make_unique<Vehicle>(
      Vehicle{vehicle,
              Autopilot(vehicle, autopilot, g),
              WindModel(wind, dt, mix_seed(impl_->params.seed, static_cast<std::uint64_t>(index))),
              -std::expm1(-dt / vehicle.motor_time_constant_s),
              {},
              nullptr,
              nullptr,
              Setpoint{position_W_m, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), yaw},
              {},
              {},
              Eigen::Vector3d::Zero(),
              0});
  for (int i = 0; i < kRotorCount; ++i) v->rotor_B_m[i] = rotor_position_B_m(vehicle, i);
  v->rotor_speed_radps.fill(hover_rotor_speed_radps(vehicle, g));

  // The shape only gives the body an AABB; the mask 0 below means no pair is ever formed, so there
  // is no collision response: FCL in geometry/ is the ground truth for collisions.
  v->shape = std::make_unique<btSphereShape>(bounding_radius_m(vehicle));
  const Eigen::Vector3d J = vehicle.inertia_B_kgm2.diagonal();
  btTransform X_WB;
  X_WB.setIdentity();
  X_WB.setOrigin(to_bt(position_W_m));
  X_WB.setRotation(btQuaternion(btVector3(0.0, 0.0, 1.0), yaw));
  btRigidBody::btRigidBodyConstructionInfo info(vehicle.mass_kg, nullptr, v->shape.get(), to_bt(J));
  info.m_startWorldTransform = X_WB;
  info.m_linearDamping = 0.0;
  info.m_angularDamping = 0.0;
  info.m_linearSleepingThreshold = 0.0;
  info.m_angularSleepingThreshold = 0.0;
  v->body = std::make_unique<btRigidBody>(info);
  // Bodies at rest-ish (hover) would otherwise go to sleep after ~2 s and ignore applied forces.
  v->body->setActivationState(DISABLE_DEACTIVATION);
  // The w x J w term, integrated implicitly by Bullet (its default, made explicit here).
  v->body->setFlags(BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
  impl_->world->addRigidBody(v->body.get(), /*group=*/1, /*mask=*/0);
  impl_->vehicles.push_back(std::move(v));
  return index;
}

void World::set_setpoint(int vehicle, const Setpoint& setpoint) {
  impl_->at(vehicle).setpoint = setpoint;
}

const Setpoint& World::setpoint(int vehicle) const { return impl_->at(vehicle).setpoint; }

bool World::apply_position_kick(int vehicle, const Eigen::Vector3d& dp_W_m) {
  Vehicle& v = impl_->at(vehicle);
  if (!dp_W_m.allFinite()) return false;
  btTransform X_WB = v.body->getWorldTransform();
  X_WB.setOrigin(X_WB.getOrigin() + to_bt(dp_W_m));
  v.body->setWorldTransform(X_WB);
  v.body->setInterpolationWorldTransform(X_WB);
  return true;
}

void World::step() {
  for (auto& v : impl_->vehicles) impl_->drive(*v);
  // maxSubSteps = 0: Bullet takes exactly one internal step of physics_step_s (no accumulator,
  // no interpolation), then clears the applied forces.
  impl_->bullet_steps += impl_->world->stepSimulation(impl_->params.physics_step_s, 0);
  ++impl_->steps;
}

void World::step(std::int64_t count) {
  for (std::int64_t k = 0; k < count; ++k) step();
}

std::int64_t World::step_count() const { return impl_->steps; }
double World::time_s() const {
  return static_cast<double>(impl_->steps) * impl_->params.physics_step_s;
}
double World::physics_step_s() const { return impl_->params.physics_step_s; }
const WorldParams& World::params() const { return impl_->params; }
int World::vehicle_count() const { return static_cast<int>(impl_->vehicles.size()); }

VehicleState World::state(int vehicle) const { return Impl::state_of(impl_->at(vehicle)); }

std::vector<VehicleState> World::states() const {
  std::vector<VehicleState> out;
  out.reserve(impl_->vehicles.size());
  for (const auto& v : impl_->vehicles) out.push_back(Impl::state_of(*v));
  return out;
}

const AutopilotOutput& World::last_output(int vehicle) const {
  return impl_->at(vehicle).last_output;
}
Eigen::Vector3d World::wind_force_W_N(int vehicle) const {
  return impl_->at(vehicle).last_wind_W_N;
}
const QuadrotorParams& World::vehicle_params(int vehicle) const {
  return impl_->at(vehicle).params;
}
const Autopilot& World::autopilot(int vehicle) const { return impl_->at(vehicle).autopilot; }
std::int64_t World::refused_steps(int vehicle) const { return impl_->at(vehicle).refused_steps; }
std::int64_t World::bullet_internal_steps() const { return impl_->bullet_steps; }

}  // namespace skein::sim
