// The co-simulation loop: set-up of the world, the ground truth and the controller, then physics
// steps and controller ticks (cosim.h). Metrics and the renderer's scene are in their own rooms
// (cosim_impl.h).
#include "cosim/cosim.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "cosim/cosim_impl.h"
#include "cosim/run.h"
#include "geometry/line_of_sight.h"
#include "sim/disturbance.h"

namespace skein::cosim {

const char* to_string(RunEventKind kind) {
  switch (kind) {
    case RunEventKind::collision:
      return "collision";
    case RunEventKind::infeasible:
      return "infeasible";
    case RunEventKind::fallback:
      return "fallback";
    case RunEventKind::popup_detected:
      return "popup_detected";
    case RunEventKind::popup_relaxed:
      return "popup_relaxed";
    case RunEventKind::candidate_used:
      return "candidate_used";
    case RunEventKind::task:
      return "task";
    case RunEventKind::target_reached:
      return "target_reached";
    case RunEventKind::notice:
      return "notice";
    case RunEventKind::crash:
      return "crash";
    case RunEventKind::vehicle_lost:
      return "vehicle_lost";
    case RunEventKind::fault:
      return "fault";
  }
  return "unknown";
}

const char* to_string(CollisionWith with) {
  switch (with) {
    case CollisionWith::none:
      return "none";
    case CollisionWith::obstacle:
      return "obstacle";
    case CollisionWith::vehicle:
      return "vehicle";
    case CollisionWith::ground:
      return "ground";
  }
  return "unknown";
}

void TrajectoryHasher::add(const sim::VehicleState& s) {
  double v[10] = {s.position_W_m.x(),  s.position_W_m.y(),   s.position_W_m.z(),
                  s.q_WB.w(),          s.q_WB.x(),           s.q_WB.y(),
                  s.q_WB.z(),          s.velocity_W_mps.x(), s.velocity_W_mps.y(),
                  s.velocity_W_mps.z()};
  unsigned char bytes[sizeof(v)];
  std::memcpy(bytes, v, sizeof(v));
  for (unsigned char b : bytes) {
    h ^= b;
    h *= 1099511628211ULL;
  }
}

std::string TrajectoryHasher::hex() const {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

RunEventKind run_event_kind(controller::ControllerEventKind k) {
  using K = controller::ControllerEventKind;
  switch (k) {
    case K::infeasible:
      return RunEventKind::infeasible;
    case K::fallback:
      return RunEventKind::fallback;
    case K::popup_detected:
      return RunEventKind::popup_detected;
    case K::popup_relaxed:
      return RunEventKind::popup_relaxed;
    case K::candidate_used:
      return RunEventKind::candidate_used;
    case K::task:
      return RunEventKind::task;
    case K::vehicle_lost:
      return RunEventKind::vehicle_lost;
  }
  return RunEventKind::notice;
}

}  // namespace

CoSimulation::Impl::Impl(const Scenario& s)
    : sc(s),
      world(sim::WorldParams{s.physics_step_s, 9.81, s.disturbances.seed,
                             s.obstacle_mode == ObstacleMode::solid, s.aero.downwash,
                             s.aero.ground_effect}) {
  dims = sc.dims;
  n = static_cast<int>(sc.vehicles.size());
  solid = sc.obstacle_mode == ObstacleMode::solid;
  crashed.assign(static_cast<std::size_t>(n), false);
  snapshot_times_s = snapshot_times(sc);
  // the run's RNG for position kicks: seeded from the scenario's seed only (determinism)
  rng.seed(sc.disturbances.seed * 0x9E3779B97F4A7C15ULL + 0x5EED);
  sim::WindParams wind;
  wind.max_force_N = sc.disturbances.wind.max_force_N;
  wind.correlation_time_s = sc.disturbances.wind.correlation_time_s;
  wind.turbulence = sc.disturbances.wind.turbulence;
  // the Bullet sphere is the FCL sphere (radius_m): a crash and an FCL collision are about one body
  for (const auto& v : sc.vehicles) {
    world.add_vehicle(v.quadrotor, v.autopilot, v.position_m, v.yaw_rad, wind, v.radius_m);
    commands_W.push_back(v.position_m);
  }
  // FCL ground truth: obstacles as world-frame polytopes, vehicles as spheres
  std::vector<geometry::VehicleShape> shapes;
  for (const auto& v : sc.vehicles) {
    geometry::VehicleShape vs;
    vs.radius_m = v.radius_m;
    shapes.push_back(vs);
  }
  for (const auto& o : sc.obstacles) {
    if (!o.polytope_W) throw std::invalid_argument("obstacle '" + o.name + "': mesh not loaded");
    obstacles_W.push_back(*o.polytope_W);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
                    hi = -lo;
    for (const auto& v : obstacles_W.back().vertices()) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    obstacle_boxes_W.emplace_back(lo, hi);
  }
  // solid world: every obstacle a static body, the very polytope FCL and the controller use (a
  // pop-up too: it is there whether or not the controller knows it yet), and the ground
  if (solid) {
    for (const auto& P : obstacles_W) world.add_obstacle(P.vertices());
    world.add_ground(kGroundZ_m);
  }
  geometry::GroundTruthOptions go;
  go.clearance_cutoff_m = std::max(1.0, 2 * sc.controller.d_safe_m);
  gt = std::make_unique<geometry::GroundTruth>(obstacles_W, shapes, go);
  popup_detected.assign(sc.obstacles.size(), false);
  init_targets();
  trails.assign(static_cast<std::size_t>(n), {});
  framing = compute_framing();

  // the controller, from the scenario's own controller configuration
  std::vector<controller::ObstacleSpec> os;
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i)
    os.push_back(controller::obstacle_from_polytope(
        sc.obstacles[i].name, obstacles_W[i], dims, sc.obstacles[i].known_in_advance, sc.altitude_m,
        sc.planar_band_half_height_m(), sc.controller.bevel_faces));
  const std::vector<geometry::ConvexPolytope>* obs = &obstacles_W;
  const int d = dims;
  const double alt = sc.altitude_m;
  auto los = [obs, d, alt](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    Eigen::Vector3d pa(a(0), a(1), d == 3 ? a(2) : alt), pb(b(0), b(1), d == 3 ? b(2) : alt);
    return geometry::line_of_sight(pa, pb, *obs);
  };
  try {
    ctrl = std::make_unique<controller::FormationController>(sc.controller,
                                                             sc.controller_vehicles(), os, los);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(sc.file.string() +
                                ": the controller refused the scenario: " + e.what());
  }
  setup_faults();
  std::vector<controller::VehicleMeasurement> meas;
  for (const auto& s0 : world.states()) meas.push_back({measured_x(s0)});
  try {
    ctrl->check_initial_state(meas);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(sc.file.string() +
                                ": the controller refused the initial state: " + e.what());
  }
}

