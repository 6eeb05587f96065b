// The co-simulation loop: set-up of the world, the ground truth and the controller, then physics
// steps and controller ticks (cosim.h). Crashes, the step API, metrics and the renderer's scene
// are in their own rooms, the faults and the logs are parts of their own (cosim_impl.h).
#include "cosim/cosim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <stdexcept>

#include "controller/formation_tree.h"
#include "controller/terminal_ingredients.h"
#include "controller/tightening.h"
#include "core/input_error.h"
#include "cosim/cosim_impl.h"
#include "cosim/run.h"
#include "geometry/line_of_sight.h"
#include "sim/disturbance.h"

namespace skein::cosim {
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
    case K::plan_aborted:
      return RunEventKind::plan_aborted;
  }
  return RunEventKind::notice;
}

// When the hover guarantee is refused: the largest kick bound w̄ whose hover box fits the file's
// tightest spacing (the start gaps and the groups' spacings, ∞-norm), with everything else of W
// (kick timing, residual, lag state, tube) as the file has it — "what w̄ would work"
// (robust_design.md §9.5). Bisection on w̄ over hover_terminal, 0.005 m.
std::string w_bar_hint(const Scenario& sc) {
  const auto& c = sc.controller;
  if (!c.robust || !c.terminal_hold_set || sc.vehicles.empty()) return "";
  double spacing = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < sc.vehicles.size(); ++i)
    for (std::size_t j = i + 1; j < sc.vehicles.size(); ++j)
      spacing = std::min(spacing, (sc.vehicles[i].position_m - sc.vehicles[j].position_m)
                                      .head(sc.dims)
                                      .cwiseAbs()
                                      .maxCoeff());
  try {
    // every slot's distance to its parent (the formation trees the controller flies)
    for (const auto& g : c.groups) {
      const controller::FormationTree t =
          controller::build_formation_tree(g, sc.dims, static_cast<int>(sc.vehicles.size()));
      for (int v : t.members)
        if (t.parent_of(v) >= 0)
          spacing = std::min(spacing, t.separation_of(v).cwiseAbs().maxCoeff());
    }
    if (!std::isfinite(spacing)) return "";
    const controller::AutopilotModel& m = sc.vehicles.front().controller.model;
    const std::vector<int64_t> st = c.update_sequence.step_ticks(0, 0, 1, c.scheme);
    if (st.empty()) return "";
    const controller::LinearModel step =
        controller::discretize(m, static_cast<double>(st[0]) * c.tick_s);
    auto box = [&](double w) {
      const controller::BoxDisturbance W = controller::kick_residual_disturbance(
          m, c.tick_s, w, sc.robust_w.kick_lag_ticks, sc.robust_w.residual_p_m,
          sc.robust_w.residual_v_mps, sc.robust_w.residual_a_mps2);
      const controller::HoverTerminal h =
          controller::hover_terminal(m, step, c.limits, W, c.horizon, c.terminal_hold_radius_m);
      return h.exists ? h.box_m : std::numeric_limits<double>::infinity();
    };
    auto fits = [&](double w) { return c.d_safe_m + 2.0 * box(w) <= spacing + 1e-9; };
    char buf[320];
    if (!fits(0.0)) {
      const double b0 = box(0.0);
      std::snprintf(buf, sizeof(buf),
                    "; no kick bound fits the tightest spacing %g m: without kicks the residual "
                    "alone needs b = %.3g m (d_safe + 2b = %.3g m)",
                    spacing, b0, c.d_safe_m + 2.0 * b0);
      return buf;
    }
    double lo = 0.0, hi = sc.robust_w.w_bar_m;
    if (hi <= 0.0 || fits(hi)) return "";  // refused for another reason (an obstacle, a target)
    while (hi - lo > 0.005) {
      const double mid = 0.5 * (lo + hi);
      (fits(mid) ? lo : hi) = mid;
    }
    std::snprintf(
        buf, sizeof(buf),
        "; at the tightest spacing %g m the largest w_bar_m that fits is %.3g m (b = %.3g m)",
        spacing, lo, box(lo));
    return buf;
  } catch (const std::exception&) {
    return "";
  }
}

}  // namespace

