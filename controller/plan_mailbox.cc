// Plans over a radio (plan_mailbox.h): the staleness widening of a received plan, and the
// mailboxes of a fleet (PlanMailbox) the FormationController calls around each tick.
#include "controller/plan_mailbox.h"

#include <algorithm>
#include <cmath>

namespace skein::controller {

double plan_max_speed_mps(const Plan& plan) {
  if (plan.empty()) return 0.0;
  const int d = plan.dims();
  double v = 0.0;
  for (const auto& x : plan.x) v = std::max(v, x.segment(d, d).cwiseAbs().maxCoeff());
  for (size_t k = 0; k + 1 < plan.x.size() && k + 1 < plan.t_ticks.size(); ++k) {
    const double dt = static_cast<double>(plan.t_ticks[k + 1] - plan.t_ticks[k]) * plan.tick_s;
    if (dt > 0.0)
      v = std::max(v, (plan.x[k + 1].head(d) - plan.x[k].head(d)).cwiseAbs().maxCoeff() / dt);
  }
  return std::isfinite(v) ? v : 0.0;
}

void widen_for_staleness(Plan& plan, std::vector<double>& margins, int64_t stale_ticks) {
  if (stale_ticks <= 0 || plan.empty()) return;
  const double extra = plan_max_speed_mps(plan) * static_cast<double>(stale_ticks) * plan.tick_s;
  if (margins.empty()) margins.assign(plan.t_ticks.size(), 0.0);
  for (double& m : margins) m += extra;
  if (plan.hold_box_m >= 0.0) plan.hold_box_m += extra;
}

void PlanMailbox::set_channel(PlanChannel channel) {
  channel_ = std::move(channel);
  if (!channel_) {
    mailbox_.clear();
    in_flight_.clear();
    newest_.clear();
    packets_.clear();
    commit_ = false;
  }
}

namespace {

bool same_vectors(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k)
    if (a[k].size() != b[k].size() || a[k] != b[k]) return false;
  return true;
}

// what a neighbour could tell apart: a new solve, a fallback's changed tail
bool same_plan(const Plan& a, const Plan& b) {
  return a.start_tick == b.start_tick && a.from_fallback == b.from_fallback &&
         a.t_ticks == b.t_ticks && a.hold_box_m == b.hold_box_m && same_vectors(a.x, b.x) &&
         same_vectors(a.u, b.u) && a.terminal_point_m.size() == b.terminal_point_m.size() &&
         a.terminal_point_m == b.terminal_point_m;
}

}  // namespace

void PlanMailbox::seed(int64_t tick, const std::vector<Plan>& plans,
                       const std::vector<std::vector<double>>& plan_margin) {
  m_ = static_cast<int>(plans.size());
  mailbox_.assign(static_cast<size_t>(m_), std::vector<ReceivedPlan>(static_cast<size_t>(m_)));
  sent_plan_ = plans;
  last_sent_tick_.assign(static_cast<size_t>(m_), -1);
  for (int j = 0; j < m_; ++j)
    for (int r = 0; r < m_; ++r)
      if (r != j)
        mailbox_[static_cast<size_t>(r)][static_cast<size_t>(j)] = {
            plans[static_cast<size_t>(j)], plan_margin[static_cast<size_t>(j)], tick, -1};
  if (!commit_) return;
  gone_.assign(static_cast<size_t>(m_), false);
  newest_.assign(static_cast<size_t>(m_), std::vector<MessagePtr>(static_cast<size_t>(m_)));
  for (int j = 0; j < m_; ++j) {
    PlanMessage msg;
    msg.sender = j;
    msg.stamp = -1;
    msg.committed = plans[static_cast<size_t>(j)];
    msg.committed_margin = plan_margin[static_cast<size_t>(j)];
    auto shared = std::make_shared<const PlanMessage>(std::move(msg));
    for (int r = 0; r < m_; ++r) newest_[static_cast<size_t>(r)][static_cast<size_t>(j)] = shared;
  }
}