void CoSimulation::Impl::add_event(RunEventKind kind, int vehicle, const std::string& detail,
                                   int other) {
  RunEvent e;
  e.physics_step = step;
  e.time_s = now_s();
  e.kind = kind;
  e.vehicle = vehicle;
  e.other = other;
  e.detail = detail;
  events.push_back(e);
}

Eigen::VectorXd CoSimulation::Impl::measured_x(const sim::VehicleState& s) const {
  Eigen::VectorXd x(2 * dims);
  x.head(dims) = s.position_W_m.head(dims);
  x.tail(dims) = s.velocity_W_mps.head(dims);
  return x;
}

void CoSimulation::Impl::set_command(int i, const Eigen::VectorXd& u, int64_t tick) {
  Eigen::Vector3d c(u(0), u(1), dims == 3 ? u(2) : sc.altitude_m);
  commands_W[static_cast<std::size_t>(i)] = c;
  sim::Setpoint sp;
  sp.position_W_m = c;
  sp.yaw_rad = sc.vehicles[static_cast<std::size_t>(i)].yaw_rad;
  world.set_setpoint(i, sp);
  commands_log.push_back({tick, i, c});
}

// Faults (docs/cosim.md "Faults"). Entry k draws from its own stream, seeded from the scenario's
// seed and k only: adding a fault changes neither the kicks nor another entry's draws.
void CoSimulation::Impl::setup_faults() {
  for (std::size_t k = 0; k < sc.faults.size(); ++k) {
    const FaultConfig& f = sc.faults[k];
    // the loader validated these; a Scenario built by hand is refused here, before the first step
    // (inside the loop nothing throws)
    auto refuse = [&](const std::string& what) {
      throw std::invalid_argument(sc.file.string() + ": faults[" + std::to_string(k) + "] (" +
                                  to_string(f.kind) + "): " + what);
    };
    for (int v : f.vehicles)
      if (v < 0 || v >= n) refuse("vehicle index " + std::to_string(v) + " out of range");
    for (int v : f.receivers)
      if (v < 0 || v >= n) refuse("receiver index " + std::to_string(v) + " out of range");
    if (f.kind == FaultKind::rotor &&
        (f.vehicles.size() != 1 || f.rotor < 0 || f.rotor >= sim::kRotorCount ||
         !(f.factor >= 0.0 && f.factor <= 1.0)))
      refuse("needs one vehicle, a rotor 0.." + std::to_string(sim::kRotorCount - 1) +
             " and a factor in [0, 1]");
    if (!(f.probability >= 0.0 && f.probability <= 1.0)) refuse("probability must be in [0, 1]");
    if (f.delay_ticks < 0) refuse("delay_ticks must be >= 0");
    if (!f.position_m.allFinite() || !f.velocity_mps.allFinite() ||
        (f.kind == FaultKind::measurement_noise &&
         ((f.position_m.array() < 0).any() || (f.velocity_mps.array() < 0).any())))
      refuse("measurement bounds must be finite (and >= 0 for noise)");
    std::seed_seq seq{static_cast<uint32_t>(sc.disturbances.seed),
                      static_cast<uint32_t>(sc.disturbances.seed >> 32), 0xFA17u,
                      static_cast<uint32_t>(k)};
    fault_rng.emplace_back(seq);
    // a rotor fault happens with its probability, drawn once at set-up (always drawn)
    const double u = std::uniform_real_distribution<double>(0.0, 1.0)(fault_rng.back());
    rotor_fires.push_back(f.kind == FaultKind::rotor && u < f.probability);
    measurement_faults = measurement_faults || f.kind == FaultKind::measurement_noise ||
                         f.kind == FaultKind::measurement_bias;
    radio_faults = radio_faults || is_radio(f.kind);
  }
  // the radio: plans reach the other vehicles through the channel only when a radio fault exists
  // (without one the controller reads the latest broadcasts, as it always has)
  if (radio_faults)
    ctrl->set_plan_channel(
        [this](int sender, int receiver, int64_t tick) { return radio(sender, receiver, tick); });
}

