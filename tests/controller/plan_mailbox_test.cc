// Plans over a radio (controller/plan_mailbox.h, docs/mpc.md "Stale plans"): a perfect channel
// flies bit-identically to none; a lost link leaves the receiver with the newest plan it got; a
// delay of k ticks shifts what it holds by k ticks; the staleness widening adds v̂ · age · τ.
#include "controller/plan_mailbox.h"

#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <stdexcept>

#include "tests/controller/scripted_harness.h"

namespace skein::controller {
namespace {

using testing::line_group;
using testing::LinearFleet;
using testing::paper_config;
using testing::paper_vehicles;
using testing::state2;
using testing::vec2;

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<size_t>(a.size())) == 0;
}

struct Fleet3 {
  ControllerConfig cfg;
  std::vector<VehicleSpec> veh;
  FormationController c;
  LinearFleet fleet;
  explicit Fleet3(bool robust = false)
      : cfg([&] {
          ControllerConfig k = paper_config(3);
          k.groups = {line_group("g", {0, 1, 2}, vec2(15, 0), 2.0)};
          k.robust = robust;
          if (robust) k.disturbance = skein::controller::position_disturbance(2, 0.02);
          // the plans as received (the commit protocol has its own tests: plan_commit_test.cc)
          k.plan_commit = false;
          return k;
        }()),
        veh(paper_vehicles(3)),
        c(cfg, veh, {}, nullptr),
        fleet(veh[0].model, cfg.tick_s, {state2(0, 0), state2(0, -2), state2(0, -4)}) {}
};

TEST(PlanMailbox, APerfectChannelFliesBitIdenticallyToNoChannel) {
  for (bool robust : {false, true}) {
    Fleet3 plain(robust), radio(robust);
    int64_t calls = 0;
    radio.c.set_plan_channel([&calls](int, int, int64_t) {
      ++calls;
      return PlanDelivery{true, 0};
    });
    for (int64_t k = 0; k < 60; ++k) {
      plain.fleet.step(plain.c, k, {});
      radio.fleet.step(radio.c, k, {});
      for (size_t i = 0; i < 3; ++i)
        ASSERT_TRUE(same_bits(plain.fleet.x[i], radio.fleet.x[i]))
            << "robust " << robust << " tick " << k << " vehicle " << i;
    }
    EXPECT_GT(calls, 0);
    EXPECT_EQ(radio.c.radio_stats().dropped, 0);
    EXPECT_EQ(radio.c.radio_stats().stale_views, 0);
    EXPECT_GT(radio.c.radio_stats().broadcasts, 0);
  }
}

TEST(PlanMailbox, ALostLinkLeavesTheReceiverWithTheNewestPlanItGot) {
  Fleet3 r;
  // 0 → 1 is cut from tick 10 on; everything else is perfect
  r.c.set_plan_channel([](int s, int rcv, int64_t t) {
    return PlanDelivery{!(s == 0 && rcv == 1 && t >= 10), 0};
  });
  int64_t last_before_cut = -1, sent_before_now = -1;
  for (int64_t k = 0; k < 40; ++k) {
    sent_before_now = r.c.plans()[0].start_tick;  // broadcast before tick k: usable at k
    r.fleet.step(r.c, k, {});
    if (k < 10) last_before_cut = r.c.plans()[0].start_tick;
  }
  ASSERT_GT(r.c.plans()[0].start_tick, last_before_cut);  // the leader kept solving
  EXPECT_EQ(r.c.received_plan(1, 0).start_tick, last_before_cut);
  EXPECT_EQ(r.c.received_plan(2, 0).start_tick, sent_before_now);
  EXPECT_GT(r.c.radio_stats().dropped, 0);
  EXPECT_GT(r.c.radio_stats().stale_views, 0);
  EXPECT_GE(r.c.radio_stats().max_stale_ticks, 30 - last_before_cut - 3);
  EXPECT_THROW(r.c.received_plan(3, 0), std::out_of_range);
}