void PlanMailbox::set_commit(bool relay) {
  commit_ = true;
  relay_ = relay;
}

void PlanMailbox::set_clock_offset(int vehicle, int64_t ticks) {
  if (ticks == clock_of(vehicle)) return;
  if (clock_offset_.size() <= static_cast<size_t>(vehicle))
    clock_offset_.resize(static_cast<size_t>(vehicle) + 1, 0);
  clock_offset_[static_cast<size_t>(vehicle)] = ticks;
}

void PlanMailbox::post(PlanMessage message) {
  if (newest_.empty()) return;
  const size_t i = static_cast<size_t>(message.sender);
  // dated by the sender's clock (a clock_offset fault; 0 otherwise)
  if (const int64_t off = clock_of(message.sender); off != 0) {
    message.stamp += off;
    if (!message.committed.empty()) message.committed.start_tick += off;
    if (!message.pending.empty()) message.pending.start_tick += off;
  }
  ++radio_.broadcasts;
  newest_[i][i] = std::make_shared<const PlanMessage>(std::move(message));
}

void PlanMailbox::transmit(int64_t tick, const std::vector<bool>& lost) {
  if (newest_.empty()) return;
  for (int k = 0; k < m_; ++k) {
    if (lost[static_cast<size_t>(k)] || gone_[static_cast<size_t>(k)]) continue;
    // the packet: k's own newest message, and with the relay the newest it holds of the others
    auto msgs = std::make_shared<std::vector<MessagePtr>>();
    for (int j = 0; j < m_; ++j) {
      if (j != k && (!relay_ || lost[static_cast<size_t>(j)] || gone_[static_cast<size_t>(j)]))
        continue;
      const MessagePtr& mp = newest_[static_cast<size_t>(k)][static_cast<size_t>(j)];
      if (mp) msgs->push_back(mp);
    }
    const std::shared_ptr<const std::vector<MessagePtr>> packet = std::move(msgs);
    for (int r = 0; r < m_; ++r) {
      if (r == k || lost[static_cast<size_t>(r)] || gone_[static_cast<size_t>(r)]) continue;
      const PlanDelivery dl = channel_(k, r, tick);
      if (!dl.delivered) {
        ++radio_.dropped;
        continue;
      }
      packets_.push_back({r, tick + 1 + std::max<int64_t>(0, dl.delay_ticks), packet});
    }
  }
}

const PlanMessage* PlanMailbox::newest(int receiver, int sender) const {
  if (newest_.empty()) return nullptr;
  return newest_[static_cast<size_t>(receiver)][static_cast<size_t>(sender)].get();
}

void PlanMailbox::deliver(int64_t tick) {
  if (mailbox_.empty()) return;
  if (commit_) {
    std::vector<Packet> waiting;
    for (auto& pk : packets_) {
      if (pk.usable_tick > tick) {
        waiting.push_back(std::move(pk));
        continue;
      }
      for (const MessagePtr& mp : *pk.messages) {
        if (gone_[static_cast<size_t>(mp->sender)] || mp->sender == pk.receiver) continue;
        MessagePtr& slot =
            newest_[static_cast<size_t>(pk.receiver)][static_cast<size_t>(mp->sender)];
        // the newest wins (arrivals in any order, R2)
        if (!slot || mp->stamp > slot->stamp) slot = mp;
      }
    }
    packets_ = std::move(waiting);
    return;
  }
  std::vector<InFlight> waiting;
  for (auto& f : in_flight_) {
    if (f.received.usable_tick > tick) {
      waiting.push_back(std::move(f));
      continue;
    }
    ReceivedPlan& box = mailbox_[static_cast<size_t>(f.receiver)][static_cast<size_t>(f.sender)];
    // the newest wins (with varying delays an older broadcast can arrive after a newer one)
    if (box.plan.empty() || f.received.sent_tick > box.sent_tick) box = std::move(f.received);
  }
  in_flight_ = std::move(waiting);
}