void CoSimulation::Impl::apply_rotor_faults(int64_t tick) {
  for (std::size_t k = 0; k < sc.faults.size(); ++k) {
    const FaultConfig& f = sc.faults[k];
    if (f.kind != FaultKind::rotor || !rotor_fires[k]) continue;
    if (tick != f.start_tick && tick != f.end_tick) continue;
    const int i = f.vehicles.front();
    const std::string who = "'" + sc.vehicles[static_cast<std::size_t>(i)].name + "' rotor " +
                            std::to_string(f.rotor) + " (" + f.field + ")";
    if (tick == f.start_tick) {
      world.set_rotor_thrust_factor(i, f.rotor, f.factor);
      fault_metrics.rotor_failures.push_back({i, f.rotor, f.factor, now_s()});
      char buf[64];
      std::snprintf(buf, sizeof(buf), " at %g of its thrust", f.factor);
      add_event(RunEventKind::fault, i, who + buf);
    } else if (tick == f.end_tick) {
      world.set_rotor_thrust_factor(i, f.rotor, 1.0);
      add_event(RunEventKind::fault, i, who + " healthy again");
    }
  }
}

// What the controller measures: the true [p; v] plus the active biases and noises (FCL, the
// logs and the hash keep the true state). Noise is drawn for every vehicle an entry applies to,
// a wreck too, so the draws do not depend on crashes.
Eigen::VectorXd CoSimulation::Impl::faulty_measurement(int i, const sim::VehicleState& s,
                                                       int64_t tick) {
  Eigen::VectorXd x = measured_x(s);
  bool touched = false;
  for (std::size_t k = 0; k < sc.faults.size(); ++k) {
    const FaultConfig& f = sc.faults[k];
    if (!f.active_at(tick) || !f.applies_to(i)) continue;
    if (f.kind == FaultKind::measurement_bias) {
      x.head(dims) += f.position_m.head(dims);
      x.tail(dims) += f.velocity_mps.head(dims);
      touched = true;
    } else if (f.kind == FaultKind::measurement_noise) {
      const Eigen::Vector3d np = sim::draw_bounded_kick(fault_rng[k], f.position_m);
      const Eigen::Vector3d nv = sim::draw_bounded_kick(fault_rng[k], f.velocity_mps);
      x.head(dims) += np.head(dims);
      x.tail(dims) += nv.head(dims);
      touched = true;
    }
  }
  if (touched) ++fault_metrics.noisy_measurements;
  return x;
}