// A clock offset (a fault: the sender's clock reads `ticks` off the common one): what the sender
// sends from then on is dated by its clock — the receivers hold its plans with their start
// shifted by the offset — and nothing else changes: the others' plans are as sent, and the
// sender flies its own plan undated.
TEST(PlanMailbox, AClockOffsetDatesWhatTheSenderSends) {
  for (int64_t off : {-4, 3}) {
    Fleet3 r;
    r.c.set_plan_channel([](int, int, int64_t) { return PlanDelivery{true, 0}; });
    EXPECT_THROW(r.c.set_clock_offset(3, 1), std::out_of_range);
    int checked = 0;
    for (int64_t k = 0; k < 30; ++k) {
      if (k == 10) r.c.set_clock_offset(0, off);
      // broadcast before tick k: usable at k
      const int64_t own = r.c.plans()[0].start_tick, other = r.c.plans()[1].start_tick;
      r.fleet.step(r.c, k, {});
      // a plan sent once the clock is off (a clock set back sends plans that look older than
      // the last one sent before: the receivers keep that one until the clock catches up)
      if (own >= 10 && own + off > 9) {
        ++checked;
        EXPECT_EQ(r.c.received_plan(1, 0).start_tick, own + off) << "tick " << k;
        EXPECT_EQ(r.c.received_plan(2, 0).start_tick, own + off) << "tick " << k;
        EXPECT_EQ(r.c.received_plan(0, 1).start_tick, other) << "tick " << k;
      }
    }
    EXPECT_GT(checked, 3) << off;
    EXPECT_EQ(r.c.radio_stats().dropped, 0);
  }
}

TEST(PlanMailbox, ADelayOfKTicksShiftsThePlanTheReceiverHoldsByKTicks) {
  for (int64_t delay : {1, 2, 5}) {
    Fleet3 r;
    r.c.set_plan_channel([delay](int, int, int64_t) { return PlanDelivery{true, delay}; });
    std::map<int64_t, int64_t> broadcast_start;  // tick of a new leader plan → its start tick
    int64_t prev = -1;
    for (int64_t k = 0; k < 40; ++k) {
      r.fleet.step(r.c, k, {});
      const int64_t s = r.c.plans()[0].start_tick;
      if (s != prev) broadcast_start[k] = s;
      prev = s;
      // after tick k's delivery: the newest plan broadcast at t with t + 1 + delay <= k
      int64_t expect = -1;
      for (const auto& [t, st] : broadcast_start)
        if (t + 1 + delay <= k) expect = st;
      if (expect < 0) continue;  // only the hold plan known before the flight so far
      EXPECT_EQ(r.c.received_plan(1, 0).start_tick, expect) << "delay " << delay << " tick " << k;
    }
    EXPECT_GT(r.c.radio_stats().stale_views, 0) << delay;
  }
}

TEST(PlanMailbox, StalenessWidensEveryMarginAndTheBoxBySpeedTimesAge) {
  Plan p;
  p.tick_s = 0.1;
  p.t_ticks = {0, 3, 6};
  p.x = {state2(0, 0, 1, 0), state2(0.9, 0, 2, 0), state2(2.4, -0.6, 0, -0.5)};
  p.u = {vec2(1, 0), vec2(2, 0)};
  p.terminal_point_m = vec2(2.4, -0.6);
  p.hold_box_m = 0.3;
  // speed: |v| up to 2 m/s; segment 1 is 1.5 m / 0.3 s = 5 m/s on x
  EXPECT_NEAR(plan_max_speed_mps(p), 5.0, 1e-12);
  std::vector<double> m = {0.0, 0.1, 0.2};
  Plan q = p;
  widen_for_staleness(q, m, 4);
  const double extra = 5.0 * 4 * 0.1;
  EXPECT_NEAR(m[0], extra, 1e-12);
  EXPECT_NEAR(m[1], 0.1 + extra, 1e-12);
  EXPECT_NEAR(m[2], 0.2 + extra, 1e-12);
  EXPECT_NEAR(q.hold_box_m, 0.3 + extra, 1e-12);
  // nominal plans carry no margins: zeros, widened
  std::vector<double> none;
  Plan r = p;
  widen_for_staleness(r, none, 1);
  ASSERT_EQ(none.size(), 3u);
  EXPECT_NEAR(none[2], 0.5, 1e-12);
  // not stale: nothing changes
  std::vector<double> m0 = {0.0, 0.1, 0.2};
  Plan s = p;
  widen_for_staleness(s, m0, 0);
  EXPECT_EQ(m0, (std::vector<double>{0.0, 0.1, 0.2}));
  EXPECT_EQ(s.hold_box_m, 0.3);
}

}  // namespace
}  // namespace skein::controller
