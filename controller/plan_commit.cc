// The commit protocol over a radio (docs/robust_design.md §8): every vehicle flies a committed
// plan; the plan it makes at an update acts one update later, and only if, at that update, it is
// clear of every relevant vehicle's latest message (§8.2 step 1); otherwise it is aborted and the
// committed plan flies on. The invariant "committed plans are pairwise clear" (§8.4) then holds
// for any loss and delay pattern, and the shifted committed plan is always a feasible point (§8.5).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "controller/formation_controller_impl.h"
#include "controller/neighbours.h"

namespace skein::controller {

namespace {

// R4: the updates each vehicle remembers of the others (a few periods are enough: a check looks
// back one update of its own)
constexpr size_t kUpdatesKept = 16;

// a vehicle's latest update not after `tick`, from the ones remembered (R4; −1: none, the tick-0
// plans known to all)
int64_t latest_update(const std::vector<int64_t>& ticks, int64_t tick) {
  int64_t need = -1;
  for (int64_t u : ticks)
    if (u <= tick) need = std::max(need, u);
  return need;
}

}  // namespace

void FormationControllerImpl::seed_radio(int64_t tick) {
  // the protocol needs boxes beyond every horizon (Clear, §8.2) and plans made at updates
  commit = plan_commit_applies(cfg);
  for (int i = 0; i < m; ++i)
    if (!lost[static_cast<size_t>(i)] && plans[static_cast<size_t>(i)].hold_box_m < 0.0)
      commit = false;
  if (commit) mailbox.set_commit(cfg.plan_relay);
  mailbox.seed(tick, plans, plan_margin);
  pending.assign(static_cast<size_t>(m), Plan{});
  pending_margin.assign(static_cast<size_t>(m), {});
  pending_stamp.assign(static_cast<size_t>(m), -1);
  update_ticks.assign(static_cast<size_t>(m), {});
  commit_now.assign(static_cast<size_t>(m), 0);
  update_state.assign(static_cast<size_t>(m), Eigen::VectorXd::Constant(nx, std::nan("")));
  update_state_tick.assign(static_cast<size_t>(m), tick);
  reach_of.assign(static_cast<size_t>(m), PlanReach{});
  for (int i = 0; i < m && commit; ++i) {
    if (lost[static_cast<size_t>(i)]) continue;
    try {
      reach_of[static_cast<size_t>(i)] = first_ingredients(i).reach;
    } catch (const std::exception&) {
      // no ingredients: the empty reach (not valid) keeps it relevant to everyone until its first
      // plan's ingredients widen it (vehicle_solve.cc)
    }
  }
}

void FormationControllerImpl::record_update_states(const std::vector<int>& who, int64_t tick,
                                                   const std::vector<VehicleMeasurement>& measured,
                                                   const std::vector<bool>& usable) {
  if (!commit) return;
  for (int i : who) {
    const size_t si = static_cast<size_t>(i);
    update_state[si] = usable[si] ? measured[si].x : Eigen::VectorXd::Constant(nx, std::nan(""));
    update_state_tick[si] = tick;
  }
}

bool FormationControllerImpl::commit_relevant(int i, int j, const OwnBounds* own) const {
  // §8.8: every plan of j not yet checked against i's plan — j's committed plan and its pending
  // one — has a grid instant at j's latest update s, where its nominal state is within R_N of the
  // state measured then; from there it travels at most D_j by its own model and rows and extends
  // by its margin and box: it lies within ρ_j of p_j(s). i's plan: its own box from now on when it
  // is made (`own`), else one about to be made from i's state now, within ρ_i of p_i(now).
  const size_t si = static_cast<size_t>(i), sj = static_cast<size_t>(j);
  // an engaged (wingman, parent) pair is checked for range whatever its distance (A7, §8.2 step
  // 1): the connectivity rows of both sides rest on it
  if (commit_engaged(i, j)) return true;
  const Eigen::VectorXd& xj = update_state[sj];
  if (!xj.allFinite() || !reach_of[sj].valid) return true;  // unknown: relevant
  // the reference instant must be a grid instant (or beyond the horizon) of both plans: a changed
  // schedule can leave an older plan's grid elsewhere
  const int64_t s = update_state_tick[sj];
  auto on_grid = [s](const Plan& p) {
    if (p.empty() || p.t_ticks.empty()) return true;
    const int64_t rel = s - p.start_tick;
    return rel >= p.t_ticks.back() ||
           std::find(p.t_ticks.begin(), p.t_ticks.end(), rel) != p.t_ticks.end();
  };
  if (!on_grid(plans[sj]) || !on_grid(pending[sj])) return true;
  const AutopilotModel& mj = vehicles[sj].model;
  auto speed = [&](const AutopilotModel& mod, const Eigen::VectorXd& x, double* acc) {
    *acc =
        mod.has_lag() ? x.segment(2 * static_cast<Eigen::Index>(d), d).cwiseAbs().maxCoeff() : 0.0;
    return cfg.plan_velocities ? velocity_of(mod, x).cwiseAbs().maxCoeff() : -1.0;
  };
  double aj = 0.0;
  const double vj = speed(mj, xj, &aj);
  const double rho_j = reach_radius(reach_of[sj], vj, aj, /*from_measurement=*/false);
  const Eigen::VectorXd pj = xj.head(d);
  double gap = 0.0;  // ∞-distance from p_j(s) to i's plan's box
  if (own != nullptr) {
    gap = ((own->lo - pj).cwiseMax(pj - own->hi)).cwiseMax(0.0).maxCoeff();
  } else {
    const Eigen::VectorXd& xi = update_state[si];
    if (!xi.allFinite() || !reach_of[si].valid) return true;
    double ai = 0.0;
    const double vi = speed(vehicles[si].model, xi, &ai);
    const double rho_i = reach_radius(reach_of[si], vi, ai, /*from_measurement=*/true);
    gap = std::max(0.0, (xi.head(d) - pj).cwiseAbs().maxCoeff() - rho_i);
  }
  return !(gap > cfg.d_safe_m + rho_j);
}

bool FormationControllerImpl::commit_engaged(int a, int b) const {
  auto child_of = [&](int c, int p) {
    return connect_engaged[static_cast<size_t>(c)] == p && tasks.tree_of(c).parent_of(c) == p;
  };
  return child_of(a, b) || child_of(b, a);
}

int64_t FormationControllerImpl::acts_from(int j, int64_t stamp) const {
  const std::vector<int64_t> next = schedule.step_ticks(j, stamp, 1, cfg.scheme);
  return stamp + (next.empty() ? 1 : next.front());
}

void FormationControllerImpl::commit_update(int i, int64_t tick, TickOutput& out) {
  auto& ticks = update_ticks[static_cast<size_t>(i)];
  ticks.push_back(tick);
  if (ticks.size() > kUpdatesKept) ticks.erase(ticks.begin());
  commit_check(i, tick, out);
}

const PlanMessage* FormationControllerImpl::message_of_update(int i, int j, int64_t tick,
                                                              int64_t* need) const {
  *need = latest_update(update_ticks[static_cast<size_t>(j)], tick);
  const PlanMessage* msg = mailbox.newest(i, j);
  return msg != nullptr && msg->stamp >= *need ? msg : nullptr;
}

std::string FormationControllerImpl::commit_conflict(int i, const Plan& p,
                                                     const std::vector<double>& mp, int j,
                                                     const Plan& q, const std::vector<double>& mq,
                                                     int64_t from) const {
  if (!plans_clear(p, mp, q, mq, cfg.d_safe_m, from)) return "not clear of ";
  if (commit_engaged(i, j) && !plans_in_range_from(p, mp, q, mq, cfg.d_com_m, from))
    return "out of range of ";
  return "";
}

bool FormationControllerImpl::commit_ready(int i, int64_t tick, const std::vector<int>& who) const {
  for (int j = 0; j < m; ++j) {
    if (j == i || lost[static_cast<size_t>(j)] || !commit_relevant(i, j)) continue;
    if (std::find(who.begin(), who.end(), j) != who.end()) return false;  // its plan is not in
    int64_t need = 0;
    if (message_of_update(i, j, tick, &need) == nullptr) return false;
  }
  return true;
}

bool FormationControllerImpl::commit_check(int i, int64_t tick, TickOutput& out) {
  const size_t si = static_cast<size_t>(i);
  Plan& P = pending[si];
  if (P.empty()) return false;
  const int64_t made = pending_stamp[si];
  const std::vector<double>& mP = pending_margin[si];
  RadioStats& st = mailbox.stats_mut();
  auto name = [&](int k) { return "'" + vehicles[static_cast<size_t>(k)].name + "'"; };
  std::string why;
  bool missing = false;
  OwnBounds own;
  const bool bounded = plan_bounds_from(P, mP, tick, &own.lo, &own.hi);
  for (int j = 0; j < m && why.empty(); ++j) {
    if (j == i || lost[static_cast<size_t>(j)] || !commit_relevant(i, j, bounded ? &own : nullptr))
      continue;
    // the message of j's latest update not after P was made
    int64_t need = 0;
    const PlanMessage* msg = message_of_update(i, j, made, &need);
    if (msg == nullptr) {
      missing = true;
      why = "no message from " + name(j) + " of its update at tick " + std::to_string(need);
      break;
    }
    why = commit_conflict(i, P, mP, j, msg->committed, msg->committed_margin, tick);
    if (!why.empty()) {
      why += "the committed plan of " + name(j) + " (its message of tick " +
             std::to_string(msg->stamp) + ")";
      break;
    }
    // (a message newer than `need` says through its committed plan what became of the pending)
    if (msg->stamp == need && !msg->pending.empty()) {
      why = commit_conflict(i, P, mP, j, msg->pending, msg->pending_margin,
                            std::max(tick, acts_from(j, msg->stamp)));
      if (!why.empty())
        why += "the pending plan of " + name(j) + " made at tick " + std::to_string(msg->stamp);
    }
  }
  const bool ok = why.empty();
  if (ok) {
    plans[si] = std::move(P);
    plan_margin[si] = pending_margin[si];
    ++st.commits;
  } else {
    ++(missing ? st.aborts_missing : st.aborts_conflict);
    out.events.push_back(event(tick, ControllerEventKind::plan_aborted, i,
                               "plan made at tick " + std::to_string(made) + ": " + why));
  }
  P = Plan{};
  pending_margin[si].clear();
  return ok;
}

void FormationControllerImpl::commit_view(int i, int64_t tick, std::vector<Plan>* view,
                                          std::vector<std::vector<double>>* view_margin,
                                          PendingViews* pend) {
  const size_t si = static_cast<size_t>(i);
  const size_t n = static_cast<size_t>(m);
  view->assign(n, Plan{});
  view_margin->assign(n, {});
  pend->plans.assign(n, Plan{});
  pend->margins.assign(n, {});
  pend->from_tick.assign(n, 0);
  (*view)[si] = plans[si];
  (*view_margin)[si] = plan_margin[si];
  for (int j = 0; j < m; ++j) {
    const size_t sj = static_cast<size_t>(j);
    if (j == i || lost[sj]) continue;
    const PlanMessage* msg = mailbox.newest(i, j);
    if (msg == nullptr) continue;
    (*view)[sj] = msg->committed;
    (*view_margin)[sj] = msg->committed_margin;
    if (msg->pending.empty()) continue;
    // a pending plan not clear of i's committed one from the tick it can act cannot commit
    // (§8.4): leave it out, so that the shifted committed plan stays a feasible point (§8.5)
    // (the test j's own check of it makes against i's committed plan: commit_conflict)
    const int64_t from = std::max(tick, acts_from(j, msg->stamp));
    if (commit_conflict(i, plans[si], plan_margin[si], j, msg->pending, msg->pending_margin, from)
            .empty()) {
      pend->plans[sj] = msg->pending;
      pend->margins[sj] = msg->pending_margin;
      pend->from_tick[sj] = from;
    }
  }
}

void FormationControllerImpl::post_messages(const std::vector<int>& who, int64_t tick) {
  for (int i : who) {
    const size_t si = static_cast<size_t>(i);
    if (lost[si]) continue;
    PlanMessage msg;
    msg.sender = i;
    msg.stamp = tick;
    msg.committed = plans[si];
    msg.committed_margin = plan_margin[si];
    msg.pending = pending[si];
    msg.pending_margin = pending_margin[si];
    mailbox.post(std::move(msg));
  }
}

}  // namespace skein::controller