// The plan channel: every active radio fault of the link, in list order; a loss is drawn whenever
// its entry is active on the link (also when the plan is already lost), so draws do not depend on
// the other entries.
controller::PlanDelivery CoSimulation::Impl::radio(int sender, int receiver, int64_t tick) {
  controller::PlanDelivery dl;
  ++fault_metrics.link_sends;
  bool lost = false, cut = false;
  for (std::size_t k = 0; k < sc.faults.size(); ++k) {
    const FaultConfig& f = sc.faults[k];
    if (!is_radio(f.kind) || !f.active_at(tick) || !f.applies_to_link(sender, receiver)) continue;
    if (f.kind == FaultKind::radio_loss) {
      const double u = std::uniform_real_distribution<double>(0.0, 1.0)(fault_rng[k]);
      lost = lost || u < f.probability;
    } else if (f.kind == FaultKind::radio_range) {
      const auto& a = tick_states[static_cast<std::size_t>(sender)].position_W_m;
      const auto& b = tick_states[static_cast<std::size_t>(receiver)].position_W_m;
      cut = cut || (a - b).norm() > f.range_m;
    } else {
      dl.delay_ticks = std::max(dl.delay_ticks, f.delay_ticks);
    }
  }
  if (lost)
    ++fault_metrics.lost;
  else if (cut)
    ++fault_metrics.out_of_range;
  else if (dl.delay_ticks > 0)
    ++fault_metrics.delayed;
  dl.delivered = !lost && !cut;
  return dl;
}

// position kicks (w of eq. (21)), injected into x, y[, z] just before the tick's solves
void CoSimulation::Impl::apply_kicks(int64_t tick) {
  const auto& k = sc.disturbances.kicks;
  if (!(k.enabled && k.bound_m > 0 && tick >= k.start_tick &&
        (tick - k.start_tick) % k.every_ticks == 0))
    return;
  Eigen::Vector3d bound = Eigen::Vector3d::Zero();
  for (int a : k.axes) bound(a) = k.bound_m;
  for (int i = 0; i < n; ++i) {
    const auto& name = sc.vehicles[static_cast<std::size_t>(i)].name;
    if (!k.vehicles.empty() &&
        std::find(k.vehicles.begin(), k.vehicles.end(), name) == k.vehicles.end())
      continue;
    Eigen::Vector3d w = sim::draw_bounded_kick(rng, bound);
    // a wreck is not kicked (the kicks model the controller's disturbance); the draw is still
    // made, so the other vehicles' kicks are those of a run without the crash
    if (crashed[static_cast<std::size_t>(i)]) continue;
    if (!world.apply_position_kick(i, w)) {
      add_event(RunEventKind::notice, i, "position kick not finite; not applied");
      continue;
    }
    kicks_log.push_back({tick, i, w});
  }
}

// The controller's part of a tick, run at most once per tick (controller_commands() may run it
// before the tick's physics): unusable commands are refused here, in the order a run always had
// (notices, solves, then the controller's events); the usable ones wait for command_tick.
void CoSimulation::Impl::run_controller(int64_t tick) {
  if (controller_tick == tick) return;
  controller_tick = tick;
  pending_commands.clear();
  const std::vector<sim::VehicleState> states = world.states();
  std::vector<controller::VehicleMeasurement> meas;
  if (measurement_faults) {
    for (int i = 0; i < n; ++i)
      meas.push_back({faulty_measurement(i, states[static_cast<std::size_t>(i)], tick)});
  } else {
    for (const auto& s : states) meas.push_back({measured_x(s)});
  }
  if (radio_faults) tick_states = states;
  controller::TickOutput out = ctrl->on_tick(tick, meas);
  for (const auto& [i, u] : out.new_commands) {
    if (i < 0 || i >= n || u.size() != dims || !u.allFinite()) {
      add_event(RunEventKind::notice, i, "controller returned an unusable command; ignored");
      continue;
    }
    pending_commands.emplace_back(i, u);
  }
  for (const auto& s : out.solves) {
    SolveLogRow r;
    r.vehicle = s.vehicle;
    r.tick = s.tick;
    r.status = s.status;
    r.nodes = s.nodes;
    r.solve_time_s = s.solve_time_s;
    r.build_time_s = s.build_time_s;
    r.cost = s.cost;
    r.disjunctions = s.disjunctions;
    if (!solver::has_solution(s.status)) {
      ++infeasible_so_far;
      last_infeasible_note = "infeasible: " + std::to_string(infeasible_so_far);
    }
    solves.push_back(r);
  }
  for (const auto& e : out.events) {
    if (e.kind == controller::ControllerEventKind::popup_detected && e.obstacle >= 0 &&
        e.obstacle < static_cast<int>(popup_detected.size()))
      popup_detected[static_cast<std::size_t>(e.obstacle)] = true;
    add_event(run_event_kind(e.kind), e.vehicle, e.detail, e.obstacle);
  }
}

