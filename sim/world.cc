#include "sim/world.h"

// Bullet stays in this file: sim/ links it PRIVATE and no public header includes it.
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>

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

// Collision filter groups of a solid world (a world that is not solid adds its vehicles with
// group 1 and mask 0: the broadphase never pairs them).
constexpr int kVehicleGroup = 1 << 6;
constexpr int kObstacleGroup = 1 << 7;
constexpr int kGroundGroup = 1 << 8;

// Contact materials of a solid world: no bounce; a wreck slides and comes to rest (the rolling
// friction keeps a sphere from rolling away on the ground for ever).
constexpr double kVehicleFriction = 0.8;
constexpr double kVehicleRollingFriction = 0.1;
constexpr double kObstacleFriction = 0.5;
constexpr double kGroundFriction = 1.0;

struct StaticBody {
  std::unique_ptr<btTriangleMesh>
      triangles;  // a concave body's data (before its shape: outlives it)
  std::unique_ptr<btCollisionShape> shape;
  std::unique_ptr<btRigidBody> body;
};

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
  bool motors_stopped = false;
  // a rotor fault (set_rotor_thrust_factor): the share of k_f w^2 (and k_m w^2) the rotor delivers
  std::array<double, kRotorCount> rotor_thrust_factor{1.0, 1.0, 1.0, 1.0};
  // aerodynamic interaction (sim/aero.h), when switched on
  std::optional<DrydenTurbulence> turbulence{};
  Eigen::Vector3d last_downwash_W_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_turbulence_wind_W_mps = Eigen::Vector3d::Zero();
};

}  // namespace