CoSimulation::Impl::Impl(const Scenario& s)
    : sc(s),
      // by name: a field inserted into WorldParams takes its default, it cannot shift the others
      world(sim::WorldParams{.physics_step_s = s.physics_step_s,
                             .gravity_mps2 = 9.81,
                             .seed = s.disturbances.seed,
                             .solid = s.obstacle_mode == ObstacleMode::solid,
                             .downwash = s.aero.downwash,
                             .ground_effect = s.aero.ground_effect}) {
  dims = sc.dims;
  n = static_cast<int>(sc.vehicles.size());
  solid = sc.obstacle_mode == ObstacleMode::solid;
  crashed.assign(static_cast<std::size_t>(n), false);
  figure.times_s = snapshot_times(sc);
  // the run's RNG for position kicks: seeded from the scenario's seed only (determinism)
  rng.seed(sc.disturbances.seed * 0x9E3779B97F4A7C15ULL + 0x5EED);
  // the Bullet sphere is the FCL sphere (radius_m): a crash and an FCL collision are about one body
  for (const auto& v : sc.vehicles) {
    world.add_vehicle(v.quadrotor, v.autopilot, v.position_m, v.yaw_rad, sc.disturbances.wind,
                      v.radius_m);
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
    if (!o.polytope_W) throw std::logic_error("obstacle '" + o.name + "': mesh not loaded");
    obstacles_W.push_back(*o.polytope_W);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
                    hi = -lo;
    for (const auto& v : obstacles_W.back().vertices()) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    obstacle_boxes_W.emplace_back(lo, hi);
  }
  // solid world: every obstacle a static body, the very shape FCL checks (its polytope, or an
  // approximate piece's exact part; a pop-up too: it is there whether or not the controller
  // knows it yet), and the ground
  if (solid) {
    for (std::size_t i = 0; i < obstacles_W.size(); ++i) {
      const auto& part = sc.obstacles[i].exact_part_W;
      if (part)
        world.add_obstacle_mesh(part->vertices_m, part->triangles);  // the exact (concave) part
      else
        world.add_obstacle(obstacles_W[i].vertices());
    }
    world.add_ground(kGroundZ_m);
  }
  geometry::GroundTruthOptions go;
  go.clearance_cutoff_m = std::max(1.0, 2 * sc.controller.d_safe_m);
  gt = std::make_unique<geometry::GroundTruth>(obstacles_W, shapes, go);
  // a piece of an approximate decomposition: the ground truth checks its exact part
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i)
    if (sc.obstacles[i].exact_part_W)
      gt->set_exact_solid(static_cast<int>(i), *sc.obstacles[i].exact_part_W);
  popup_detected.assign(sc.obstacles.size(), false);
  acc.init_targets(sc.success);
  frames.trails.assign(static_cast<std::size_t>(n), {});
  frames.framing = compute_framing();

  // the controller, from the scenario's own controller configuration
  std::vector<controller::ObstacleSpec> os;
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) os.push_back(sc.controller_obstacle(i));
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
    throw skein::InputError(sc.file.string() +
                            ": the controller refused the scenario: " + e.what());
  }
  // the faults are checked after the controller (a scenario both refuse is refused by the
  // controller first, as it always was)
  faults = FaultInjector(sc);
  // the radio: plans reach the other vehicles through the channel only when a radio fault exists
  // (without one the controller reads the latest broadcasts, as it always has)
  if (faults.has_radio_faults())
    ctrl->set_plan_channel([this](int sender, int receiver, int64_t tick) {
      return faults.deliver(sender, receiver, tick);
    });
  std::vector<controller::VehicleMeasurement> meas;
  {
    const std::vector<sim::VehicleState> s0 = world.states();
    for (int i = 0; i < n; ++i) meas.push_back({measured_x(i, s0[static_cast<std::size_t>(i)])});
  }
  try {
    ctrl->check_initial_state(meas);
  } catch (const std::invalid_argument& e) {
    throw skein::InputError(sc.file.string() + ": the controller refused the initial state: " +
                            e.what() + w_bar_hint(sc));
  }
}