// The tick's commands become the autopilots' setpoints: the step API's when it gave some for this
// tick (the controller is then consulted only if controller_commands() asked it), else the
// controller's. An external command is logged only when it changes what the vehicle holds, so
// forwarding the controller's commands logs what the controller's own run logs.
void CoSimulation::Impl::command_tick(int64_t tick) {
  pre_step = world.states();  // the poses this step starts from, kicks included
  if (external_tick == tick) {
    ++external_ticks;
    for (int i = 0; i < n; ++i) {
      const Eigen::VectorXd& u = external_commands[static_cast<std::size_t>(i)];
      const Eigen::Vector3d c(u(0), u(1), dims == 3 ? u(2) : sc.altitude_m);
      if (c != commands_W[static_cast<std::size_t>(i)]) set_command(i, u, tick);
    }
  } else {
    run_controller(tick);
    for (const auto& [i, u] : pending_commands) set_command(i, u, tick);
  }
  pending_commands.clear();
}

void CoSimulation::Impl::start() {
  if (started) return;
  started = true;
  wall_start = std::chrono::steady_clock::now();
  cpu_start = std::clock();
  std::vector<sim::VehicleState> s0 = world.states();
  geometry::VehiclePoses poses;
  for (const auto& s : s0) poses.positions_W_m.push_back(s.position_W_m);
  gt->step(0, 0.0, poses, sc.physics_step_s);
  record_sample(s0);
  pre_step = s0;
  take_snapshots();
  frame();
}

// position kicks land just before the tick's controller measures (x⁺ = Ax + Bu + Dw)
void CoSimulation::Impl::prepare_tick() {
  if (step >= sc.total_steps || finished) return;
  start();
  if (step % sc.steps_per_tick != 0) return;
  const int64_t k = step / sc.steps_per_tick;
  if (prepared_tick == k) return;
  prepared_tick = k;
  apply_rotor_faults(k);
  apply_kicks(k);
}

void CoSimulation::Impl::require_boundary(const char* what) const {
  if (step >= sc.total_steps || finished) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), ": the run has ended (%s at t = %g s of duration_s %g s)",
                  step >= sc.total_steps ? "finished" : "stopped", now_s(), sc.duration_s);
    throw std::logic_error(what + std::string(buf));
  }
  if (step % sc.steps_per_tick != 0)
    throw std::logic_error(std::string(what) + ": inside tick " +
                           std::to_string(step / sc.steps_per_tick) + " (physics step " +
                           std::to_string(step) + "); finish it with step_tick() first");
}

void CoSimulation::Impl::record_collisions(const geometry::StepReport& rep) {
  for (const auto& c : rep.new_events) {
    const bool with_obstacle = c.pair.kind == geometry::PairKind::vehicle_obstacle;
    RunEvent e;
    e.physics_step = c.physics_step;
    e.time_s = c.time_s;
    e.kind = RunEventKind::collision;
    e.vehicle = c.pair.vehicle;
    e.other = c.pair.other;
    e.other_kind = with_obstacle ? CollisionWith::obstacle : CollisionWith::vehicle;
    e.depth_m = c.penetration_depth_m;
    e.detail = sc.vehicles[static_cast<std::size_t>(c.pair.vehicle)].name + " – " +
               (with_obstacle ? sc.obstacles[static_cast<std::size_t>(c.pair.other)].name
                              : sc.vehicles[static_cast<std::size_t>(c.pair.other)].name) +
               (c.between_steps ? " (between steps)" : "");
    events.push_back(e);
    ++collisions_so_far;
  }
}

// Bullet's contacts of the step just taken: the first contact of a vehicle still in the mission is
// its crash (docs/cosim.md "Crashes"). A vehicle–vehicle contact crashes both if both still fly; a
// flying vehicle touching a wreck crashes, the wreck has crashed already.
void CoSimulation::Impl::record_crashes() {
  for (const auto& c : world.contacts()) {
    switch (c.other_kind) {
      case sim::ContactBody::obstacle:
        crash(c.vehicle, c, CollisionWith::obstacle, c.other);
        break;
      case sim::ContactBody::ground:
        crash(c.vehicle, c, CollisionWith::ground, -1);
        break;
      case sim::ContactBody::vehicle:
        crash(c.vehicle, c, CollisionWith::vehicle, c.other);
        crash(c.other, c, CollisionWith::vehicle, c.vehicle);
        break;
    }
  }
}