const char* to_string(ContactBody body) {
  switch (body) {
    case ContactBody::vehicle:
      return "vehicle";
    case ContactBody::obstacle:
      return "obstacle";
    case ContactBody::ground:
      return "ground";
  }
  return "unknown";
}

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
  validate(p.downwash);
  validate(p.ground_effect);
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
  std::vector<StaticBody> obstacles;
  std::optional<StaticBody> ground;
  std::vector<Contact> contacts;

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
    for (auto& o : obstacles) world->removeRigidBody(o.body.get());
    if (ground) world->removeRigidBody(ground->body.get());
    vehicles.clear();
    obstacles.clear();
    ground.reset();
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

  // Downwash on vehicle `self` from every vehicle above it (sim/aero.h), from the poses at the
  // start of the step (nobody has moved yet: Bullet steps after every vehicle is driven). A
  // vehicle whose motors are stopped has no wake.
  Eigen::Vector3d downwash_on(const Vehicle& self) const {
    const Eigen::Vector3d p = from_bt(self.body->getWorldTransform().getOrigin());
    double fz = 0.0;
    for (const auto& other : vehicles) {
      if (other.get() == &self || other->motors_stopped) continue;
      fz += downwash_force_z_N(params.downwash, other->params.rotor_radius_m, p,
                               from_bt(other->body->getWorldTransform().getOrigin()));
    }
    return Eigen::Vector3d(0.0, 0.0, fz);
  }

  // autopilot -> motor lag -> forces and torques on the body (Bullet integrates them afterwards)
  void drive(Vehicle& v) {
    if (v.motors_stopped) {
      v.last_output = AutopilotOutput{};  // every rotor commanded to 0: the motors spin down
    } else {
      const VehicleState s = state_of(v);
      v.last_output = v.autopilot.update(s, v.setpoint);
      if (v.last_output.status == AutopilotStatus::refused_nan) ++v.refused_steps;
    }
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
    const bool ground_effect = params.ground_effect.enabled;
    for (int i = 0; i < kRotorCount; ++i) {
      // a damaged rotor delivers a share of its thrust and drag torque (× 1.0 exactly when healthy)
      const double w2 = v.rotor_speed_radps[i] * v.rotor_speed_radps[i] * v.rotor_thrust_factor[i];
      const btVector3 hub_W = R * to_bt(v.rotor_B_m[i]);
      double thrust = kf * w2;
      if (ground_effect) {
        // Cheeseman-Bennett on this rotor: its hub's height above the ground plane
        const double hub_z = v.body->getWorldTransform().getOrigin().z() + hub_W.z();
        thrust *= ground_effect_factor(params.ground_effect, v.params.rotor_radius_m,
                                       hub_z - params.ground_effect.ground_z_m);
      }
      // thrust at the rotor hub (rel. position in W axes), so the arm torque comes from Bullet
      v.body->applyForce(z_W * thrust, hub_W);
      yaw_torque_B -= rotor_spin_direction(i) * km * w2;
    }
    v.body->applyTorque(z_W * yaw_torque_B);
    // linear aerodynamic drag in body axes, F_B = -diag(c) v_B
    const btVector3 v_B = R.transpose() * v.body->getLinearVelocity();
    const Eigen::Vector3d drag_B = -v.params.linear_drag_B_Nspmps.cwiseProduct(from_bt(v_B));
    v.body->applyCentralForce(R * to_bt(drag_B));
    v.body->applyCentralForce(to_bt(v.last_wind_W_N));
    if (v.turbulence) {
      // the drag of the moving air: the same body-axis law as the drag above, on the air's velocity
      v.turbulence->step();
      v.last_turbulence_wind_W_mps = v.turbulence->wind_W_mps();
      const btVector3 w_B = R.transpose() * to_bt(v.last_turbulence_wind_W_mps);
      const Eigen::Vector3d f_B = v.params.linear_drag_B_Nspmps.cwiseProduct(from_bt(w_B));
      v.body->applyCentralForce(R * to_bt(f_B));
    }
    if (params.downwash.enabled) v.body->applyCentralForce(to_bt(v.last_downwash_W_N));
  }

  // The touching pairs after a step: Bullet's persistent manifolds, whose points were found (and
  // their distances refreshed) at the start of the step and answered by the solver in it.
  void collect_contacts() {
    contacts.clear();
    const int n = dispatcher->getNumManifolds();
    for (int k = 0; k < n; ++k) {
      const btPersistentManifold* mf = dispatcher->getManifoldByIndexInternal(k);
      if (mf->getNumContacts() == 0) continue;
      double dmin = std::numeric_limits<double>::infinity(), impulse = 0.0;
      for (int p = 0; p < mf->getNumContacts(); ++p) {
        const btManifoldPoint& pt = mf->getContactPoint(p);
        dmin = std::min(dmin, static_cast<double>(pt.getDistance()));
        impulse += pt.getAppliedImpulse();
      }
      if (!(dmin < 0.0 || impulse > 0.0)) continue;  // near, but neither touching nor pushed
      const btCollisionObject* a = mf->getBody0();
      const btCollisionObject* b = mf->getBody1();
      if (a->getUserIndex2() != static_cast<int>(ContactBody::vehicle)) std::swap(a, b);
      if (a->getUserIndex2() != static_cast<int>(ContactBody::vehicle)) continue;  // static pair
      Contact c;
      c.vehicle = a->getUserIndex();
      c.other_kind = static_cast<ContactBody>(b->getUserIndex2());
      c.other = b->getUserIndex();
      if (c.other_kind == ContactBody::vehicle && c.other < c.vehicle)
        std::swap(c.vehicle, c.other);
      c.distance_m = dmin;
      c.impulse_Ns = impulse;
      contacts.push_back(c);
    }
    // the manifolds' order is the pair cache's: sort for a documented, stable order
    std::sort(contacts.begin(), contacts.end(), [](const Contact& x, const Contact& y) {
      return std::tie(x.vehicle, x.other_kind, x.other) <
             std::tie(y.vehicle, y.other_kind, y.other);
    });
  }

  void add_static(StaticBody&& sb, const btTransform& X_WB, int group, ContactBody kind, int index,
                  double friction) {
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, sb.shape.get());
    info.m_startWorldTransform = X_WB;
    info.m_friction = friction;
    sb.body = std::make_unique<btRigidBody>(info);
    sb.body->setUserIndex(index);
    sb.body->setUserIndex2(static_cast<int>(kind));
    world->addRigidBody(sb.body.get(), group, kVehicleGroup);
    if (kind == ContactBody::ground)
      ground = std::move(sb);
    else
      obstacles.push_back(std::move(sb));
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
                       const Eigen::Vector3d& position_W_m, double yaw, const WindParams& wind,
                       double collision_radius_m) {
  validate(vehicle);
  validate(autopilot);
  validate(wind);
  if (!position_W_m.allFinite() || !std::isfinite(yaw)) {
    throw std::invalid_argument("sim::World::add_vehicle: position_W_m and yaw_rad must be finite");
  }
  if (!std::isfinite(collision_radius_m) || collision_radius_m < 0.0) {
    std::ostringstream s;
    s << "sim::World::add_vehicle: collision_radius_m = " << collision_radius_m
      << ": must be finite and >= 0 (0: the bounding radius)";
    throw std::invalid_argument(s.str());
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
  if (wind.turbulence.enabled) {
    // its own stream, decorrelated from the bounded wind's (which keeps its seeds as before)
    v->turbulence.emplace(
        wind.turbulence, dt,
        mix_seed(impl_->params.seed ^ 0xD2D2'7E5B'0A3C'1F97ull, static_cast<std::uint64_t>(index)));
  }
  for (int i = 0; i < kRotorCount; ++i) v->rotor_B_m[i] = rotor_position_B_m(vehicle, i);
  v->rotor_speed_radps.fill(hover_rotor_speed_radps(vehicle, g));

  // Solid world: the sphere is the vehicle's collision body (the FCL sphere when the caller passes
  // its radius). Otherwise it only gives the body an AABB: the mask 0 below means no pair is ever
  // formed, so there is no collision response.
  v->shape = std::make_unique<btSphereShape>(collision_radius_m > 0.0 ? collision_radius_m
                                                                      : bounding_radius_m(vehicle));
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
  v->body->setUserIndex(index);
  v->body->setUserIndex2(static_cast<int>(ContactBody::vehicle));
  if (impl_->params.solid) {
    v->body->setFriction(kVehicleFriction);
    v->body->setRollingFriction(kVehicleRollingFriction);
    v->body->setSpinningFriction(kVehicleRollingFriction);
    impl_->world->addRigidBody(v->body.get(), kVehicleGroup,
                               kVehicleGroup | kObstacleGroup | kGroundGroup);
  } else {
    impl_->world->addRigidBody(v->body.get(), /*group=*/1, /*mask=*/0);
  }
  impl_->vehicles.push_back(std::move(v));
  return index;
}

int World::add_obstacle(const std::vector<Eigen::Vector3d>& vertices_W_m) {
  if (vertices_W_m.size() < 4) {
    throw std::invalid_argument("sim::World::add_obstacle: " + std::to_string(vertices_W_m.size()) +
                                " vertices; a convex obstacle needs at least 4");
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < vertices_W_m.size(); ++k) {
    if (!vertices_W_m[k].allFinite()) {
      throw std::invalid_argument("sim::World::add_obstacle: vertex " + std::to_string(k) +
                                  " is not finite");
    }
    centroid += vertices_W_m[k];
  }
  centroid /= static_cast<double>(vertices_W_m.size());
  // the hull about its centroid (Bullet's GJK works in the shape's frame), no margin: the body is
  // exactly the polytope that FCL and the controller use
  auto hull = std::make_unique<btConvexHullShape>();
  for (const auto& p : vertices_W_m) hull->addPoint(to_bt(p - centroid), false);
  hull->recalcLocalAabb();
  hull->setMargin(0.0);
  btTransform X_WB;
  X_WB.setIdentity();
  X_WB.setOrigin(to_bt(centroid));
  const int index = static_cast<int>(impl_->obstacles.size());
  StaticBody sb;
  sb.shape = std::move(hull);
  impl_->add_static(std::move(sb), X_WB, kObstacleGroup, ContactBody::obstacle, index,
                    kObstacleFriction);
  return index;
}

int World::add_obstacle_mesh(const std::vector<Eigen::Vector3d>& vertices_W_m,
                             const std::vector<std::array<int, 3>>& triangles) {
  const std::string what = "sim::World::add_obstacle_mesh: ";
  if (triangles.empty()) throw std::invalid_argument(what + "no triangles");
  for (std::size_t k = 0; k < vertices_W_m.size(); ++k)
    if (!vertices_W_m[k].allFinite())
      throw std::invalid_argument(what + "vertex " + std::to_string(k) + " is not finite");
  auto mesh =
      std::make_unique<btTriangleMesh>(/*use32bitIndices=*/true, /*use4componentVertices=*/false);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int i : triangles[t])
      if (i < 0 || static_cast<std::size_t>(i) >= vertices_W_m.size())
        throw std::invalid_argument(what + "triangle " + std::to_string(t) + " names vertex " +
                                    std::to_string(i) + " of " +
                                    std::to_string(vertices_W_m.size()));
    mesh->addTriangle(to_bt(vertices_W_m[static_cast<std::size_t>(triangles[t][0])]),
                      to_bt(vertices_W_m[static_cast<std::size_t>(triangles[t][1])]),
                      to_bt(vertices_W_m[static_cast<std::size_t>(triangles[t][2])]),
                      /*removeDuplicateVertices=*/false);
  }
  auto shape =
      std::make_unique<btBvhTriangleMeshShape>(mesh.get(), /*useQuantizedAabbCompression=*/true);
  shape->setMargin(0.0);
  btTransform X_WB;
  X_WB.setIdentity();
  const int index = static_cast<int>(impl_->obstacles.size());
  StaticBody sb;
  sb.triangles = std::move(mesh);
  sb.shape = std::move(shape);
  impl_->add_static(std::move(sb), X_WB, kObstacleGroup, ContactBody::obstacle, index,
                    kObstacleFriction);
  return index;
}

void World::add_ground(double z_m) {
  if (impl_->ground) throw std::logic_error("sim::World::add_ground: the world has a ground");
  if (!std::isfinite(z_m))
    throw std::invalid_argument("sim::World::add_ground: z_m must be finite");
  StaticBody sb;
  sb.shape = std::make_unique<btStaticPlaneShape>(btVector3(0.0, 0.0, 1.0), z_m);
  btTransform X;
  X.setIdentity();
  impl_->add_static(std::move(sb), X, kGroundGroup, ContactBody::ground, -1, kGroundFriction);
}

int World::obstacle_count() const { return static_cast<int>(impl_->obstacles.size()); }
bool World::has_ground() const { return impl_->ground.has_value(); }

void World::stop_motors(int vehicle) { impl_->at(vehicle).motors_stopped = true; }
bool World::motors_stopped(int vehicle) const { return impl_->at(vehicle).motors_stopped; }
void World::set_rotor_thrust_factor(int vehicle, int rotor, double factor) {
  Vehicle& v = impl_->at(vehicle);
  if (rotor < 0 || rotor >= kRotorCount)
    throw std::out_of_range("World::set_rotor_thrust_factor: rotor " + std::to_string(rotor) +
                            " out of range [0, " + std::to_string(kRotorCount) + ")");
  if (!(factor >= 0.0 && factor <= 1.0)) {
    std::ostringstream s;
    s << "World::set_rotor_thrust_factor: factor = " << factor << ": must be in [0, 1]";
    throw std::invalid_argument(s.str());
  }
  v.rotor_thrust_factor[static_cast<std::size_t>(rotor)] = factor;
}
double World::rotor_thrust_factor(int vehicle, int rotor) const {
  if (rotor < 0 || rotor >= kRotorCount)
    throw std::out_of_range("World::rotor_thrust_factor: rotor " + std::to_string(rotor) +
                            " out of range [0, " + std::to_string(kRotorCount) + ")");
  return impl_->at(vehicle).rotor_thrust_factor[static_cast<std::size_t>(rotor)];
}
const std::vector<Contact>& World::contacts() const { return impl_->contacts; }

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
  // the downwash from the poses at the start of the step, for all before anyone is driven
  if (impl_->params.downwash.enabled)
    for (auto& v : impl_->vehicles) v->last_downwash_W_N = impl_->downwash_on(*v);
  for (auto& v : impl_->vehicles) impl_->drive(*v);
  // maxSubSteps = 0: Bullet takes exactly one internal step of physics_step_s (no accumulator,
  // no interpolation), then clears the applied forces.
  impl_->bullet_steps += impl_->world->stepSimulation(impl_->params.physics_step_s, 0);
  ++impl_->steps;
  if (impl_->params.solid) impl_->collect_contacts();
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
Eigen::Vector3d World::downwash_force_W_N(int vehicle) const {
  return impl_->at(vehicle).last_downwash_W_N;
}
Eigen::Vector3d World::turbulence_wind_W_mps(int vehicle) const {
  return impl_->at(vehicle).last_turbulence_wind_W_mps;
}
const QuadrotorParams& World::vehicle_params(int vehicle) const {
  return impl_->at(vehicle).params;
}
const Autopilot& World::autopilot(int vehicle) const { return impl_->at(vehicle).autopilot; }
std::int64_t World::refused_steps(int vehicle) const { return impl_->at(vehicle).refused_steps; }
std::int64_t World::bullet_internal_steps() const { return impl_->bullet_steps; }

}  // namespace skein::sim