void CoSimulation::Impl::add_event(RunEventKind kind, int vehicle, const std::string& detail,
                                   int other) {
  logs.add_event(step, now_s(), kind, vehicle, detail, other);
}

// the state the controller's model has: [p; v], or [p; v; a] with the lag state (a = what the
// rotors deliver, robust_design.md §9.2)
Eigen::VectorXd CoSimulation::Impl::measured_x(int i, const sim::VehicleState& s) const {
  const controller::AutopilotModel& m = sc.vehicles[static_cast<std::size_t>(i)].controller.model;
  const Eigen::Vector3d a = m.has_lag() ? sim::thrust_acceleration_W(s, world.vehicle_params(i),
                                                                     world.params().gravity_mps2)
                                        : Eigen::Vector3d::Zero();
  return controller::make_state(m, s.position_W_m.head(dims), s.velocity_W_mps.head(dims),
                                a.head(dims));
}

void CoSimulation::Impl::set_command(int i, const Eigen::VectorXd& u, int64_t tick) {
  Eigen::Vector3d c(u(0), u(1), dims == 3 ? u(2) : sc.altitude_m);
  commands_W[static_cast<std::size_t>(i)] = c;
  sim::Setpoint sp;
  sp.position_W_m = c;
  sp.yaw_rad = sc.vehicles[static_cast<std::size_t>(i)].yaw_rad;
  world.set_setpoint(i, sp);
  logs.commands.push_back({tick, i, c});
}

// the rotor faults beginning or ending at the tick (with its kicks, before the controller)
void CoSimulation::Impl::apply_rotor_faults(int64_t tick) {
  for (const auto& c : faults.rotor_changes(tick, now_s())) {
    world.set_rotor_thrust_factor(c.vehicle, c.rotor, c.factor);
    add_event(RunEventKind::fault, c.vehicle, c.detail);
  }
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
    logs.kicks.push_back({tick, i, w});
  }
}

// The controller's part of a tick, run at most once per tick (controller_commands() may run it
// before the tick's physics): unusable commands are refused here, in the order a run always had
// (notices, solves, then the controller's events); the usable ones wait for command_tick.
void CoSimulation::Impl::run_controller(int64_t tick) {
  if (tick_work.controller == tick) return;
  tick_work.controller = tick;
  tick_work.pending_commands.clear();
  const std::vector<sim::VehicleState> states = world.states();
  std::vector<controller::VehicleMeasurement> meas;
  if (faults.has_measurement_faults()) {
    for (int i = 0; i < n; ++i)
      meas.push_back({faults.measure(i, measured_x(i, states[static_cast<std::size_t>(i)]), tick)});
  } else {
    for (int i = 0; i < n; ++i)
      meas.push_back({measured_x(i, states[static_cast<std::size_t>(i)])});
  }
  if (faults.has_radio_faults()) faults.set_tick_states(states);
  if (faults.has_clock_faults())
    for (int i = 0; i < n; ++i) ctrl->set_clock_offset(i, faults.clock_offset(i, tick));
  controller::TickOutput out = ctrl->on_tick(tick, meas);
  for (const auto& [i, u] : out.new_commands) {
    if (i < 0 || i >= n || u.size() != dims || !u.allFinite()) {
      add_event(RunEventKind::notice, i, "controller returned an unusable command; ignored");
      continue;
    }
    tick_work.pending_commands.emplace_back(i, u);
  }
  for (const auto& s : out.solves) {
    if (!solver::has_solution(s.status)) acc.add_infeasible_solve();
    logs.add_solve(s);
  }
  log_new_plans(tick, out.solves);
  for (const auto& e : out.events) {
    if (e.kind == controller::ControllerEventKind::popup_detected && e.obstacle >= 0 &&
        e.obstacle < static_cast<int>(popup_detected.size()))
      popup_detected[static_cast<std::size_t>(e.obstacle)] = true;
    add_event(run_event_kind(e.kind), e.vehicle, e.detail, e.obstacle);
  }
}