void CoSimulation::Impl::crash(int i, const sim::Contact& c, CollisionWith with_kind, int with) {
  const auto iu = static_cast<std::size_t>(i);
  if (i < 0 || i >= n || crashed[iu]) return;
  crashed[iu] = true;
  // what FCL says of the pair at the pose Bullet found the contact at (the step's start)
  const sim::VehicleState& a = pre_step[iu];
  const Eigen::Matrix3d Ra = a.q_WB.toRotationMatrix();
  double clearance = 0.0;
  Eigen::Vector3d v_rel = a.velocity_W_mps;
  std::string what;
  if (with_kind == CollisionWith::obstacle) {
    clearance = gt->vehicle_obstacle_clearance(i, a.position_W_m, Ra, with);
    what = "obstacle '" + sc.obstacles[static_cast<std::size_t>(with)].name + "'";
  } else if (with_kind == CollisionWith::vehicle) {
    const sim::VehicleState& b = pre_step[static_cast<std::size_t>(with)];
    clearance = gt->vehicle_vehicle_clearance(i, a.position_W_m, Ra, with, b.position_W_m,
                                              b.q_WB.toRotationMatrix());
    v_rel -= b.velocity_W_mps;
    what = "vehicle '" + sc.vehicles[static_cast<std::size_t>(with)].name + "'";
  } else {
    clearance = a.position_W_m.z() - kGroundZ_m - sc.vehicles[iu].radius_m;
    what = "the ground";
  }
  CrashRecord r;
  r.vehicle = i;
  r.with_kind = with_kind;
  r.with = with;
  r.physics_step = step;
  r.time_s = now_s();
  r.relative_speed_mps = v_rel.norm();
  r.fcl_clearance_m = clearance;
  r.bullet_distance_m = c.distance_m;
  r.impulse_Ns = c.impulse_Ns;
  r.position_W_m = a.position_W_m;
  crashes.push_back(r);
  char buf[160];
  std::snprintf(buf, sizeof(buf),
                " at %.2f m/s (FCL clearance %.4f m): motors off, out of the mission",
                r.relative_speed_mps, clearance);
  RunEvent e;
  e.physics_step = step;
  e.time_s = r.time_s;
  e.kind = RunEventKind::crash;
  e.vehicle = i;
  e.other = with;
  e.other_kind = with_kind;
  e.depth_m = std::max(0.0, -clearance);
  e.relative_speed_mps = r.relative_speed_mps;
  e.fcl_clearance_m = clearance;
  e.detail = sc.vehicles[iu].name + " crashed into " + what + buf;
  events.push_back(e);
  // the vehicle is a wreck: no thrust, no commands, no plan, no more FCL pairs with obstacles
  world.stop_motors(i);
  ctrl->mark_lost(i);
  gt->retire_vehicle(i);
}

// the formation snapshots due by now (pre_step holds the current states)
void CoSimulation::Impl::take_snapshots() {
  while (next_snapshot < snapshot_times_s.size() &&
         now_s() >= snapshot_times_s[next_snapshot] - 1e-9) {
    snapshots.push_back(formation_snapshot(
        now_s(), pre_step, ctrl ? ctrl->formation() : std::vector<controller::FormationTree>{}));
    ++next_snapshot;
  }
}

void CoSimulation::Impl::frame() {
  if (!frame_hook) return;
  // frame k is due at the first step n with n·dt ≥ k/fps (integer schedule, no drift)
  while (static_cast<double>(step) * sc.physics_step_s * fps + 1e-9 >=
         static_cast<double>(next_frame)) {
    ++next_frame;
    frame_hook(make_snapshot());
  }
}

void CoSimulation::Impl::report_progress(bool force) {
  if (!progress) return;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const int decile = static_cast<int>(10 * step / std::max<int64_t>(1, sc.total_steps));
  if (!force && decile == last_progress_decile && wall - last_progress_wall < 5.0) return;
  last_progress_decile = decile;
  last_progress_wall = wall;
  char buf[256];
  const double t = now_s();
  std::string label = sc.name;
  if (!sc.variant.empty()) label += " [" + sc.variant + "]";
  std::snprintf(
      buf, sizeof(buf),
      "[skein] %s: %3.0f%%  t = %.1f / %.1f s  (%.1fx real time)  collisions %lld  infeasible %lld",
      label.c_str(),
      100.0 * static_cast<double>(step) / static_cast<double>(std::max<int64_t>(1, sc.total_steps)),
      t, sc.duration_s, wall > 0 ? t / wall : 0.0, static_cast<long long>(collisions_so_far),
      static_cast<long long>(infeasible_so_far));
  progress(buf);
}

