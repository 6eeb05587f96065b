#include "cosim/cosim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "geometry/ground_truth.h"
#include "geometry/line_of_sight.h"
#include "sim/disturbance.h"
#include "sim/world.h"

#include "controller/formation_controller.h"

namespace skein::cosim {

void TrajectoryHasher::add(const sim::VehicleState& s) {
  double v[10] = {s.position_W_m.x(),   s.position_W_m.y(),   s.position_W_m.z(),   s.q_WB.w(),
                  s.q_WB.x(),           s.q_WB.y(),           s.q_WB.z(),           s.velocity_W_mps.x(),
                  s.velocity_W_mps.y(), s.velocity_W_mps.z()};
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

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Matrix3d rotation_rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy(2), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy(1), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy(0), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return v[lo] * (1 - f) + v[hi] * f;
}

std::string sequence_text(const std::vector<std::vector<std::string>>& seq, const Scenario& sc) {
  std::string s;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    s += i ? "," : "";
    if (seq[i].size() > 1) s += "{";
    for (std::size_t k = 0; k < seq[i].size(); ++k) {
      if (k) s += ' ';
      s += std::to_string(sc.vehicle_index(seq[i][k]) + 1);
    }
    if (seq[i].size() > 1) s += "}";
  }
  return s;
}

controller::FormationSpec to_formation_spec(const GroupConfig& g, const Scenario& sc) {
  controller::FormationSpec f;
  f.spacing_m = g.shape.spacing_m;
  f.heading_rad = g.shape.heading_rad;
  switch (g.shape.kind) {
    case ShapeKind::line: f.shape = "line"; break;
    case ShapeKind::column: f.shape = "column"; break;
    case ShapeKind::v: f.shape = "V"; break;
    case ShapeKind::wedge: f.shape = "wedge"; break;
    case ShapeKind::custom: {
      f.shape = "explicit";
      for (const auto& slot : formation_slots(g, sc.dims)) {
        f.parents.push_back(sc.vehicle_index(slot.parent));
        f.separations_m.push_back(slot.offset_from_parent_m);
      }
      break;
    }
  }
  return f;
}

controller::GroupSpec to_group_spec(const GroupConfig& g, const Scenario& sc, const Eigen::VectorXd& hold) {
  controller::GroupSpec s;
  s.name = g.name;
  s.members.push_back(sc.vehicle_index(g.leader));
  for (const auto& m : g.members) s.members.push_back(sc.vehicle_index(m));
  s.target_m = g.target_m ? *g.target_m : hold;
  s.formation = to_formation_spec(g, sc);
  return s;
}

std::vector<std::vector<int>> to_indices(const std::vector<std::vector<std::string>>& seq, const Scenario& sc) {
  std::vector<std::vector<int>> out;
  for (const auto& g : seq) {
    std::vector<int> e;
    for (const auto& n : g) e.push_back(sc.vehicle_index(n));
    out.push_back(e);
  }
  return out;
}

}  // namespace

struct CoSimulation::Impl {
  Scenario sc;
  sim::World world;
  std::unique_ptr<geometry::GroundTruth> gt;
  std::vector<geometry::ConvexPolytope> obstacles_W;
  std::unique_ptr<controller::FormationController> ctrl;
  bool use_mpc = false;
  std::mt19937_64 rng;
  int dims = 2;
  int n = 0;
  int64_t step = 0;  // physics steps done

  // the loop's view of the task state (same events the controller applies)
  std::vector<GroupConfig> groups;
  std::vector<int> group_of;            // vehicle → index into groups
  std::vector<std::vector<MemberSlot>> slots;  // per group
  std::vector<Eigen::Vector3d> commands_W;
  std::vector<Eigen::Vector3d> targets_seen;
  std::vector<std::vector<std::string>> sequence;
  std::vector<bool> popup_detected;     // per obstacle

  // logs
  std::vector<TrajectorySample> trajectory;
  std::vector<RunEvent> events;
  std::vector<SolveLogRow> solves;
  std::vector<CommandLogRow> commands_log;
  std::vector<KickLogRow> kicks_log;
  std::vector<std::vector<Eigen::Vector3d>> trails;
  std::vector<int64_t> trail_steps;
  TrajectoryHasher hasher;
  std::vector<TargetResult> target_results;
  double ferr_sum = 0, ferr_sq = 0, ferr_max = 0;
  int64_t ferr_count = 0;
  double ferr_last = 0;
  int64_t uncertified_steps = 0;
  int64_t collisions_so_far = 0;
  int64_t infeasible_so_far = 0;
  std::string last_infeasible_note;