// plans.csv: the plan each solve with a solution produced (the centralized solve: every vehicle's).
// Read-only: the controller's broadcast plans, as the renderer reads them. A plan the commit
// protocol did not commit (or a fallback) leaves the broadcast plan as it was: it is logged once,
// at the tick that produced it (its start tick is remembered per vehicle).
void CoSimulation::Impl::log_new_plans(int64_t tick,
                                       const std::vector<controller::SolveRecord>& solves) {
  const auto& plans = ctrl->plans();
  if (logged_plan_start.size() != plans.size()) logged_plan_start.assign(plans.size(), -1);
  auto log_vehicle = [&](int v) {
    if (v < 0 || v >= static_cast<int>(plans.size())) return;
    const controller::Plan& p = plans[static_cast<std::size_t>(v)];
    int64_t& last = logged_plan_start[static_cast<std::size_t>(v)];
    if (p.empty() || p.from_fallback || p.start_tick == last) return;
    last = p.start_tick;
    logs.add_plan(sc, tick, p);
  };
  for (const auto& s : solves) {
    if (!solver::has_solution(s.status)) continue;
    if (s.vehicle >= 0) {
      log_vehicle(s.vehicle);
    } else {
      for (int v = 0; v < static_cast<int>(plans.size()); ++v) log_vehicle(v);
    }
  }
}

// The tick's commands become the autopilots' setpoints: the step API's when it gave some for this
// tick (the controller is then consulted only if controller_commands() asked it), else the
// controller's. An external command is logged only when it changes what the vehicle holds, so
// forwarding the controller's commands logs what the controller's own run logs.
void CoSimulation::Impl::command_tick(int64_t tick) {
  pre_step = world.states();  // the poses this step starts from, kicks included
  if (tick_work.external_tick == tick) {
    ++tick_work.external_ticks;
    for (int i = 0; i < n; ++i) {
      const Eigen::VectorXd& u = tick_work.external_commands[static_cast<std::size_t>(i)];
      const Eigen::Vector3d c(u(0), u(1), dims == 3 ? u(2) : sc.altitude_m);
      if (c != commands_W[static_cast<std::size_t>(i)]) set_command(i, u, tick);
    }
  } else {
    run_controller(tick);
    for (const auto& [i, u] : tick_work.pending_commands) set_command(i, u, tick);
  }
  tick_work.pending_commands.clear();
}

void CoSimulation::Impl::start() {
  if (started) return;
  started = true;
  acc.wall_start = std::chrono::steady_clock::now();
  acc.cpu_start = std::clock();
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
  if (tick_work.prepared == k) return;
  tick_work.prepared = k;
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
    logs.add_collision(sc, c);
    ++acc.collisions_so_far;
  }
}

void CoSimulation::Impl::frame() {
  if (!frames.hook) return;
  // frame k is due at the first step n with n·dt ≥ k/fps (integer schedule, no drift)
  while (static_cast<double>(step) * sc.physics_step_s * frames.fps + 1e-9 >=
         static_cast<double>(frames.next)) {
    ++frames.next;
    frames.hook(make_snapshot());
  }
}