bool CoSimulation::Impl::do_step() {
  if (step >= sc.total_steps || finished) return false;  // finished: the end, or stop()
  start();
  if (step % sc.steps_per_tick == 0) {
    prepare_tick();
    command_tick(step / sc.steps_per_tick);
  }
  world.step();
  ++step;
  std::vector<sim::VehicleState> states = world.states();
  for (const auto& s : states) hasher.add(s);
  geometry::VehiclePoses poses;
  for (const auto& s : states) poses.positions_W_m.push_back(s.position_W_m);
  geometry::StepReport rep = gt->step(step, now_s(), poses, sc.physics_step_s);
  if (rep.status == geometry::StepStatus::uncertified) ++uncertified_steps;
  if (rep.status == geometry::StepStatus::bad_input)
    add_event(RunEventKind::notice, -1, "ground truth refused non-finite poses");
  record_collisions(rep);
  if (solid) record_crashes();
  update_targets(states);
  if (step % sc.outputs.trajectory_every_steps == 0 || step == sc.total_steps)
    record_sample(states);
  pre_step = std::move(states);
  take_snapshots();
  frame();
  if (step < sc.total_steps) report_progress(false);
  if (step == sc.total_steps) finish();
  return step < sc.total_steps;
}

CoSimulation::CoSimulation(const Scenario& scenario) : impl_(std::make_unique<Impl>(scenario)) {}
CoSimulation::~CoSimulation() = default;

void CoSimulation::set_frame_hook(FrameHook hook, double fps) {
  impl_->frame_hook = std::move(hook);
  impl_->fps = fps;
}
void CoSimulation::set_progress_hook(ProgressHook hook) { impl_->progress = std::move(hook); }
bool CoSimulation::step() { return impl_->do_step(); }
const RunMetrics& CoSimulation::run() {
  while (impl_->do_step()) {
  }
  impl_->finish();
  return impl_->metrics;
}
void CoSimulation::stop() { impl_->finish(); }

void CoSimulation::prepare_tick() { impl_->prepare_tick(); }
bool CoSimulation::step_tick() {
  Impl& m = *impl_;
  if (m.step >= m.sc.total_steps || m.finished) return false;
  m.prepare_tick();
  do {
    m.do_step();
  } while (m.step < m.sc.total_steps && m.step % m.sc.steps_per_tick != 0);
  m.prepare_tick();
  return m.step < m.sc.total_steps;
}
bool CoSimulation::at_tick_boundary() const {
  return !done() && impl_->step % impl_->sc.steps_per_tick == 0;
}
int64_t CoSimulation::tick() const { return impl_->step / impl_->sc.steps_per_tick; }

std::vector<Eigen::VectorXd> CoSimulation::controller_commands() {
  Impl& m = *impl_;
  m.require_boundary("controller_commands");
  m.prepare_tick();
  m.run_controller(m.step / m.sc.steps_per_tick);
  std::vector<Eigen::VectorXd> out;
  for (const auto& c : m.commands_W) out.push_back(c.head(m.dims));
  for (const auto& [i, u] : m.pending_commands) out[static_cast<std::size_t>(i)] = u;
  return out;
}

void CoSimulation::set_external_commands(const std::vector<Eigen::VectorXd>& commands) {
  Impl& m = *impl_;
  m.require_boundary("set_commands");
  if (static_cast<int>(commands.size()) != m.n)
    throw std::invalid_argument("set_commands: " + std::to_string(commands.size()) +
                                " commands for " + std::to_string(m.n) + " vehicles");
  auto who = [&m](int i) {
    return "set_commands: vehicle " + std::to_string(i) + " (" +
           m.sc.vehicles[static_cast<std::size_t>(i)].name + ")";
  };
  for (int i = 0; i < m.n; ++i) {
    const Eigen::VectorXd& u = commands[static_cast<std::size_t>(i)];
    if (u.size() != m.dims)
      throw std::invalid_argument(who(i) + ": " + std::to_string(u.size()) +
                                  " coordinates, the scenario has dims " + std::to_string(m.dims));
    if (!u.allFinite()) {
      std::ostringstream o;
      o << who(i) << ": command (";
      for (Eigen::Index a = 0; a < u.size(); ++a) o << (a ? ", " : "") << u(a);
      o << ") is not finite";
      throw std::invalid_argument(o.str());
    }
  }
  m.prepare_tick();
  m.external_commands = commands;
  m.external_tick = m.step / m.sc.steps_per_tick;
}

int64_t CoSimulation::external_command_ticks() const { return impl_->external_ticks; }
std::string CoSimulation::trajectory_hash() const { return impl_->hasher.hex(); }

