// Plans over a radio (docs/mpc.md "Stale plans"): by default every vehicle reads its neighbours'
// latest broadcast plans (the paper's perfect communication). With a PlanChannel set
// (FormationController::set_plan_channel) each broadcast goes to each other vehicle through the
// channel, which says whether and how late it arrives; every vehicle then plans against the newest
// plan it has received from each other vehicle (its mailbox), re-sampled on its own time grid by
// absolute time, and widens that neighbour's margins for the plan's staleness. PlanMailbox holds
// that state for a fleet; the FormationController calls it around each tick.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "controller/plan.h"

namespace skein::controller {

// What happens on one link to one broadcast: lost, or usable by the receiver `delay_ticks` ticks
// later than without a fault (a plan broadcast at tick t is first used at tick t + 1 + delay_ticks;
// delay 0 is the perfect radio: the next tick, as without a channel). Negative delays count as 0.
struct PlanDelivery {
  bool delivered = true;
  int64_t delay_ticks = 0;
};
// Called once per (broadcast, receiver), in a fixed order (tick, then sender, then receiver in
// index order), from on_tick: a channel that draws random numbers is deterministic.
using PlanChannel = std::function<PlanDelivery(int sender, int receiver, int64_t tick)>;

// A plan as one vehicle received it from another.
struct ReceivedPlan {
  Plan plan;                     // empty: nothing received yet
  std::vector<double> margin_m;  // the sender's robust ∞ margins per grid point (empty: zeros)
  int64_t usable_tick = 0;       // the tick from which the receiver uses it
  int64_t sent_tick = -1;        // the tick it was broadcast (−1: known before the flight)
};

// A vehicle's message in the commit protocol (docs/robust_design.md §8.1 R1): sent at each of its
// updates, re-sent every tick and relayed by the others until a newer one replaces it.
struct PlanMessage {
  int sender = -1;
  int64_t stamp = -1;  // the update it was made at (−1: the tick-0 hold plans, known to all)
  Plan committed;      // the plan the sender flies
  std::vector<double> committed_margin;
  Plan pending;  // the plan it made at `stamp`, committed or aborted at its next update (empty:
                 // its solve failed)
  std::vector<double> pending_margin;
};

struct RadioStats {
  int64_t broadcasts = 0;       // new or changed plans sent (each to every other vehicle); in the
                                // commit protocol: messages made (one per update)
  int64_t dropped = 0;          // (broadcast, receiver) pairs the channel did not deliver; in the
                                // commit protocol: packets (link, tick) lost
  int64_t stale_views = 0;      // (solve, sender) pairs planned against an older plan than the
                                // sender's latest broadcast
  int64_t max_stale_ticks = 0;  // the largest such age difference, ticks
  // the commit protocol (robust_design.md §8)
  int64_t commits = 0;          // pending plans committed at the check
  int64_t aborts_missing = 0;   // aborted: a relevant vehicle's message was missing
  int64_t aborts_conflict = 0;  // aborted: not clear of a relevant vehicle's plan
};

// The largest per-axis speed a plan flies: its predicted |v|∞ at the grid points and |Δp|∞/Δt over
// its linear segments (what sample_position interpolates), m/s. 0 for an empty plan.
double plan_max_speed_mps(const Plan& plan);

// The staleness widening (docs/mpc.md "Stale plans"): a plan `stale_ticks` ticks older than the
// sender's latest broadcast stands for a vehicle that may be up to v̂ · stale_ticks · τ (per axis)
// off it, v̂ = plan_max_speed_mps: that is added to every margin and to the hover box. margins
// (empty = zeros) is resized to the plan's grid. Nothing changes for stale_ticks ≤ 0.
void widen_for_staleness(Plan& plan, std::vector<double>& margins, int64_t stale_ticks);

// The radio between m vehicles (FormationController::set_plan_channel): mailbox[receiver][sender],
// the broadcasts on their way, the plan each vehicle last sent and when (−1: before the flight).
// Without a channel, or before seed(), it is inert and every vehicle reads the latest broadcasts.
class PlanMailbox {
 public:
  // An empty channel also empties the mailboxes and what is on its way.
  void set_channel(PlanChannel channel);
  bool has_channel() const { return static_cast<bool>(channel_); }
  bool seeded() const { return !mailbox_.empty(); }
  const RadioStats& stats() const { return radio_; }

  // the tick-0 hold plans: known to all before the flight
  void seed(int64_t tick, const std::vector<Plan>& plans,
            const std::vector<std::vector<double>>& plan_margin);
  // broadcasts usable from `tick` into the mailboxes
  void deliver(int64_t tick);
  // new or changed plans into the channel (not from, nor to, a lost vehicle)
  void broadcast(int64_t tick, const std::vector<Plan>& plans,
                 const std::vector<std::vector<double>>& plan_margin,
                 const std::vector<bool>& lost);
  // what receiver i plans against: the snapshot with the others' plans from its mailbox, widened
  // for staleness (widen_for_staleness) when `stale_plan_margin`
  void receiver_view(int i, const std::vector<Plan>& snapshot,
                     const std::vector<std::vector<double>>& snap_margin,
                     const std::vector<bool>& lost, bool stale_plan_margin, std::vector<Plan>* view,
                     std::vector<std::vector<double>>* view_margin);
  // the sender's clock minus the common tick: what it sends from now on is dated by its clock
  void set_clock_offset(int vehicle, int64_t ticks);
  // the vehicle is gone (FormationController::mark_lost): nothing more to or from it
  void remove_vehicle(int vehicle);
  // the newest plan `receiver` holds from `sender`; `latest` (the broadcasts) when not seeded
  const Plan& received(int receiver, int sender, const std::vector<Plan>& latest) const;

  // ---- the commit protocol (robust_design.md §8): messages instead of plans
  // On (before seed): every vehicle's newest message is re-sent every tick on every link, with
  // `relay` also the newest message it holds from each other vehicle (a mesh, R3).
  void set_commit(bool relay);
  // a vehicle's new message (at its update)
  void post(PlanMessage message);
  // this tick's packets into the channel: one per link (sender, receiver) and tick, in index order
  void transmit(int64_t tick, const std::vector<bool>& lost);
  // the newest message `receiver` holds from `sender` (its own for receiver == sender); null: none
  const PlanMessage* newest(int receiver, int sender) const;
  RadioStats& stats_mut() { return radio_; }

 private:
  struct InFlight {
    int receiver = -1, sender = -1;
    ReceivedPlan received;
  };
  int m_ = 0;
  PlanChannel channel_;
  std::vector<std::vector<ReceivedPlan>> mailbox_;
  std::vector<InFlight> in_flight_;
  std::vector<Plan> sent_plan_;
  std::vector<int64_t> last_sent_tick_;
  std::vector<int64_t> clock_offset_;  // per sender (empty: every clock agrees)
  int64_t clock_of(int vehicle) const {
    return static_cast<size_t>(vehicle) < clock_offset_.size()
               ? clock_offset_[static_cast<size_t>(vehicle)]
               : 0;
  }
  RadioStats radio_;
  // commit protocol
  using MessagePtr = std::shared_ptr<const PlanMessage>;
  struct Packet {
    int receiver = -1;
    int64_t usable_tick = 0;
    // one sender's messages of one tick, shared by the packets it sends to every receiver
    std::shared_ptr<const std::vector<MessagePtr>> messages;
  };
  bool commit_ = false, relay_ = true;
  std::vector<std::vector<MessagePtr>> newest_;  // [receiver][sender]
  std::vector<Packet> packets_;
  std::vector<bool> gone_;
};

}  // namespace skein::controller
