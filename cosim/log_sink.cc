// The run's logs (log_sink.h) and the names their rows use (cosim.h's to_string).
#include "cosim/log_sink.h"

#include <algorithm>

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
    case RunEventKind::plan_aborted:
      return "plan_aborted";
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

void LogSink::add_event(int64_t physics_step, double time_s, RunEventKind kind, int vehicle,
                        const std::string& detail, int other) {
  RunEvent e;
  e.physics_step = physics_step;
  e.time_s = time_s;
  e.kind = kind;
  e.vehicle = vehicle;
  e.other = other;
  e.detail = detail;
  events.push_back(e);
}

void LogSink::add_collision(const Scenario& sc, const geometry::CollisionEvent& c) {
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
}

void LogSink::add_solve(const controller::SolveRecord& s) {
  SolveLogRow r;
  r.vehicle = s.vehicle;
  r.tick = s.tick;
  r.status = s.status;
  r.nodes = s.nodes;
  r.solve_time_s = s.solve_time_s;
  r.build_time_s = s.build_time_s;
  r.cost = s.cost;
  r.disjunctions = s.disjunctions;
  solves.push_back(r);
}

void LogSink::add_plan(const Scenario& sc, int64_t tick, const controller::Plan& plan) {
  PlanLogRow r;
  r.tick = tick;
  r.vehicle = plan.vehicle;
  r.hover_box_m = plan.hold_box_m > 0.0 ? plan.hold_box_m : 0.0;
  const std::size_t n = std::min(plan.x.size(), plan.t_ticks.size());
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::VectorXd& x = plan.x[k];
    r.t_s.push_back(static_cast<double>(plan.start_tick + plan.t_ticks[k]) * plan.tick_s);
    r.position_m.emplace_back(x(0), x(1), sc.dims == 3 ? x(2) : sc.altitude_m);
  }
  plans.push_back(std::move(r));
}

}  // namespace skein::cosim
