// Faults in the scenario (docs/cosim.md "Faults"): the loader's refusals (field and value), faults
// that change nothing fly bit-identically, a fault does not change the kicks, determinism with
// faults, a rotor failure in a 3-vehicle run, measurement faults, radio faults in case 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/scenario.h"
#include "tests/cosim/scenario_test_support.h"

using namespace skein::cosim;

namespace {

Scenario load(const std::string& file, std::vector<std::string> sets,
              const std::string& variant = "") {
  return skein::cosim::testing::load_repo_scenario(file, variant, std::move(sets));
}

std::string load_error(const std::string& file, std::vector<std::string> sets) {
  try {
    load(file, std::move(sets));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

struct Refusal {
  std::string faults;                 // the --set value of `faults`
  std::vector<std::string> expected;  // pieces of the message
};

TEST(FaultsLoad, EveryRefusalNamesTheFileTheFieldAndTheValue) {
  const std::vector<Refusal> cases = {
      {"[{kind: rotor, vehicle: nobody, rotor: 0, at_s: 1}]",
       {"faults[0].vehicle", "names no vehicle", "nobody"}},
      {"[{kind: rotor, vehicle: wingman1, rotor: 4, at_s: 1}]",
       {"faults[0].rotor", "rotor index 0..3", "got 4"}},
      {"[{kind: rotor, vehicle: wingman1, rotor: -1, at_s: 1}]", {"faults[0].rotor", "got -1"}},
      {"[{kind: rotor, vehicle: wingman1, rotor: 0, at_s: 1, probability: 1.5}]",
       {"faults[0].probability", "got 1.5"}},
      {"[{kind: rotor, vehicle: wingman1, rotor: 0, at_s: 1, factor: 1.2}]",
       {"faults[0].factor", "got 1.2"}},
      {"[{kind: rotor, vehicle: wingman1, rotor: 0}]", {"faults[0].at_s", "is required"}},
      {"[{kind: rotor, vehicle: wingman1, rotor: 0, at_s: 1.05}]",
       {"faults[0].at_s", "whole multiple of controller.tick_s", "1.05"}},
      {"[{kind: radio_loss, probability: -0.1}]", {"faults[0].probability", "got -0.1"}},
      {"[{kind: radio_loss, probability: 2}]", {"faults[0].probability", "got 2"}},
      {"[{kind: radio_delay, ticks: 2}, {kind: radio_delay, ticks: -1}]",
       {"faults[1].ticks", "must be >= 0", "got -1"}},
      {"[{kind: radio_delay, ticks: 1.5}]", {"faults[0].ticks", "integer", "1.5"}},
      {"[{kind: radio_range, range_m: 0}]", {"faults[0].range_m", "got 0"}},
      {"[{kind: radio_range, range_m: 0.3}]",
       {"faults[0].range_m", "at least controller.d_safe_m", "0.3"}},
      {"[{kind: radio_loss, probability: 0.2, from: ghost}]",
       {"faults[0].from", "names no vehicle", "ghost"}},
      {"[{kind: radio_loss, probability: 0.2, to: [leader, ghost]}]", {"faults[0].to[1]", "ghost"}},
      {"[{kind: measurement_noise, position_bound_m: -0.1}]",
       {"faults[0].position_bound_m", "must be >= 0"}},
      {"[{kind: measurement_noise, vehicles: [wingman9], position_bound_m: 0.1}]",
       {"faults[0].vehicles[0]", "wingman9"}},
      {"[{kind: measurement_bias, position_m: [0.1, 0.2, 0.3]}]",
       {"faults[0].position_m", "must have 2 numbers"}},
      {"[{kind: measurement_noise, start_s: 2, end_s: 1, position_bound_m: 0.1}]",
       {"faults[0].end_s", "must be after start_s", "got 1"}},
      {"[{kind: meteor}]", {"faults[0].kind", "must be one of", "meteor"}},
      {"[{kind: radio_delay, ticks: 1, delay: 2}]", {"faults[0]", "delay"}},
      {"[{kind: clock_offset}]", {"faults[0].ticks", "is required"}},
      {"[{kind: clock_offset, ticks: 0.5}]", {"faults[0].ticks", "integer", "0.5"}},
      {"[{kind: clock_offset, ticks: -200000}]", {"faults[0].ticks", "100000", "-200000"}},
      {"[{kind: clock_offset, ticks: 2, vehicles: [leader, ghost]}]",
       {"faults[0].vehicles[1]", "ghost"}},
      {"{kind: radio_delay, ticks: 1}", {"faults", "must be a list"}},
  };
  for (const auto& c : cases) {
    const std::string msg = load_error("case1.yaml", {"faults=" + c.faults});
    ASSERT_FALSE(msg.empty()) << "accepted: " << c.faults;
    EXPECT_NE(msg.find("case1.yaml"), std::string::npos) << msg;
    for (const auto& piece : c.expected)
      EXPECT_NE(msg.find(piece), std::string::npos) << c.faults << "\n  -> " << msg;
  }
  // a radio fault where no plans are broadcast
  const std::string msg = load_error(
      "case1.yaml",
      {"controller.scheme=centralized", "faults=[{kind: radio_loss, probability: 0.2}]"});
  EXPECT_NE(msg.find("faults[0].kind"), std::string::npos) << msg;
  EXPECT_NE(msg.find("centralized"), std::string::npos) << msg;
  const std::string direct = load_error(
      "case1.yaml", {"controller.scheme=direct", "faults=[{kind: clock_offset, ticks: 1}]"});
  EXPECT_NE(direct.find("faults[0].kind"), std::string::npos) << direct;
  EXPECT_NE(direct.find("no plans are broadcast"), std::string::npos) << direct;
  // a clock offset where the commit protocol runs (a robust file, plan_commit on by default):
  // the protocol assumes agreeing clocks (robust_design.md §8.1 R4), so it is refused with that
  // reason and the two ways to fly it anyway
  const std::string clk = load_error(
      "case2.yaml", {"faults=[{kind: radio_loss, probability: 0.2}, {kind: clock_offset, "
                     "vehicles: wingman1, ticks: 2}]"});
  for (const char* piece :
       {"case2.yaml", "faults[1].kind", "clock_offset", "R4", "controller.plan_commit=false"})
    EXPECT_NE(clk.find(piece), std::string::npos) << piece << "\n  -> " << clk;
  EXPECT_TRUE(load_error("case2.yaml", {"controller.plan_commit=false",
                                        "faults=[{kind: clock_offset, ticks: 2}]"})
                  .empty());
}

TEST(FaultsLoad, AcceptedFaultsAreWhatTheFileSays) {
  const Scenario s = load(
      "case1.yaml",
      {"faults=[{kind: rotor, vehicle: wingman1, rotor: 2, at_s: 2.5, factor: 0.4, probability: "
       "0.5}, {kind: measurement_noise, vehicles: [leader, wingman2], position_bound_m: [0.1, "
       "0.2], velocity_bound_mps: 0.3, start_s: 1, end_s: 3}, {kind: radio_delay, ticks: 2, from: "
       "leader, to: all}, {kind: radio_range, range_m: 4.5}]"});
  ASSERT_EQ(s.faults.size(), 4u);
  EXPECT_EQ(s.faults[0].kind, FaultKind::rotor);
  EXPECT_EQ(s.faults[0].vehicles, std::vector<int>{1});
  EXPECT_EQ(s.faults[0].rotor, 2);
  EXPECT_EQ(s.faults[0].start_tick, 25);
  EXPECT_EQ(s.faults[0].end_tick, -1);
  EXPECT_DOUBLE_EQ(s.faults[0].factor, 0.4);
  EXPECT_DOUBLE_EQ(s.faults[0].probability, 0.5);
  EXPECT_EQ(s.faults[1].vehicles, (std::vector<int>{0, 2}));
  EXPECT_DOUBLE_EQ(s.faults[1].position_m.y(), 0.2);
  EXPECT_DOUBLE_EQ(s.faults[1].velocity_mps.x(), 0.3);
  EXPECT_EQ(s.faults[1].velocity_mps.z(), 0.0);  // planar
  EXPECT_EQ(s.faults[1].start_tick, 10);
  EXPECT_EQ(s.faults[1].end_tick, 30);
  EXPECT_TRUE(s.faults[1].active_at(10));
  EXPECT_FALSE(s.faults[1].active_at(30));
  EXPECT_EQ(s.faults[2].delay_ticks, 2);
  EXPECT_TRUE(s.faults[2].applies_to_link(0, 2));
  EXPECT_FALSE(s.faults[2].applies_to_link(1, 2));
  EXPECT_DOUBLE_EQ(s.faults[3].range_m, 4.5);
  EXPECT_TRUE(s.faults[3].applies_to_link(2, 1));
  EXPECT_TRUE(load("case1.yaml", {}).faults.empty());
}

RunMetrics run_of(const Scenario& s) {
  CoSimulation sim(s);
  return sim.run();
}

// Faults that change nothing fly bit for bit like no fault: a perfect radio (the plans then go
// through the controller's mailbox), a zero bias, a rotor "failing" to its full thrust.
TEST(Faults, FaultsThatChangeNothingFlyBitIdentically) {
  const std::vector<std::string> base = {"duration_s=4", "success.targets=[]"};
  const std::string h0 = run_of(load("case1.yaml", base)).trajectory_hash;
  for (const std::string f :
       {"[{kind: radio_delay, ticks: 0}]", "[{kind: radio_loss, probability: 0}]",
        "[{kind: radio_range, range_m: 1000}]", "[{kind: measurement_bias, position_m: 0}]",
        "[{kind: rotor, vehicle: wingman1, rotor: 1, at_s: 1, factor: 1}]",
        "[{kind: rotor, vehicle: wingman1, rotor: 1, at_s: 1, probability: 0}]",
        "[{kind: clock_offset, vehicles: [wingman1], ticks: 0}]"}) {
    std::vector<std::string> sets = base;
    sets.push_back("faults=" + f);
    EXPECT_EQ(run_of(load("case1.yaml", sets)).trajectory_hash, h0) << f;
  }
}

TEST(Faults, AFaultChangesNeitherTheKicksNorTheDeterminism) {
  const std::vector<std::string> base = {"duration_s=4", "success.targets=[]"};
  std::vector<std::string> noisy = base;
  noisy.push_back(
      "faults=[{kind: measurement_noise, position_bound_m: 0.05, velocity_bound_mps: 0.1}]");
  CoSimulation a(load("case1.yaml", base)), b(load("case1.yaml", noisy)),
      c(load("case1.yaml", noisy));
  const RunMetrics ma = a.run(), mb = b.run(), mc = c.run();
  ASSERT_EQ(a.kicks().size(), b.kicks().size());
  ASSERT_FALSE(a.kicks().empty());
  for (std::size_t k = 0; k < a.kicks().size(); ++k) {
    EXPECT_EQ(a.kicks()[k].tick, b.kicks()[k].tick);
    EXPECT_EQ(a.kicks()[k].kick_m, b.kicks()[k].kick_m) << k;
  }
  EXPECT_NE(ma.trajectory_hash, mb.trajectory_hash);  // the noise does change the flight
  EXPECT_EQ(mb.trajectory_hash, mc.trajectory_hash);  // the same way every time
  EXPECT_EQ(mb.faults.noisy_measurements, 3 * 40);    // 3 vehicles x 40 ticks
  EXPECT_EQ(ma.faults.noisy_measurements, 0);
  // another seed draws other noise
  std::vector<std::string> other = noisy;
  other.push_back("disturbances.seed=2");
  std::vector<std::string> other_clean = base;
  other_clean.push_back("disturbances.seed=2");
  EXPECT_NE(run_of(load("case1.yaml", other)).trajectory_hash,
            run_of(load("case1.yaml", other_clean)).trajectory_hash);
}

// A bias on one vehicle's measured position moves where it settles: the MPC steers the measured
// position to the target while the autopilot flies the command on its own (true) state, so at the
// fixed point the true vehicle is off by part of the bias, towards −b (case 1, no kicks: −0.175 m
// for b = +0.3 m on y, after 10 s as after 20 s), never more than b.
TEST(Faults, AMeasurementBiasMovesTheVehicleByTheBias) {
  const std::vector<std::string> base = {"duration_s=10", "success.targets=[]",
                                         "disturbances.kicks.enabled=false"};
  std::vector<std::string> biased = base;
  biased.push_back("faults=[{kind: measurement_bias, vehicles: leader, position_m: [0, 0.3]}]");
  CoSimulation a(load("case1.yaml", base)), b(load("case1.yaml", biased));
  a.run();
  b.run();
  const double dy = b.states()[0].position_W_m.y() - a.states()[0].position_W_m.y();
  std::printf("leader biased by +0.3 m on y: ends %.4f m off the unbiased run\n", dy);
  EXPECT_LT(dy, -0.1);
  EXPECT_GT(dy, -0.3);
}

// A rotor failing to 0 in a 3-vehicle run (case 1, solid world): the vehicle tumbles and falls
// (a ground crash) and neither FCL nor Bullet sees another vehicle touch it. Seeds tried: 1-3.
TEST(Faults, ARotorFailingToZeroFallsAndTheOthersDoNotHitIt) {
  for (int seed : {1, 2, 3}) {
    const Scenario s =
        load("case1.yaml",
             {"duration_s=8", "success.targets=[]", "disturbances.seed=" + std::to_string(seed),
              "faults=[{kind: rotor, vehicle: wingman1, rotor: 0, at_s: 2}]"});
    CoSimulation sim(s);
    const RunMetrics m = sim.run();
    ASSERT_EQ(m.faults.rotor_failures.size(), 1u);
    EXPECT_DOUBLE_EQ(m.faults.rotor_failures[0].time_s, 2.0);
    ASSERT_EQ(m.crashes.size(), 1u) << "seed " << seed;
    EXPECT_EQ(m.crashes[0].vehicle, 1);
    EXPECT_EQ(m.crashes[0].with_kind, CollisionWith::ground) << "seed " << seed;
    EXPECT_GT(m.crashes[0].time_s, 2.0);
    EXPECT_EQ(m.vehicle_vehicle_collisions, 0) << "seed " << seed;
    std::printf(
        "seed %d: wingman1 loses rotor 0 at 2 s, hits the ground at %.3f s (%.2f m/s); "
        "min vehicle-vehicle clearance %.3f m\n",
        seed, m.crashes[0].time_s, m.crashes[0].relative_speed_mps,
        m.min_clearance_vehicle_vehicle_m);
    bool fault_event = false;
    for (const auto& e : sim.events()) fault_event = fault_event || e.kind == RunEventKind::fault;
    EXPECT_TRUE(fault_event);
  }
}

// A rotor at a fraction: the vehicle degrades but flies on (no crash) in the same run.
TEST(Faults, ARotorAtAFractionDegradesTheVehicleButItFliesOn) {
  const std::vector<std::string> base = {"duration_s=8", "success.targets=[]"};
  std::vector<std::string> weak = base;
  weak.push_back("faults=[{kind: rotor, vehicle: wingman1, rotor: 0, at_s: 2, factor: 0.7}]");
  const RunMetrics a = run_of(load("case1.yaml", base));
  const RunMetrics b = run_of(load("case1.yaml", weak));
  EXPECT_NE(a.trajectory_hash, b.trajectory_hash);
  EXPECT_TRUE(b.crashes.empty());
  EXPECT_EQ(b.collisions, 0);
}

// The radio in case 2 (5 vehicles, σ of five), plans used as received (controller.plan_commit
// off): every broadcast goes to the 4 others; a loss of 0.2 drops about a fifth of them (binomial,
// within 4 standard deviations), a delay of 2 applies to every delivered one, and receivers do
// plan against stale plans. (Whether that is safe is measured over seeds in docs/results.md
// "Radio faults", not asserted on a chosen seed.)
TEST(Faults, TheRadioLosesAndDelaysWhatTheScenarioSays) {
  const Scenario s =
      load("case2.yaml", {"duration_s=8", "success.targets=[]", "controller.plan_commit=false",
                          "faults=[{kind: radio_loss, probability: 0.2}, {kind: "
                          "radio_delay, ticks: 2}]"});
  CoSimulation sim(s);
  const RunMetrics m = sim.run();
  const FaultMetrics& f = m.faults;
  std::printf(
      "case 2, 8 s: %lld broadcasts, %lld link sends, %lld lost, %lld delayed, %lld stale "
      "views, max age %lld ticks\n",
      static_cast<long long>(f.broadcasts), static_cast<long long>(f.link_sends),
      static_cast<long long>(f.lost), static_cast<long long>(f.delayed),
      static_cast<long long>(f.stale_views), static_cast<long long>(f.max_stale_ticks));
  ASSERT_GT(f.broadcasts, 70);  // 80 ticks, one solve per tick
  if (m.crashes.empty()) {
    EXPECT_EQ(f.link_sends, 4 * f.broadcasts);
  }
  const double n = static_cast<double>(f.link_sends);
  EXPECT_NEAR(static_cast<double>(f.lost), 0.2 * n, 4.0 * std::sqrt(n * 0.2 * 0.8));
  EXPECT_EQ(f.delayed + f.lost, f.link_sends);
  EXPECT_EQ(f.out_of_range, 0);
  EXPECT_GT(f.stale_views, 0);
  EXPECT_GE(f.max_stale_ticks, 5);  // at least one missed update of a neighbour
  // the kicks are those of the run without faults
  CoSimulation clean(load("case2.yaml", {"duration_s=8", "success.targets=[]"}));
  clean.run();
  ASSERT_EQ(clean.kicks().size(), sim.kicks().size());
  for (std::size_t k = 0; k < sim.kicks().size(); ++k)
    EXPECT_EQ(clean.kicks()[k].kick_m, sim.kicks()[k].kick_m) << k;
}

// The commit protocol (robust, the default; docs/robust_design.md §8) in case 2: every vehicle
// sends a packet on every link every tick (its message, and the newest it holds of the others),
// one message per update; a loss of 0.2 drops about a fifth of the packets; plans are committed,
// and those made while a neighbour's latest message was still on its way wait for the check.
TEST(Faults, TheCommitProtocolResendsEveryTickAndCommitsPlans) {
  const Scenario s = load("case2.yaml", {"duration_s=8", "success.targets=[]",
                                         "faults=[{kind: radio_loss, probability: 0.2}, {kind: "
                                         "radio_delay, ticks: 2}]"});
  const RunMetrics m = run_of(s);
  const FaultMetrics& f = m.faults;
  std::printf(
      "case 2, 8 s, commit protocol: %lld messages, %lld packets, %lld lost, %lld commits, "
      "%lld aborted (missing), %lld aborted (conflict)\n",
      static_cast<long long>(f.broadcasts), static_cast<long long>(f.link_sends),
      static_cast<long long>(f.lost), static_cast<long long>(f.commits),
      static_cast<long long>(f.aborts_missing), static_cast<long long>(f.aborts_conflict));
  ASSERT_TRUE(m.crashes.empty());
  EXPECT_EQ(f.broadcasts, 80);          // one message per update, one update per tick
  EXPECT_EQ(f.link_sends, 80 * 5 * 4);  // every tick, every vehicle to the 4 others
  const double n = static_cast<double>(f.link_sends);
  EXPECT_NEAR(static_cast<double>(f.lost), 0.2 * n, 4.0 * std::sqrt(n * 0.2 * 0.8));
  EXPECT_GT(f.commits, 40);
  EXPECT_EQ(f.stale_views, 0);  // (the staleness widening is not used)
}

// Contact lost and regained (robust_design.md §8.6, issue 22 part 4): the whole formation loses
// its radio from 8 to 12 s (every packet), then a 6 m range splits it into its groups from 12 to
// 16 s. While a relevant neighbour's message cannot arrive every check aborts and the vehicles fly
// their committed plans into their hover boxes (no infeasible solve, no contact); once contact
// returns the re-sent messages arrive, plans commit again and the targets are reached. Seeds 1-3
// (the kicks vary with the seed); the 60-seed figures are in docs/results.md "Radio faults".
TEST(Faults, AFormationThatLosesContactWaitsSafelyAndRejoinsWhenItReturns) {
  for (int seed = 1; seed <= 3; ++seed) {
    const Scenario s =
        load("case2.yaml", {"disturbances.seed=" + std::to_string(seed),
                            "faults=[{kind: radio_loss, probability: 1.0, start_s: 8, end_s: 12}, "
                            "{kind: radio_range, range_m: 6, start_s: 12, end_s: 16}]"});
    CoSimulation sim(s);
    const RunMetrics m = sim.run();
    const FaultMetrics& f = m.faults;
    std::printf(
        "case 2 seed %d, blackout 8-12 s + 6 m range 12-16 s: %lld commits, %lld aborted "
        "(missing), %lld (conflict)\n",
        seed, static_cast<long long>(f.commits), static_cast<long long>(f.aborts_missing),
        static_cast<long long>(f.aborts_conflict));
    EXPECT_EQ(m.collisions, 0) << seed;
    EXPECT_TRUE(m.crashes.empty()) << seed;
    EXPECT_EQ(m.infeasible_solves, 0) << seed;
    // the blackout's updates (4 s, one per tick) cannot commit: at least half of them abort
    EXPECT_GE(f.aborts_missing, 20) << seed;
    double first = 1e9, last = -1.0;
    for (const RunEvent& e : sim.events())
      if (e.kind == RunEventKind::plan_aborted) {
        first = std::min(first, e.time_s);
        last = std::max(last, e.time_s);
      }
    // nothing aborts before the radio goes, and the checks pass again within a second of its
    // return (one update gap of the relevant neighbours, plus the re-sent messages' arrival)
    EXPECT_GE(first, 8.0) << seed;
    EXPECT_LE(last, 17.0) << seed;
    EXPECT_TRUE(m.all_targets_reached) << seed;  // re-joined: each group reaches its target
  }
}

// A clock offset in the co-simulation (nominal case 2, wingman1 3 ticks ahead from 1 s): the flight
// differs from the one with a perfect radio (its neighbours place it 3 ticks along its plan).
// The dating itself is PlanMailbox.AClockOffsetDatesWhatTheSenderSends; what it does over seeds
// is measured in docs/results.md "Radio faults", not asserted here.
TEST(Faults, AClockOffsetChangesWhatTheNeighboursBelieve) {
  const std::vector<std::string> base = {"duration_s=4", "success.targets=[]", "timeline=[]",
                                         "controller.robust.enabled=false"};
  std::vector<std::string> off = base, none = base;
  off.push_back("faults=[{kind: clock_offset, vehicles: wingman1, ticks: 3, start_s: 1}]");
  none.push_back("faults=[{kind: radio_loss, probability: 0}]");
  EXPECT_NE(run_of(load("case2.yaml", off)).trajectory_hash,
            run_of(load("case2.yaml", none)).trajectory_hash);
}

// A range cut: links longer than range_m lose every plan, shorter ones none.
TEST(Faults, ARangeCutLosesOnlyTheLongLinks) {
  // case 1: vehicles 1 m apart in a line (leader, wingman1 1 m, wingman2 2 m): a 1.5 m range cuts
  // the leader–wingman2 link only, both ways
  const Scenario s = load("case1.yaml", {"duration_s=3", "success.targets=[]",
                                         "faults=[{kind: radio_range, range_m: 1.5}]"});
  const RunMetrics m = run_of(s);
  std::printf("case 1, 3 s, range 1.5 m: %lld of %lld link sends cut\n",
              static_cast<long long>(m.faults.out_of_range),
              static_cast<long long>(m.faults.link_sends));
  EXPECT_GT(m.faults.out_of_range, 0);
  EXPECT_LT(m.faults.out_of_range, m.faults.link_sends);
  EXPECT_EQ(m.faults.lost, 0);
  const RunMetrics far = run_of(load("case1.yaml", {"duration_s=3", "success.targets=[]",
                                                    "faults=[{kind: radio_range, range_m: 0.5}]"}));
  EXPECT_EQ(far.faults.out_of_range, far.faults.link_sends);  // every link is longer than 0.5 m
}

}  // namespace