Clearances CoSimulation::clearances() const {
  const Impl& m = *impl_;
  const std::vector<sim::VehicleState> st = m.world.states();
  const int no = static_cast<int>(m.obstacles_W.size());
  Clearances c;
  c.vehicle_obstacle_m.resize(m.n, no);
  c.vehicle_vehicle_m.setConstant(m.n, m.n, std::numeric_limits<double>::infinity());
  // identity attitudes, as the run's ground truth evaluates the vehicles (spheres)
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (int i = 0; i < m.n; ++i) {
    const Eigen::Vector3d& p = st[static_cast<std::size_t>(i)].position_W_m;
    for (int o = 0; o < no; ++o)
      c.vehicle_obstacle_m(i, o) = m.gt->vehicle_obstacle_clearance(i, p, I, o);
    for (int j = i + 1; j < m.n; ++j) {
      const double d = m.gt->vehicle_vehicle_clearance(
          i, p, I, j, st[static_cast<std::size_t>(j)].position_W_m, I);
      c.vehicle_vehicle_m(i, j) = c.vehicle_vehicle_m(j, i) = d;
    }
  }
  return c;
}
bool CoSimulation::done() const { return impl_->step >= impl_->sc.total_steps || impl_->finished; }
int64_t CoSimulation::physics_step() const { return impl_->step; }
double CoSimulation::time_s() const { return impl_->now_s(); }
const Scenario& CoSimulation::scenario() const { return impl_->sc; }
const RunMetrics& CoSimulation::metrics() const { return impl_->metrics; }
const std::vector<TrajectorySample>& CoSimulation::trajectory() const { return impl_->trajectory; }
const std::vector<RunEvent>& CoSimulation::events() const { return impl_->events; }
const std::vector<SolveLogRow>& CoSimulation::solves() const { return impl_->solves; }
const std::vector<CommandLogRow>& CoSimulation::commands() const { return impl_->commands_log; }
const std::vector<KickLogRow>& CoSimulation::kicks() const { return impl_->kicks_log; }
const std::vector<ClearanceLogRow>& CoSimulation::clearance_log() const {
  return impl_->clearance_log;
}
render::SceneSnapshot CoSimulation::snapshot() const { return impl_->make_snapshot(); }
std::vector<std::shared_ptr<const geometry::TriangleMesh>> CoSimulation::obstacle_meshes() const {
  std::vector<std::shared_ptr<const geometry::TriangleMesh>> out;
  for (const auto& o : impl_->sc.obstacles) out.push_back(o.mesh_B);
  return out;
}
std::vector<Eigen::Vector3d> CoSimulation::all_targets_m() const { return impl_->sc.targets_m; }
std::vector<sim::VehicleState> CoSimulation::states() const { return impl_->world.states(); }
const std::vector<render::FigureSnapshot>& CoSimulation::figure_snapshots() const {
  return impl_->snapshots;
}
std::vector<controller::FormationTree> CoSimulation::formation() const {
  return impl_->ctrl ? impl_->ctrl->formation() : std::vector<controller::FormationTree>{};
}

std::vector<TighteningFigures> CoSimulation::tightening() {
  std::vector<TighteningFigures> out;
  for (const auto& r : impl_->ctrl->robustness()) {
    TighteningFigures f;
    f.vehicle = impl_->sc.vehicles[static_cast<std::size_t>(r.vehicle)].name;
    for (auto t : r.step_ticks)
      f.step_s.push_back(static_cast<double>(t) * impl_->sc.controller.tick_s);
    f.position_margin_m = r.position_margin_m;
    f.d_safe_tightened_m = r.d_safe_tightened_m;
    out.push_back(f);
  }
  return out;
}

std::vector<std::string> CoSimulation::robustness_lines() {
  std::vector<std::string> out;
  for (const auto& r : impl_->ctrl->robustness()) {
    std::ostringstream o;
    o << impl_->sc.vehicles[static_cast<std::size_t>(r.vehicle)].name << ": steps";
    for (auto t : r.step_ticks)
      o << " " << static_cast<double>(t) * impl_->sc.controller.tick_s << " s";
    o << "; position margins m_t (t = 0..N)";
    for (double m : r.position_margin_m) o << " " << m;
    o << " m; tightened d_safe " << r.d_safe_tightened_m << " m; spectral radius A+BK "
      << r.nominal_spectral_radius << ", worst over the uncertainty " << r.worst_spectral_radius
      << (r.schur_all_vertices ? " (Schur)" : " (NOT Schur)") << "; hold terminal set "
      << (r.terminal_set_nonempty ? "non-empty" : "EMPTY") << ", hover box b "
      << r.terminal_hold_radius_m << " m";
    if (r.terminal_hold_radius_min_m > 0)
      o << " (smallest with a set " << r.terminal_hold_radius_min_m << " m, + 0.1 m)";
    out.push_back(o.str());
  }
  return out;
}

}  // namespace skein::cosim
