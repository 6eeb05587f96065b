// Plans over a radio (docs/mpc.md "Stale plans"): by default every vehicle reads its neighbours'
// latest broadcast plans (the paper's perfect communication). With a PlanChannel set
// (FormationController::set_plan_channel) each broadcast goes to each other vehicle through the
// channel, which says whether and how late it arrives; every vehicle then plans against the newest
// plan it has received from each other vehicle (its mailbox), re-sampled on its own time grid by
// absolute time, and widens that neighbour's margins for the plan's staleness.
#pragma once

#include <cstdint>
#include <functional>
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

struct RadioStats {
  int64_t broadcasts = 0;       // new or changed plans sent (each to every other vehicle)
  int64_t dropped = 0;          // (broadcast, receiver) pairs the channel did not deliver
  int64_t stale_views = 0;      // (solve, sender) pairs planned against an older plan than the
                                // sender's latest broadcast
  int64_t max_stale_ticks = 0;  // the largest such age difference, ticks
};

// The largest per-axis speed a plan flies: its predicted |v|∞ at the grid points and |Δp|∞/Δt over
// its linear segments (what sample_position interpolates), m/s. 0 for an empty plan.
double plan_max_speed_mps(const Plan& plan);

// The staleness widening (docs/mpc.md "Stale plans"): a plan `stale_ticks` ticks older than the
// sender's latest broadcast stands for a vehicle that may be up to v̂ · stale_ticks · τ (per axis)
// off it, v̂ = plan_max_speed_mps: that is added to every margin and to the hover box. margins
// (empty = zeros) is resized to the plan's grid. Nothing changes for stale_ticks ≤ 0.
void widen_for_staleness(Plan& plan, std::vector<double>& margins, int64_t stale_ticks);

}  // namespace skein::controller