  std::optional<render::Box3> framing;
  FrameHook frame_hook;
  double fps = 0;
  int64_t next_frame = 0;
  ProgressHook progress;
  std::chrono::steady_clock::time_point wall_start;
  std::clock_t cpu_start = 0;
  bool started = false;
  double last_progress_wall = 0;
  int last_progress_decile = 0;
  RunMetrics metrics;
  bool finished = false;

  explicit Impl(const Scenario& s) : sc(s), world(sim::WorldParams{s.physics_step_s, 9.81, s.disturbances.seed}) {
    dims = sc.dims;
    n = static_cast<int>(sc.vehicles.size());
    // the run's RNG for position kicks: seeded from the scenario's seed only (determinism)
    rng.seed(sc.disturbances.seed * 0x9E3779B97F4A7C15ULL + 0x5EED);
    sim::WindParams wind;
    wind.max_force_N = sc.disturbances.wind.max_force_N;
    wind.correlation_time_s = sc.disturbances.wind.correlation_time_s;
    for (const auto& v : sc.vehicles) {
      world.add_vehicle(v.quadrotor, v.autopilot, v.position_m, v.yaw_rad, wind);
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
    }
    geometry::GroundTruthOptions go;
    go.clearance_cutoff_m = std::max(1.0, 2 * sc.controller.d_safe_m);
    gt = std::make_unique<geometry::GroundTruth>(obstacles_W, shapes, go);
    popup_detected.assign(sc.obstacles.size(), false);

    groups = sc.groups;
    rebuild_groups();
    sequence = sc.controller.update_sequence;
    for (const auto& g : groups)
      if (g.target_m) note_target(*g.target_m);
    for (const auto& t : sc.timeline)
      if (t.kind == TaskKind::set_target) note_target(t.target_m);
      else
        for (const auto& g : t.into)
          if (g.target_m) note_target(*g.target_m);

    for (const auto& c : sc.success.targets) {
      TargetResult r;
      r.vehicle = c.vehicle;
      r.position_m = c.position_m;
      r.tolerance_m = c.tolerance_m;
      r.deadline_s = c.deadline_s;
      r.final_distance_m = kInf;
      r.min_distance_m = kInf;
      target_results.push_back(r);
    }
    trails.assign(n, {});

    // framing: starts, targets, obstacles (clipped to 30 m above the flight level), plus margin
    Eigen::Vector3d lo = sc.vehicles[0].position_m, hi = lo;
    auto grow = [&](const Eigen::Vector3d& p) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    };
    for (const auto& v : sc.vehicles) grow(v.position_m);
    for (const auto& t : targets_seen) grow(t);
    for (const auto& o : obstacles_W) {
      grow(o.bounding_box().min());
      grow(o.bounding_box().max());
    }
    framing = render::Box3{lo - Eigen::Vector3d(2, 2, 0), hi + Eigen::Vector3d(2, 2, 0)};

