// The fleet's coordination layer: schedule, neighbour graph, formation tree, broadcast plans,
// task manager (controller.md §1, §5, §7-§9). One MIQP per updating vehicle per tick
// (multiplexed, simultaneous: vehicle_solve.cc) or one over the fleet (centralized.cc), built by
// controller/mpc.h; or no MPC at all (direct, here). This file: set-up, the tick, the public
// interface. The other rooms: formation_controller_impl.h.
#include "controller/formation_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <utility>

#include "controller/formation_controller_impl.h"

namespace skein::controller {

const char* to_string(ControllerEventKind kind) {
  switch (kind) {
    case ControllerEventKind::infeasible:
      return "infeasible";
    case ControllerEventKind::fallback:
      return "fallback";
    case ControllerEventKind::popup_detected:
      return "popup_detected";
    case ControllerEventKind::popup_relaxed:
      return "popup_relaxed";
    case ControllerEventKind::candidate_used:
      return "candidate_used";
    case ControllerEventKind::plan_aborted:
      return "plan_aborted";
    case ControllerEventKind::task:
      return "task";
    case ControllerEventKind::vehicle_lost:
      return "vehicle_lost";
  }
  return "unknown";
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The tube's feedback (robust_design.md §9.3): at every tick every vehicle's setpoint corrects
// its measured state against its own plan, u = r + K (x − [r; 0; 0]), r the reference in force
// (the one its latest update or fallback issued, held over the step). The controller's model is
// this closed loop, so what it predicted is what the vehicle flies; commands[] keeps r.
void FormationControllerImpl::apply_feedback(const std::vector<VehicleMeasurement>& measured,
                                             TickOutput& out) const {
  if (m == 0 || !vehicles.front().model.has_feedback() || !started) return;
  for (int i = 0; i < m; ++i) {
    const size_t si = static_cast<size_t>(i);
    if (lost[si] || si >= measured.size()) continue;
    const Eigen::VectorXd& x = measured[si].x;
    const Eigen::VectorXd& r = commands[si];
    if (x.size() != nx || !x.allFinite() || r.size() != d || !r.allFinite()) continue;
    const Eigen::VectorXd u = setpoint_of(vehicles[si].model, r, x);
    bool replaced = false;
    for (auto& [v, c] : out.new_commands)
      if (v == i) {
        c = u;
        replaced = true;
      }
    if (!replaced) out.new_commands.emplace_back(i, u);
  }
}

void FormationControllerImpl::setup() {
  d = cfg.dims;
  m = static_cast<int>(vehicles.size());
  nx = vehicles.empty() ? 2 * d : vehicles.front().model.state_size();
  Qt = target_weight(cfg);
  Ql = formation_weight(cfg);
  R = input_weight(cfg);
  for (size_t o = 0; o < cfg_obstacles_.size(); ++o)
    obstacles.push_back(to_controller_obstacle(cfg_obstacles_[o], d, cfg.planar_altitude_m, o));
  schedule = cfg.update_sequence;
  tasks = TaskManager(cfg.groups, cfg.timeline, d, m);
  solver.resize(std::max(cfg.threads, 1));
  plans.resize(static_cast<size_t>(m));
  plan_margin.assign(static_cast<size_t>(m), {});
  commands.assign(static_cast<size_t>(m), Eigen::VectorXd::Zero(d));
  choices.assign(static_cast<size_t>(m), {});
  known.assign(static_cast<size_t>(m), std::vector<bool>(obstacles.size(), false));
  neighbour_sets.assign(static_cast<size_t>(m), {});
  lost.assign(static_cast<size_t>(m), false);
  connect_engaged.assign(static_cast<size_t>(m), -1);
  connect_since.assign(static_cast<size_t>(m), 0);
  wingman_stalled.assign(static_cast<size_t>(m), 0);
}

// The direct baseline: a carrot at most v_max·k_d/k_p ahead per axis (the PD loop's steady-state
// lag at v_max, so the vehicle cruises at ≈ v_max), wingmen at their slots from the leader's
// carrot.
void FormationControllerImpl::direct_guidance(int64_t tick,
                                              const std::vector<Eigen::VectorXd>& positions,
                                              TickOutput& out) {
  for (int i = 0; i < m; ++i)
    if (!lost[static_cast<size_t>(i)])
      detect_popups(i, tick, positions[static_cast<size_t>(i)], out);
  for (const FormationTree& tree : tasks.formation()) {
    const int L = tree.leader;
    const auto& v = vehicles[static_cast<size_t>(L)];
    const double lead = cfg.limits.v_max_mps * v.model.kd_per_s / v.model.kp_per_s2;
    const Eigen::VectorXd& p = positions[static_cast<size_t>(L)];
    const Eigen::VectorXd carrot = p + (tree.target_m - p).cwiseMax(-lead).cwiseMin(lead);
    for (int member : tree.members) {
      const Eigen::VectorXd u = carrot + tree.offset_from_leader(member);
      commands[static_cast<size_t>(member)] = u;
      plans[static_cast<size_t>(member)] =
          hold_plan(member, tick, cfg.tick_s, rest_state(v.model, u), d);
      out.new_commands.emplace_back(member, u);
    }
  }
}

// ---- public

FormationController::FormationController(ControllerConfig config, std::vector<VehicleSpec> vehicles,
                                         std::vector<ObstacleSpec> obstacles,
                                         LineOfSight line_of_sight)
    : impl_(std::make_unique<FormationControllerImpl>()) {
  impl_->cfg = std::move(config);
  impl_->vehicles = std::move(vehicles);
  impl_->cfg_obstacles_ = std::move(obstacles);
  impl_->los = std::move(line_of_sight);
  validate(impl_->cfg, impl_->vehicles);
  impl_->setup();
}

FormationController::~FormationController() = default;
FormationController::FormationController(FormationController&&) noexcept = default;
FormationController& FormationController::operator=(FormationController&&) noexcept = default;

void FormationController::check_initial_state(
    const std::vector<VehicleMeasurement>& measured) const {
  auto& I = *impl_;  // (the ingredient cache fills on demand; nothing observable changes)
  if (static_cast<int>(measured.size()) != I.m)
    throw_invalid("initial state", std::to_string(measured.size()) + " measurements",
                  "one per vehicle (" + std::to_string(I.m) + ")");
  for (int i = 0; i < I.m; ++i) {
    const Eigen::VectorXd& x = measured[static_cast<size_t>(i)].x;
    const std::string w =
        "vehicle " + std::to_string(i) + " ('" + I.vehicles[static_cast<size_t>(i)].name + "')";
    if (x.size() != I.nx || !x.allFinite())
      throw_invalid(w + " initial state", std::to_string(x.size()) + " entries",
                    "must have " + std::to_string(I.nx) + " finite entries");
    for (int a = 0; a < I.d; ++a)
      if (x(a) < I.cfg.limits.workspace_lo_m(a) || x(a) > I.cfg.limits.workspace_hi_m(a))
        throw_invalid(w + " initial position[" + std::to_string(a) + "]", x(a),
                      "outside the workspace");
    const double r = I.vehicles[static_cast<size_t>(i)].radius_m;
    for (const auto& o : I.obstacles) {
      if (!o.present) continue;
      const double dist = face_distance(o.A, o.b, x.head(I.d));
      if (dist < r)
        throw_invalid(
            w + " initial position", num_text(dist) + " m from obstacle '" + o.name + "'",
            "inside the obstacle inflated by r_v = " + num_text(r) + " m (face distance)");
    }
  }
  if (I.cfg.robust && I.cfg.terminal_hold_set) I.check_hover_guarantee(measured);
}

void FormationController::set_plan_channel(PlanChannel channel) {
  auto& I = *impl_;
  I.mailbox.set_channel(std::move(channel));

  // a channel set after the first tick: everyone starts from the plans broadcast so far
  if (I.mailbox.has_channel() && I.started && !I.mailbox.seeded()) I.seed_radio(0);
}
void FormationController::set_clock_offset(int vehicle, int64_t ticks) {
  if (vehicle < 0 || vehicle >= impl_->m)
    throw std::out_of_range("set_clock_offset: vehicle index " + std::to_string(vehicle));
  impl_->mailbox.set_clock_offset(vehicle, ticks);
}
const RadioStats& FormationController::radio_stats() const { return impl_->mailbox.stats(); }
const Plan& FormationController::received_plan(int receiver, int sender) const {
  const auto& I = *impl_;
  if (receiver < 0 || receiver >= I.m || sender < 0 || sender >= I.m)
    throw std::out_of_range("FormationController::received_plan: vehicle out of range [0, " +
                            std::to_string(I.m) + ")");
  return I.mailbox.received(receiver, sender, I.plans);
}

TickOutput FormationController::on_tick(int64_t tick,
                                        const std::vector<VehicleMeasurement>& measured) {
  auto& I = *impl_;
  if (I.mailbox.has_channel()) I.mailbox.deliver(tick);
  TickOutput out = tick_body(I, tick, measured);
  I.apply_feedback(measured, out);
  if (I.commit)
    I.mailbox.transmit(tick, I.lost);
  else if (I.mailbox.has_channel())
    I.mailbox.broadcast(tick, I.plans, I.plan_margin, I.lost);
  return out;
}

TickOutput FormationController::tick_body(FormationControllerImpl& I, int64_t tick,
                                          const std::vector<VehicleMeasurement>& measured) {
  TickOutput out;
  const int d = I.d, m = I.m;
  // usable measurements; an unusable one makes that vehicle fall back instead of solving
  std::vector<bool> usable(static_cast<size_t>(m), false);
  std::vector<Eigen::VectorXd> positions(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i) {
    const bool ok = i < static_cast<int>(measured.size()) &&
                    measured[static_cast<size_t>(i)].x.size() == I.nx &&
                    measured[static_cast<size_t>(i)].x.allFinite();
    usable[static_cast<size_t>(i)] = ok;
    positions[static_cast<size_t>(i)] =
        ok ? Eigen::VectorXd(measured[static_cast<size_t>(i)].x.head(d))
           : (I.plans[static_cast<size_t>(i)].empty()
                  ? Eigen::VectorXd(Eigen::VectorXd::Constant(d, std::nan("")))
                  : sample_position(I.plans[static_cast<size_t>(i)], static_cast<double>(tick)));
  }
  if (!I.started) {
    // before its first solve each vehicle holds its initial position
    for (int i = 0; i < m; ++i) {
      if (I.lost[static_cast<size_t>(i)]) continue;  // lost before the first tick: no plan
      Eigen::VectorXd x = usable[static_cast<size_t>(i)]
                              ? measured[static_cast<size_t>(i)].x
                              : Eigen::VectorXd(Eigen::VectorXd::Zero(I.nx));
      I.plans[static_cast<size_t>(i)] = hold_plan(i, tick, I.cfg.tick_s, x, d);
      // at rest at p(0): dx = 0 ∈ S, so the hover box about p(0) holds from the start (A8)
      try {
        const Ingredients& ing = I.first_ingredients(i);
        if (ing.have_hold && I.cfg.robust)
          I.plans[static_cast<size_t>(i)].hold_box_m = ing.hold_radius_m;
      } catch (const std::exception&) {
        // no ingredients: the first solve reports it
      }
      I.commands[static_cast<size_t>(i)] = x.head(d);
      if (!usable[static_cast<size_t>(i)]) positions[static_cast<size_t>(i)] = x.head(d);
    }
    I.started = true;
    if (I.mailbox.has_channel()) {
      I.seed_radio(tick);
      // every vehicle's state at the tick of the plans known to all (relevance, §8.8)
      std::vector<int> all(static_cast<size_t>(m));
      for (int i = 0; i < m; ++i) all[static_cast<size_t>(i)] = i;
      I.record_update_states(all, tick, measured, usable);
    }
  }
  for (int i = 0; i < m; ++i)
    if (!positions[static_cast<size_t>(i)].allFinite())
      positions[static_cast<size_t>(i)] = I.commands[static_cast<size_t>(i)];
  // lost vehicles (mark_lost): out of the neighbour search (it drops NaN positions), never solved
  for (int i = 0; i < m; ++i)
    if (I.lost[static_cast<size_t>(i)])
      positions[static_cast<size_t>(i)] = Eigen::VectorXd::Constant(d, std::nan(""));
  for (auto& [v, text] : I.lost_notes)
    out.events.push_back(I.event(tick, ControllerEventKind::vehicle_lost, v, text));
  I.lost_notes.clear();
  // task manager: events at this tick; vehicles see them at their next update
  bool seq_changed = false;
  UpdateSequence seq;
  for (const auto& s : I.tasks.apply(tick, &seq_changed, &seq))
    out.events.push_back(I.event(tick, ControllerEventKind::task, -1, s));
  if (seq_changed) I.schedule = seq;  // validated when the timeline was made
  if (I.cfg.scheme == Scheme::direct) {
    I.direct_guidance(tick, positions, out);
    return out;
  }
  std::vector<int> who = I.schedule.updating_at(tick, I.cfg.scheme);
  std::erase_if(who, [&](int i) { return I.lost[static_cast<size_t>(i)]; });
  if (who.empty()) return out;
  std::vector<VehicleMeasurement> meas(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i)
    meas[static_cast<size_t>(i)].x =
        usable[static_cast<size_t>(i)]
            ? measured[static_cast<size_t>(i)].x
            : sample_state(I.plans[static_cast<size_t>(i)], static_cast<double>(tick));
  if (I.cfg.scheme == Scheme::centralized) {
    bool all = true;
    for (int i = 0; i < m; ++i)
      all = all && (usable[static_cast<size_t>(i)] || I.lost[static_cast<size_t>(i)]);
    if (!all) {
      for (int i = 0; i < m; ++i)
        if (!I.lost[static_cast<size_t>(i)])
          I.fallback(i, tick, "unusable measurement in the fleet", out);
      return out;
    }
    I.solve_centralized(tick, meas, positions, out);
    return out;
  }
  if (I.commit) {
    // the commit protocol (robust_design.md §8.2): check each updating vehicle's pending plan
    // first (in the order of `who`), then solve, then send the messages
    I.record_update_states(who, tick, measured, usable);
    for (int i : who) I.commit_update(i, tick, out);
    for (int i : who) I.commit_now[static_cast<size_t>(i)] = I.commit_ready(i, tick, who);
    I.solve_group(who, usable, tick, meas, positions, out);
    // a plan made with every relevant message in is checked at once and acts at once; if the
    // check refuses it the vehicle flies its committed plan
    for (int i : who) {
      const size_t si = static_cast<size_t>(i);
      if (!I.commit_now[si] || I.pending[si].empty() || I.pending_stamp[si] != tick) continue;
      if (I.commit_check(i, tick, out)) continue;
      const Eigen::VectorXd u = command_at(I.plans[si], tick);
      I.commands[si] = u;
      for (auto& [v, c] : out.new_commands)
        if (v == i) c = u;
    }
    I.post_messages(who, tick);
    return out;
  }
  I.solve_group(who, usable, tick, meas, positions, out);
  return out;
}

void FormationController::mark_lost(int vehicle) {
  auto& I = *impl_;
  if (vehicle < 0 || vehicle >= I.m)
    throw std::out_of_range("FormationController::mark_lost: vehicle " + std::to_string(vehicle) +
                            " out of range [0, " + std::to_string(I.m) + ")");
  const size_t v = static_cast<size_t>(vehicle);
  if (I.lost[v]) return;
  const FormationTree before = I.tasks.tree_of(vehicle);
  I.lost[v] = true;
  I.tasks.remove_vehicle(vehicle);
  // its broadcast plan is gone: nobody samples it, nothing draws it
  I.plans[v] = Plan{};
  I.plan_margin[v].clear();
  // nobody hears from it any more; what it had received does not matter
  I.mailbox.remove_vehicle(vehicle);
  if (I.commit) {
    I.pending[v] = Plan{};
    I.pending_margin[v].clear();
  }
  I.choices[v].clear();
  I.neighbour_sets[v].clear();
  auto name = [&](int i) { return "'" + I.vehicles[static_cast<size_t>(i)].name + "'"; };
  std::string text = name(vehicle) + " lost: ";
  if (before.members.size() == 1) {
    text += "it was the last of group '" + before.group + "', which is gone";
  } else {
    const int other = before.members[before.members[0] == vehicle ? 1 : 0];
    const FormationTree& after = I.tasks.tree_of(other);
    if (before.leader == vehicle)
      text += "leader of group '" + before.group + "'; " + name(after.leader) +
              " leads it to its target, the others keep their slots";
    else
      text += "removed from group '" + before.group + "', the others keep their slots";
  }
  I.lost_notes.emplace_back(vehicle, text);
}

bool FormationController::is_lost(int vehicle) const {
  return vehicle >= 0 && vehicle < impl_->m && impl_->lost[static_cast<size_t>(vehicle)];
}

const std::vector<Plan>& FormationController::plans() const { return impl_->plans; }
const std::vector<Eigen::VectorXd>& FormationController::commands() const {
  return impl_->commands;
}
const std::vector<FormationTree>& FormationController::formation() const {
  return impl_->tasks.formation();
}
const std::vector<std::vector<int>>& FormationController::neighbours() const {
  return impl_->neighbour_sets;
}
const ControllerConfig& FormationController::config() const { return impl_->cfg; }
const UpdateSequence& FormationController::update_sequence() const { return impl_->schedule; }

const Ingredients& FormationControllerImpl::first_ingredients(int i, std::vector<int64_t>* period) {
  const int L = cfg.scheme == Scheme::multiplexed ? static_cast<int>(schedule.gaps(i).size()) : 1;
  int64_t first = 0;
  while (first < schedule.period()) {
    const auto who = schedule.updating_at(first, Scheme::multiplexed);
    if (std::find(who.begin(), who.end(), i) != who.end()) break;
    ++first;
  }
  std::vector<int64_t> steps = schedule.step_ticks(i, first, std::max(L, 1), cfg.scheme);
  if (period != nullptr) *period = steps;
  const FormationTree& tree = tasks.tree_of(i);
  return ingredients(i, tree.leader == i, steps, tree.target_m);
}

std::vector<VehicleRobustness> FormationController::robustness() {
  auto& I = *impl_;
  std::vector<VehicleRobustness> out;
  for (int i = 0; i < I.m; ++i) {
    VehicleRobustness r;
    r.vehicle = i;
    try {
      const Ingredients& ing = I.first_ingredients(i, &r.step_ticks);
      r.position_margin_m =
          I.cfg.robust ? ing.inf_margin : std::vector<double>(ing.inf_margin.size(), 0.0);
      r.d_safe_tightened_m =
          I.cfg.d_safe_m + 2.0 * (r.position_margin_m.empty() ? 0.0 : r.position_margin_m.back());
      r.nominal_spectral_radius = ing.t.uncertainty.nominal_spectral_radius;
      r.worst_spectral_radius = ing.t.uncertainty.worst_spectral_radius;
      r.schur_all_vertices = ing.t.uncertainty.schur_all_vertices;
      r.terminal_set_nonempty = ing.have_hold;
      r.terminal_hold_radius_m = ing.hold_radius_m;
      r.terminal_hold_radius_min_m = ing.hold_radius_min_m;
      r.radio_reach_hover_m = reach_radius(ing.reach, 0.0, 0.0, /*from_measurement=*/false);
    } catch (const std::exception&) {
      r.schur_all_vertices = false;
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace skein::controller