void CoSimulation::Impl::report_progress(bool force) {
  if (!progress.hook) return;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - acc.wall_start).count();
  const int decile = static_cast<int>(10 * step / std::max<int64_t>(1, sc.total_steps));
  if (!force && decile == progress.last_decile && wall - progress.last_wall < 5.0) return;
  progress.last_decile = decile;
  progress.last_wall = wall;
  char buf[256];
  const double t = now_s();
  std::string label = sc.name;
  if (!sc.variant.empty()) label += " [" + sc.variant + "]";
  std::snprintf(
      buf, sizeof(buf),
      "[skein] %s: %3.0f%%  t = %.1f / %.1f s  (%.1fx real time)  collisions %lld  infeasible %lld",
      label.c_str(),
      100.0 * static_cast<double>(step) / static_cast<double>(std::max<int64_t>(1, sc.total_steps)),
      t, sc.duration_s, wall > 0 ? t / wall : 0.0, static_cast<long long>(acc.collisions_so_far),
      static_cast<long long>(acc.infeasible_so_far));
  progress.hook(buf);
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
  for (const auto& s : states) acc.hasher.add(s);
  geometry::VehiclePoses poses;
  for (const auto& s : states) poses.positions_W_m.push_back(s.position_W_m);
  geometry::StepReport rep = gt->step(step, now_s(), poses, sc.physics_step_s);
  if (rep.status == geometry::StepStatus::uncertified) ++acc.uncertified_steps;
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
  impl_->frames.hook = std::move(hook);
  impl_->frames.fps = fps;
}
void CoSimulation::set_progress_hook(ProgressHook hook) { impl_->progress.hook = std::move(hook); }
bool CoSimulation::step() { return impl_->do_step(); }
const RunMetrics& CoSimulation::run() {
  while (impl_->do_step()) {
  }
  impl_->finish();
  return impl_->metrics;
}
void CoSimulation::stop() { impl_->finish(); }

std::string CoSimulation::trajectory_hash() const { return impl_->acc.hasher.hex(); }

bool CoSimulation::done() const { return impl_->step >= impl_->sc.total_steps || impl_->finished; }
int64_t CoSimulation::physics_step() const { return impl_->step; }
double CoSimulation::time_s() const { return impl_->now_s(); }
const Scenario& CoSimulation::scenario() const { return impl_->sc; }
const RunMetrics& CoSimulation::metrics() const { return impl_->metrics; }
const std::vector<TrajectorySample>& CoSimulation::trajectory() const {
  return impl_->logs.trajectory;
}
const std::vector<RunEvent>& CoSimulation::events() const { return impl_->logs.events; }
const std::vector<SolveLogRow>& CoSimulation::solves() const { return impl_->logs.solves; }
const std::vector<CommandLogRow>& CoSimulation::commands() const { return impl_->logs.commands; }
const std::vector<KickLogRow>& CoSimulation::kicks() const { return impl_->logs.kicks; }
const std::vector<ClearanceLogRow>& CoSimulation::clearance_log() const {
  return impl_->logs.clearances;
}
const std::vector<PlanLogRow>& CoSimulation::plan_log() const { return impl_->logs.plans; }
render::SceneSnapshot CoSimulation::snapshot() const { return impl_->make_snapshot(); }
std::vector<std::shared_ptr<const geometry::TriangleMesh>> CoSimulation::obstacle_meshes() const {
  std::vector<std::shared_ptr<const geometry::TriangleMesh>> out;
  for (const auto& o : impl_->sc.obstacles) out.push_back(o.mesh_B);
  return out;
}
std::vector<Eigen::Vector3d> CoSimulation::all_targets_m() const { return impl_->sc.targets_m; }
std::vector<sim::VehicleState> CoSimulation::states() const { return impl_->world.states(); }
const std::vector<render::FigureSnapshot>& CoSimulation::figure_snapshots() const {
  return impl_->figure.taken;
}
std::vector<controller::FormationTree> CoSimulation::formation() const {
  return impl_->ctrl ? impl_->ctrl->formation() : std::vector<controller::FormationTree>{};
}

}  // namespace skein::cosim