    use_mpc = sc.controller.scheme != SchemeKind::direct;
    if (use_mpc) build_controller();
  }

  void note_target(const Eigen::VectorXd& t) {
    Eigen::Vector3d p(t(0), t(1), dims == 3 ? t(2) : sc.altitude_m);
    for (const auto& q : targets_seen)
      if ((q - p).norm() < 1e-9) return;
    targets_seen.push_back(p);
  }

  void rebuild_groups() {
    group_of.assign(n, -1);
    slots.clear();
    for (std::size_t g = 0; g < groups.size(); ++g) {
      group_of[sc.vehicle_index(groups[g].leader)] = static_cast<int>(g);
      for (const auto& m : groups[g].members) group_of[sc.vehicle_index(m)] = static_cast<int>(g);
      slots.push_back(formation_slots(groups[g], dims));
    }
  }

  void build_controller() {
    controller::ControllerConfig cc;
    const auto& c = sc.controller;
    cc.dims = dims;
    cc.planar_altitude_m = sc.altitude_m;
    cc.scheme = c.scheme == SchemeKind::multiplexed    ? controller::Scheme::multiplexed
                : c.scheme == SchemeKind::simultaneous ? controller::Scheme::simultaneous
                                                       : controller::Scheme::centralized;
    cc.update_sequence = to_indices(c.update_sequence, sc);
    cc.tick_s = c.tick_s;
    cc.horizon = c.horizon;
    cc.Q_target = c.q_target * Eigen::MatrixXd::Identity(dims, dims);
    cc.Q_formation = c.q_formation * Eigen::MatrixXd::Identity(dims, dims);
    cc.R = c.r * Eigen::MatrixXd::Identity(dims, dims);
    cc.limits.v_max_mps = c.v_max_mps;
    cc.limits.a_max_mps2 = c.a_max_mps2;
    cc.limits.workspace_lo_m = sc.workspace_min_m.head(dims);
    cc.limits.workspace_hi_m = sc.workspace_max_m.head(dims);
    cc.d_safe_m = c.d_safe_m;
    cc.d_com_m = c.d_com_m;
    cc.robust = c.robust;
    if (c.robust) cc.w_bar_m = Eigen::VectorXd::Constant(dims, c.w_bar_m);
    cc.model_uncertainty_eps = c.robust ? c.model_uncertainty_eps : 0.0;
    cc.popup_constraint = c.popup_constraint;
    cc.popup_polygon_sides = c.popup_polygon_sides;
    cc.inter_sample = c.inter_sample;
    cc.solver.node_limit = c.node_limit;
    cc.neighbour_count = c.neighbour_count;
    cc.leader_terminal_set = c.leader_terminal_set;
    cc.terminal_hold_set = c.terminal_hold_set;
    cc.terminal_hold_radius_m = c.terminal_hold_radius_m;
    cc.tightening_feedback = c.tightening_feedback;
    for (const auto& g : sc.groups) {
      const auto& v = sc.vehicles[sc.vehicle_index(g.leader)];
      Eigen::VectorXd hold = v.position_m.head(dims);
      cc.groups.push_back(to_group_spec(g, sc, hold));
    }
    for (const auto& t : sc.timeline) {
      controller::TaskEvent e;
      e.tick = t.at_tick;
      e.group = t.group;
      switch (t.kind) {
        case TaskKind::set_target:
          e.kind = controller::TaskKind::set_target;
          e.target_m = t.target_m;
          break;
        case TaskKind::set_formation: {
          e.kind = controller::TaskKind::set_formation;
          GroupConfig tmp;
          tmp.shape = t.shape;
          // members are needed for custom shapes: take them from the group as of this time
          for (const auto& g : groups_at(t.at_tick))
            if (g.name == t.group) {
              tmp = g;
              tmp.shape = t.shape;
            }
          e.formation = to_formation_spec(tmp, sc);
          break;
        }
        case TaskKind::split:
        case TaskKind::merge: {
          e.kind = t.kind == TaskKind::split ? controller::TaskKind::split : controller::TaskKind::merge;
          for (const auto& g : t.into) {
            const auto& v = sc.vehicles[sc.vehicle_index(g.leader)];
            e.new_groups.push_back(to_group_spec(g, sc, v.position_m.head(dims)));
          }
          e.merge_groups = t.merge_groups;
          break;
        }
        case TaskKind::set_sequence:
          e.kind = controller::TaskKind::set_sequence;
          e.update_sequence = to_indices(t.sequence, sc);
          break;
      }
      cc.timeline.push_back(e);
    }
    std::vector<controller::VehicleSpec> vs;
    for (const auto& v : sc.vehicles) {
      controller::VehicleSpec s;
      s.name = v.name;
      s.model.kp_per_s2 = v.model_kp;
      s.model.kd_per_s = v.model_kd;
      s.model.dims = dims;
      s.radius_m = v.radius_m + v.margin_m;
      s.detection_range_m = v.detection_range_m;
      vs.push_back(s);
    }
    std::vector<controller::ObstacleSpec> os;
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i)
      os.push_back(controller::obstacle_from_polytope(sc.obstacles[i].name, obstacles_W[i], dims,
                                                      sc.obstacles[i].known_in_advance, sc.altitude_m));
    const std::vector<geometry::ConvexPolytope>* obs = &obstacles_W;
    const int d = dims;
    const double alt = sc.altitude_m;
    auto los = [obs, d, alt](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
      Eigen::Vector3d pa(a(0), a(1), d == 3 ? a(2) : alt), pb(b(0), b(1), d == 3 ? b(2) : alt);
      return geometry::line_of_sight(pa, pb, *obs);
    };
    try {
      ctrl = std::make_unique<controller::FormationController>(cc, vs, os, los);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(sc.file.string() + ": the controller refused the scenario: " + e.what());
    }
    std::vector<controller::VehicleMeasurement> meas;
    for (const auto& s0 : world.states()) meas.push_back({measured_x(s0)});
    try {
      ctrl->check_initial_state(meas);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(sc.file.string() + ": the controller refused the initial state: " + e.what());
    }
  }

  // the groups as they are at tick k (before the events of tick k are applied)
  std::vector<GroupConfig> groups_at(int64_t tick) const {
    std::vector<GroupConfig> gs = sc.groups;
    for (const auto& t : sc.timeline) {
      if (t.at_tick >= tick) break;
      apply_task(gs, t);
    }
    return gs;
  }

  static void apply_task(std::vector<GroupConfig>& gs, const TaskConfig& t) {
    auto find = [&](const std::string& name) -> GroupConfig* {
      for (auto& g : gs)
        if (g.name == name) return &g;
      return nullptr;
    };
    switch (t.kind) {
      case TaskKind::set_target:
        if (auto* g = find(t.group)) g->target_m = t.target_m;
        break;
      case TaskKind::set_formation:
        if (auto* g = find(t.group)) g->shape = t.shape;
        break;
      case TaskKind::split: {
        gs.erase(std::remove_if(gs.begin(), gs.end(), [&](const GroupConfig& g) { return g.name == t.group; }),
                 gs.end());
        for (const auto& g : t.into) gs.push_back(g);
        break;
      }
      case TaskKind::merge: {
        for (const auto& name : t.merge_groups)
          gs.erase(std::remove_if(gs.begin(), gs.end(), [&](const GroupConfig& g) { return g.name == name; }),
                   gs.end());
        gs.push_back(t.into.front());
        break;
      }
      case TaskKind::set_sequence: break;
    }
  }

  double now_s() const { return static_cast<double>(step) * sc.physics_step_s; }

  void add_event(const std::string& kind, int vehicle, const std::string& detail) {
    RunEvent e;
    e.physics_step = step;
    e.time_s = now_s();
    e.kind = kind;
    e.vehicle = vehicle;
    e.detail = detail;
    events.push_back(e);
  }

  Eigen::VectorXd measured_x(const sim::VehicleState& s) const {
    Eigen::VectorXd x(2 * dims);
    x.head(dims) = s.position_W_m.head(dims);
    x.tail(dims) = s.velocity_W_mps.head(dims);
    return x;
  }

  void set_command(int i, const Eigen::VectorXd& u, int64_t tick) {
    Eigen::Vector3d c(u(0), u(1), dims == 3 ? u(2) : sc.altitude_m);
    commands_W[i] = c;
    sim::Setpoint sp;
    sp.position_W_m = c;
    sp.yaw_rad = sc.vehicles[i].yaw_rad;
    world.set_setpoint(i, sp);
    commands_log.push_back({tick, i, c});
  }

  void on_tick(int64_t tick) {
    // 1. timeline (the loop's own view; the controller applies the same events)
    for (const auto& t : sc.timeline) {
      if (t.at_tick != tick) continue;
      apply_task(groups, t);
      if (t.kind == TaskKind::set_sequence) sequence = t.sequence;
      rebuild_groups();
      if (!use_mpc) {
        std::string d = std::string(to_string(t.kind)) + (t.group.empty() ? "" : " " + t.group);
        add_event("task", -1, d);
      }
    }
    // 2. position kicks (w of eq. (21), injected into x, y[, z])
    const auto& k = sc.disturbances.kicks;
    if (k.enabled && k.bound_m > 0 && tick >= k.start_tick && (tick - k.start_tick) % k.every_ticks == 0) {
      Eigen::Vector3d bound = Eigen::Vector3d::Zero();
      for (int a : k.axes) bound(a) = k.bound_m;
      for (int i = 0; i < n; ++i) {
        if (!k.vehicles.empty() &&
            std::find(k.vehicles.begin(), k.vehicles.end(), sc.vehicles[i].name) == k.vehicles.end())
          continue;
        Eigen::Vector3d w = sim::draw_bounded_kick(rng, bound);
        if (!world.apply_position_kick(i, w)) {
          add_event("notice", i, "position kick not finite; not applied");
          continue;
        }
        kicks_log.push_back({tick, i, w});
      }
    }
    // pop-up detection as the loop sees it (for the picture; the controller decides its own)
    std::vector<sim::VehicleState> states = world.states();
    for (std::size_t o = 0; o < obstacles_W.size(); ++o) {
      if (sc.obstacles[o].known_in_advance || popup_detected[o]) continue;
      for (int i = 0; i < n; ++i) {
        if (obstacles_W[o].signed_distance(states[i].position_W_m) <= sc.vehicles[i].detection_range_m) {
          popup_detected[o] = true;
          if (!use_mpc) add_event("popup_detected", i, sc.obstacles[o].name);
          break;
        }
      }
    }
    // 3. commands
    if (use_mpc) {
      std::vector<controller::VehicleMeasurement> meas;
      for (const auto& s : states) meas.push_back({measured_x(s)});
      controller::TickOutput out = ctrl->on_tick(tick, meas);
      for (const auto& [i, u] : out.new_commands) {
        if (i < 0 || i >= n || u.size() != dims || !u.allFinite()) {
          add_event("notice", i, "controller returned an unusable command; ignored");
          continue;
        }
        set_command(i, u, tick);
      }
      for (const auto& s : out.solves) {
        SolveLogRow r;
        r.vehicle = s.vehicle;
        r.tick = s.tick;
        r.status = solver::to_string(s.status);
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
      for (const auto& e : out.events) add_event(e.kind, e.vehicle, e.detail);
      return;
    }
    direct_guidance(tick, states);
  }

  // The `direct` baseline: a carrot at most v_max·k_d/k_p ahead per axis (the PD loop's
  // steady-state lag at v_max, so the vehicle cruises at ≈ v_max), wingmen at their slots.
  void direct_guidance(int64_t tick, const std::vector<sim::VehicleState>& states) {
    std::vector<Eigen::VectorXd> cmd(n);
    std::vector<bool> done(n, false);
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const int L = sc.vehicle_index(groups[g].leader);
      const auto& v = sc.vehicles[L];
      const double lead = sc.controller.v_max_mps * v.model_kd / v.model_kp;
      Eigen::VectorXd p = states[L].position_W_m.head(dims);
      Eigen::VectorXd target = groups[g].target_m ? *groups[g].target_m : Eigen::VectorXd(commands_W[L].head(dims));
      Eigen::VectorXd step = (target - p).cwiseMax(-lead).cwiseMin(lead);
      cmd[L] = p + step;
      done[L] = true;
      for (const auto& slot : slots[g]) {
        const int i = sc.vehicle_index(slot.vehicle);
        cmd[i] = cmd[L] + slot.offset_from_leader_m;
        done[i] = true;
      }
    }
    for (int i = 0; i < n; ++i)
      if (done[i]) set_command(i, cmd[i], tick);
  }

  void record_sample(const std::vector<sim::VehicleState>& states) {
    trajectory.push_back({step, states});
    for (int i = 0; i < n; ++i) trails[i].push_back(states[i].position_W_m);
    trail_steps.push_back(step);
    // formation error of every wingman against its slot relative to its leader
    double sum_now = 0;
    int count_now = 0;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const int L = sc.vehicle_index(groups[g].leader);
      for (const auto& slot : slots[g]) {
        const int i = sc.vehicle_index(slot.vehicle);
        const Eigen::VectorXd e = states[i].position_W_m.head(dims) - states[L].position_W_m.head(dims) -
                                  slot.offset_from_leader_m;
        const double en = e.norm();
        ferr_sum += en;
        ferr_sq += en * en;
        ferr_max = std::max(ferr_max, en);
        ++ferr_count;
        sum_now += en;
        ++count_now;
      }
    }
    ferr_last = count_now ? sum_now / count_now : 0.0;
  }

  void frame() {
    if (!frame_hook) return;
    // frame k is due at the first step n with n·dt ≥ k/fps (integer schedule, no drift)
    while (static_cast<double>(step) * sc.physics_step_s * fps + 1e-9 >= static_cast<double>(next_frame)) {
      ++next_frame;
      frame_hook(make_snapshot());
    }
  }

  void report_progress(bool force) {
    if (!progress) return;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    const int decile = static_cast<int>(10 * step / std::max<int64_t>(1, sc.total_steps));
    if (!force && decile == last_progress_decile && wall - last_progress_wall < 5.0) return;
    last_progress_decile = decile;
    last_progress_wall = wall;
    char buf[256];
    const double t = now_s();
    std::string label = sc.name;
    if (!sc.variant.empty()) label += " [" + sc.variant + "]";
    std::snprintf(buf, sizeof(buf), "[skein] %s: %3.0f%%  t = %.1f / %.1f s  (%.1fx real time)  collisions %lld  infeasible %lld",
                  label.c_str(),
                  100.0 * static_cast<double>(step) / static_cast<double>(std::max<int64_t>(1, sc.total_steps)), t,
                  sc.duration_s, wall > 0 ? t / wall : 0.0, static_cast<long long>(collisions_so_far),
                  static_cast<long long>(infeasible_so_far));
    progress(buf);
  }

  bool do_step() {
    if (step >= sc.total_steps) return false;
    if (!started) {
      started = true;
      wall_start = std::chrono::steady_clock::now();
      cpu_start = std::clock();
      std::vector<sim::VehicleState> s0 = world.states();
      geometry::VehiclePoses poses;
      for (const auto& s : s0) poses.positions_W_m.push_back(s.position_W_m);
      gt->step(0, 0.0, poses, sc.physics_step_s);
      record_sample(s0);
      frame();
    }
    if (step % sc.steps_per_tick == 0) on_tick(step / sc.steps_per_tick);
    world.step();
    ++step;
    std::vector<sim::VehicleState> states = world.states();
    for (const auto& s : states) hasher.add(s);
    geometry::VehiclePoses poses;
    for (const auto& s : states) poses.positions_W_m.push_back(s.position_W_m);
    geometry::StepReport rep = gt->step(step, now_s(), poses, sc.physics_step_s);
    if (rep.status == geometry::StepStatus::uncertified) ++uncertified_steps;
    if (rep.status == geometry::StepStatus::bad_input) add_event("notice", -1, "ground truth refused non-finite poses");
    for (const auto& c : rep.new_events) {
      RunEvent e;
      e.physics_step = c.physics_step;
      e.time_s = c.time_s;
      e.kind = "collision";
      e.vehicle = c.pair.vehicle;
      e.other = c.pair.other;
      e.other_kind = c.pair.kind == geometry::PairKind::vehicle_obstacle ? "obstacle" : "vehicle";
      e.depth_m = c.penetration_depth_m;
      e.detail = sc.vehicles[c.pair.vehicle].name + " – " +
                 (c.pair.kind == geometry::PairKind::vehicle_obstacle ? sc.obstacles[c.pair.other].name
                                                                      : sc.vehicles[c.pair.other].name) +
                 (c.between_steps ? " (between steps)" : "");
      events.push_back(e);
      ++collisions_so_far;
    }
    // targets
    for (auto& r : target_results) {
      const int i = sc.vehicle_index(r.vehicle);
      const double d = (states[i].position_W_m.head(dims) - r.position_m).norm();
      r.min_distance_m = std::min(r.min_distance_m, d);
      r.final_distance_m = d;
      if (!r.reached_s && d <= r.tolerance_m) {
        r.reached_s = now_s();
        char buf[160];
        std::snprintf(buf, sizeof(buf), "%s within %.3g m of target (%s)", r.vehicle.c_str(), r.tolerance_m,
                      [&] {
                        std::string s;
                        for (Eigen::Index a = 0; a < r.position_m.size(); ++a) {
                          char b[32];
                          std::snprintf(b, sizeof(b), "%s%g", a ? ", " : "", r.position_m(a));
                          s += b;
                        }
                        return s;
                      }()
                          .c_str());
        add_event("target_reached", i, buf);
      }
    }
    if (step % sc.outputs.trajectory_every_steps == 0 || step == sc.total_steps) record_sample(states);
    frame();
    if (step < sc.total_steps) report_progress(false);
    if (step == sc.total_steps) finish();
    return step < sc.total_steps;
  }

  void finish() {
    if (finished) return;
    finished = true;
    RunMetrics& m = metrics;
    m.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    m.sim_time_s = now_s();
    m.real_time_factor = m.wall_time_s > 0 ? m.sim_time_s / m.wall_time_s : 0.0;
    m.cpu_time_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    m.real_time_factor_cpu = m.cpu_time_s > 0 ? m.sim_time_s / m.cpu_time_s : 0.0;
    m.trajectory_hash = hasher.hex();
    for (const auto& c : gt->events()) {
      ++m.collisions;
      if (c.pair.kind == geometry::PairKind::vehicle_obstacle) ++m.vehicle_obstacle_collisions;
      else ++m.vehicle_vehicle_collisions;
      m.max_penetration_m = std::max(m.max_penetration_m, c.max_penetration_depth_m);
    }
    // min clearances (FCL); pairs never narrowphased are lower bounds
    m.min_clearance_vehicle_vehicle_m = kInf;
    m.min_clearance_vehicle_obstacle_m = kInf;
    for (const auto& p : gt->min_clearances()) {
      PairMinimum pm;
      pm.a = sc.vehicles[p.pair.vehicle].name;
      pm.b = p.pair.kind == geometry::PairKind::vehicle_obstacle ? sc.obstacles[p.pair.other].name
                                                                 : sc.vehicles[p.pair.other].name;
      pm.min_clearance_m = p.min_clearance_m;
      pm.exact = p.exact;
      pm.time_s = p.time_s;
      m.pair_minima.push_back(pm);
      // the minimum over pairs; it is exact if the minimising pair was narrowphased
      if (p.pair.kind == geometry::PairKind::vehicle_obstacle) {
        if (p.min_clearance_m < m.min_clearance_vehicle_obstacle_m) {
          m.min_clearance_vehicle_obstacle_m = p.min_clearance_m;
          m.min_clearance_vehicle_obstacle_exact = p.exact;
        }
      } else if (p.min_clearance_m < m.min_clearance_vehicle_vehicle_m) {
        m.min_clearance_vehicle_vehicle_m = p.min_clearance_m;
        m.min_clearance_vehicle_vehicle_exact = p.exact;
      }
    }
    m.formation_error_mean_m = ferr_count ? ferr_sum / static_cast<double>(ferr_count) : 0.0;
    m.formation_error_rms_m = ferr_count ? std::sqrt(ferr_sq / static_cast<double>(ferr_count)) : 0.0;
    m.formation_error_max_m = ferr_max;
    m.formation_error_final_m = ferr_last;
    m.targets = target_results;
    m.all_targets_reached = true;
    for (auto& t : m.targets) {
      t.reached_in_time = t.reached_s && *t.reached_s <= t.deadline_s + 1e-12;
      m.all_targets_reached = m.all_targets_reached && t.reached_in_time;
    }
    std::vector<double> times;
    for (const auto& s : solves) {
      ++m.solves;
      if (s.status == "node_limit") ++m.node_limit_solves;
      if (s.status != "optimal" && s.status != "node_limit") ++m.infeasible_solves;
      times.push_back(s.solve_time_s);
    }
    m.solve_time_median_s = percentile(times, 0.5);
    m.solve_time_p99_s = percentile(times, 0.99);
    m.solve_time_max_s = times.empty() ? 0.0 : *std::max_element(times.begin(), times.end());
    m.ground_truth_uncertified_steps = uncertified_steps;
    for (int i = 0; i < n; ++i) m.autopilot_refused_steps += world.refused_steps(i);
    // the scenario's success criteria
    m.failures.clear();
    if (!sc.success.expect_collisions && m.collisions > 0)
      m.failures.push_back(std::to_string(m.collisions) + " FCL collision(s), none expected");
    if (sc.success.expect_collisions && m.collisions == 0)
      m.failures.push_back("a collision was expected, FCL reports none");
    if (!sc.success.expect_targets_reached && !m.targets.empty() && m.all_targets_reached)
      m.failures.push_back("the targets were expected NOT to be reached, but all were");
    for (const auto& t : m.targets)
      if (sc.success.expect_targets_reached && !t.reached_in_time) {
        char buf[200];
        if (t.reached_s)
          std::snprintf(buf, sizeof(buf), "%s reached its target at %.2f s, after the deadline %.2f s",
                        t.vehicle.c_str(), *t.reached_s, t.deadline_s);
        else
          std::snprintf(buf, sizeof(buf), "%s never came within %.3g m of its target (closest %.3f m)",
                        t.vehicle.c_str(), t.tolerance_m, t.min_distance_m);
        m.failures.push_back(buf);
      }
    if (sc.success.expect_infeasible && m.infeasible_solves == 0)
      m.failures.push_back("infeasible solves were expected, none reported");
    if (!sc.success.expect_infeasible && m.infeasible_solves > 0)
      m.failures.push_back(std::to_string(m.infeasible_solves) + " infeasible solve(s), none expected");
    m.success = m.failures.empty();
    report_progress(true);
  }

  render::SceneSnapshot make_snapshot() const {
    render::SceneSnapshot s;
    for (std::size_t o = 0; o < sc.obstacles.size(); ++o) {
      const auto& ob = sc.obstacles[o];
      render::MeshInstance mi;
      mi.name = ob.name;
      mi.mesh = ob.mesh_B;
      mi.pose.R_WB = rotation_rpy(ob.rpy_rad);
      mi.pose.p_WB_m = ob.position_m;
      mi.pose.scale = ob.scale;
      mi.popup = !ob.known_in_advance;
      if (mi.popup) mi.color = render::Rgba{0.85f, 0.35f, 0.10f, popup_detected[o] ? 1.0f : 0.45f};
      if (mi.mesh) s.obstacles.push_back(mi);
    }
    std::vector<sim::VehicleState> states = world.states();
    const double trail_from = sc.outputs.trail_s > 0 ? now_s() - sc.outputs.trail_s : -1.0;
    for (int i = 0; i < n; ++i) {
      render::VehicleVisual vv;
      vv.name = sc.vehicles[i].name;
      vv.pose.R_WB = states[i].q_WB.toRotationMatrix();
      vv.pose.p_WB_m = states[i].position_W_m;
      vv.color = render::vehicle_color(i);
      s.vehicles.push_back(vv);
      render::Polyline tr;
      tr.color = vv.color;
      for (std::size_t k = 0; k < trails[i].size(); ++k)
        if (static_cast<double>(trail_steps[k]) * sc.physics_step_s >= trail_from) tr.points_m.push_back(trails[i][k]);
      tr.points_m.push_back(states[i].position_W_m);
      s.trails.push_back(tr);
      // detection range H_i once a pop-up obstacle has been detected
      bool any_popup_detected = false;
      for (std::size_t o = 0; o < popup_detected.size(); ++o) any_popup_detected = any_popup_detected || popup_detected[o];
      if (any_popup_detected) {
        render::Circle c;
        c.center_m = states[i].position_W_m;
        c.radius_m = sc.vehicles[i].detection_range_m;
        c.color = vv.color;
        c.color.a = 0.6f;
        s.circles.push_back(c);
      }
    }
    if (ctrl) {
      const auto& plans = ctrl->plans();
      for (const auto& p : plans) {
        if (p.empty() || p.vehicle < 0 || p.vehicle >= n) continue;
        render::Polyline pl;
        pl.color = render::vehicle_color(p.vehicle);
        pl.style = render::LineStyle::dashed;
        pl.width_px = 1.5;
        for (const auto& x : p.x)
          pl.points_m.emplace_back(x(0), x(1), dims == 3 ? x(2) : sc.altitude_m);
        s.lines.push_back(pl);
      }
    }
    for (const auto& g : groups) {
      if (!g.target_m) continue;
      render::TargetMarker t;
      const auto& p = *g.target_m;
      t.position_m = Eigen::Vector3d(p(0), p(1), dims == 3 ? p(2) : sc.altitude_m);
      t.label = g.name;
      s.targets.push_back(t);
    }
    s.heads_up.time_s = now_s();
    s.heads_up.scenario = sc.name + (sc.variant.empty() ? "" : " [" + sc.variant + "]");
    s.heads_up.scheme = std::string(to_string(sc.controller.scheme)) + " " + sequence_text(sequence, sc);
    s.heads_up.collisions = static_cast<int>(collisions_so_far);
    s.heads_up.extra = last_infeasible_note;
    s.framing_m = framing;
    s.ground_z_m = 0.0;
    return s;
  }
};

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
bool CoSimulation::done() const { return impl_->step >= impl_->sc.total_steps; }
int64_t CoSimulation::physics_step() const { return impl_->step; }
double CoSimulation::time_s() const { return impl_->now_s(); }
const Scenario& CoSimulation::scenario() const { return impl_->sc; }
const RunMetrics& CoSimulation::metrics() const { return impl_->metrics; }
const std::vector<TrajectorySample>& CoSimulation::trajectory() const { return impl_->trajectory; }
const std::vector<RunEvent>& CoSimulation::events() const { return impl_->events; }
const std::vector<SolveLogRow>& CoSimulation::solves() const { return impl_->solves; }
const std::vector<CommandLogRow>& CoSimulation::commands() const { return impl_->commands_log; }
const std::vector<KickLogRow>& CoSimulation::kicks() const { return impl_->kicks_log; }
render::SceneSnapshot CoSimulation::snapshot() const { return impl_->make_snapshot(); }
std::vector<std::shared_ptr<const geometry::TriangleMesh>> CoSimulation::obstacle_meshes() const {
  std::vector<std::shared_ptr<const geometry::TriangleMesh>> out;
  for (const auto& o : impl_->sc.obstacles) out.push_back(o.mesh_B);
  return out;
}
std::vector<Eigen::Vector3d> CoSimulation::all_targets_m() const { return impl_->targets_seen; }

std::vector<std::string> CoSimulation::robustness_lines() {
  std::vector<std::string> out;
  if (!impl_->ctrl) return out;
  for (const auto& r : impl_->ctrl->robustness()) {
    std::ostringstream o;
    o << impl_->sc.vehicles[r.vehicle].name << ": steps";
    for (auto t : r.step_ticks) o << " " << static_cast<double>(t) * impl_->sc.controller.tick_s << " s";
    o << "; position margins m_t (t = 0..N)";
    for (double m : r.position_margin_m) o << " " << m;
    o << " m; tightened d_safe " << r.d_safe_tightened_m << " m; spectral radius A+BK " << r.nominal_spectral_radius
      << ", worst over the uncertainty " << r.worst_spectral_radius << (r.schur_all_vertices ? " (Schur)" : " (NOT Schur)")
      << "; hold terminal set " << (r.terminal_set_nonempty ? "non-empty" : "EMPTY") << ", radius "
      << r.terminal_hold_radius_m << " m";
    out.push_back(o.str());
  }
  return out;
}

}  // namespace skein::cosim
