// The commit protocol over a radio (docs/robust_design.md §8): every vehicle flies a committed
// plan; the plan it makes at an update acts one update later, and only if, at that update, it is
// clear of every relevant vehicle's latest message (§8.2 step 1); otherwise it is aborted and the
// committed plan flies on. The invariant "committed plans are pairwise clear" (§8.4) then holds
// for any loss and delay pattern, and the shifted committed plan is always a feasible point (§8.5).
#include <algorithm>
#include <string>
#include <utility>

#include "controller/formation_controller_impl.h"
#include "controller/neighbours.h"

namespace skein::controller {

namespace {

// R4: the updates each vehicle remembers of the others (a few periods are enough: a check looks
// back one update of its own)
constexpr size_t kUpdatesKept = 16;

int64_t max_gap_ticks(const UpdateSequence& schedule, int vehicle) {
  int64_t g = 1;
  for (int64_t s : schedule.gaps(vehicle)) g = std::max(g, s);
  return g;
}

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
}

bool FormationControllerImpl::commit_relevant(int i, int j,
                                              const std::vector<Eigen::VectorXd>& positions,
                                              const OwnBounds* own) const {
  // §8.3: every plan of j not yet checked against i's plan — j's committed plan and its pending
  // one, whose inputs up to now are the committed plan's — is at p_j(now) within its margin now
  // and has at most a horizon left, so it lies within ρ_j = v T_N + r_j of p_j(now) (∞-norm, per
  // axis; a plan point moves at most v per axis: the velocity bound at the grid points plus half a
  // step's acceleration in between). i's plan: its own box from now on when it is made (`own`),
  // else one about to be made from p_i(now), within v T_N + r_i.
  const Eigen::VectorXd& pi = positions[static_cast<size_t>(i)];
  const Eigen::VectorXd& pj = positions[static_cast<size_t>(j)];
  if (!pi.allFinite() || !pj.allFinite()) return true;  // unknown: relevant
  const double gi = static_cast<double>(max_gap_ticks(schedule, i)) * cfg.tick_s;
  const double gj = static_cast<double>(max_gap_ticks(schedule, j)) * cfg.tick_s;
  const double v = cfg.limits.v_max_mps + 0.5 * cfg.limits.a_max_mps2 * std::max(gi, gj);
  auto tube = [&](int k) {
    const Plan& c = plans[static_cast<size_t>(k)];
    const auto& mk = plan_margin[static_cast<size_t>(k)];
    double r = std::max(c.hold_box_m, 0.0);
    for (double x : mk) r = std::max(r, x);
    const Plan& p = pending[static_cast<size_t>(k)];
    if (!p.empty()) r = std::max(r, p.hold_box_m);
    for (double x : pending_margin[static_cast<size_t>(k)]) r = std::max(r, x);
    return r;
  };
  const double T = static_cast<double>(cfg.horizon);
  const double rho_j = v * T * gj + tube(j);
  double gap = 0.0;  // ∞-distance from p_j to i's plan's box
  if (own != nullptr) {
    gap = ((own->lo - pj).cwiseMax(pj - own->hi)).cwiseMax(0.0).maxCoeff();
  } else {
    gap = std::max(0.0, (pi - pj).cwiseAbs().maxCoeff() - (v * T * gi + tube(i)));
  }
  return gap <= cfg.d_safe_m + rho_j;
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

void FormationControllerImpl::commit_update(int i, int64_t tick,
                                            const std::vector<Eigen::VectorXd>& positions,
                                            TickOutput& out) {
  auto& ticks = update_ticks[static_cast<size_t>(i)];
  ticks.push_back(tick);
  if (ticks.size() > kUpdatesKept) ticks.erase(ticks.begin());
  commit_check(i, tick, positions, out);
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

bool FormationControllerImpl::commit_ready(int i, int64_t tick, const std::vector<int>& who,
                                           const std::vector<Eigen::VectorXd>& positions) const {
  for (int j = 0; j < m; ++j) {
    if (j == i || lost[static_cast<size_t>(j)] || !commit_relevant(i, j, positions)) continue;
    if (std::find(who.begin(), who.end(), j) != who.end()) return false;  // its plan is not in
    int64_t need = 0;
    if (message_of_update(i, j, tick, &need) == nullptr) return false;
  }
  return true;
}

bool FormationControllerImpl::commit_check(int i, int64_t tick,
                                           const std::vector<Eigen::VectorXd>& positions,
                                           TickOutput& out) {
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
    if (j == i || lost[static_cast<size_t>(j)] ||
        !commit_relevant(i, j, positions, bounded ? &own : nullptr))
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