void PlanMailbox::broadcast(int64_t tick, const std::vector<Plan>& plans,
                            const std::vector<std::vector<double>>& plan_margin,
                            const std::vector<bool>& lost) {
  if (mailbox_.empty() || commit_) return;
  for (int j = 0; j < m_; ++j) {
    const Plan& p = plans[static_cast<size_t>(j)];
    if (lost[static_cast<size_t>(j)] || p.empty()) continue;
    if (same_plan(p, sent_plan_[static_cast<size_t>(j)])) continue;
    sent_plan_[static_cast<size_t>(j)] = p;
    last_sent_tick_[static_cast<size_t>(j)] = tick;
    ++radio_.broadcasts;
    // dated by the sender's clock (a clock_offset fault; 0 otherwise): the plan's times and the
    // tick the receivers judge its age by
    const int64_t off = clock_of(j);
    Plan dated;
    if (off != 0) {
      dated = p;
      dated.start_tick += off;
    }
    const Plan& sent = off != 0 ? dated : p;
    for (int r = 0; r < m_; ++r) {
      if (r == j || lost[static_cast<size_t>(r)]) continue;
      const PlanDelivery dl = channel_(j, r, tick);
      if (!dl.delivered) {
        ++radio_.dropped;
        continue;
      }
      in_flight_.push_back({r,
                            j,
                            {sent, plan_margin[static_cast<size_t>(j)],
                             tick + 1 + std::max<int64_t>(0, dl.delay_ticks), tick + off}});
    }
  }
}

void PlanMailbox::receiver_view(int i, const std::vector<Plan>& snapshot,
                                const std::vector<std::vector<double>>& snap_margin,
                                const std::vector<bool>& lost, bool stale_plan_margin,
                                std::vector<Plan>* view,
                                std::vector<std::vector<double>>* view_margin) {
  *view = snapshot;
  *view_margin = snap_margin;
  if (mailbox_.empty()) return;
  for (int j = 0; j < m_; ++j) {
    if (j == i || lost[static_cast<size_t>(j)]) continue;
    const ReceivedPlan& got = mailbox_[static_cast<size_t>(i)][static_cast<size_t>(j)];
    Plan& v = (*view)[static_cast<size_t>(j)];
    std::vector<double>& vm = (*view_margin)[static_cast<size_t>(j)];
    const Plan& latest = snapshot[static_cast<size_t>(j)];
    if (got.plan.empty() || latest.empty()) continue;
    // ticks by which i's plan of j is older than the one it would hold with a perfect radio
    // (j's latest broadcast before this tick; the receiver can tell from the update sequence)
    const int64_t stale = last_sent_tick_[static_cast<size_t>(j)] - got.sent_tick;
    v = got.plan;
    vm = got.margin_m;
    if (stale > 0) {
      ++radio_.stale_views;
      radio_.max_stale_ticks = std::max(radio_.max_stale_ticks, stale);
      if (stale_plan_margin) widen_for_staleness(v, vm, stale);
    }
  }
}

void PlanMailbox::remove_vehicle(int vehicle) {
  const size_t v = static_cast<size_t>(vehicle);
  std::erase_if(in_flight_, [vehicle](const InFlight& f) {
    return f.sender == vehicle || f.receiver == vehicle;
  });
  for (auto& box : mailbox_) box[v] = ReceivedPlan{};
  if (!newest_.empty()) {
    gone_[v] = true;
    std::erase_if(packets_, [vehicle](const Packet& p) { return p.receiver == vehicle; });
    for (auto& row : newest_) row[v].reset();
  }
}

const Plan& PlanMailbox::received(int receiver, int sender, const std::vector<Plan>& latest) const {
  if (mailbox_.empty() || receiver == sender) return latest[static_cast<size_t>(sender)];
  if (!newest_.empty()) {
    const PlanMessage* m = newest(receiver, sender);
    return m != nullptr ? m->committed : latest[static_cast<size_t>(sender)];
  }
  return mailbox_[static_cast<size_t>(receiver)][static_cast<size_t>(sender)].plan;
}

}  // namespace skein::controller
