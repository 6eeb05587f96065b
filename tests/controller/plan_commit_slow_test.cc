// The commit protocol's invariant over a population of radio patterns (docs/robust_design.md §8.4;
// the fast test, plan_commit_test.cc, runs 36): 200 random loss/delay patterns per update
// sequence, loss drawn uniformly in [0.05, 0.95], delays up to 0-8 ticks per packet, the kicks of
// every second pattern at W's vertices. Every run:
// committed plans pairwise Clear with their margins at every tick, every vehicle inside its
// committed tube at its updates, no infeasible solve.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>

#include "tests/controller/plan_commit_support.h"

namespace skein::controller {
namespace {

TEST(RadioCommitSlow, TheInvariantHoldsOver400RandomRadioPatterns) {
  std::mt19937_64 draw(2026);
  std::uniform_real_distribution<double> L(0.05, 0.95);
  std::uniform_int_distribution<int> D(0, 8);
  int64_t commits = 0, aborts = 0;
  for (bool group_entry : {false, true})
    for (uint64_t pattern = 1; pattern <= 200; ++pattern) {
      const double loss = L(draw);
      const int delay = D(draw);
      const std::string what = "group entry " + std::to_string(group_entry) + " loss " +
                               std::to_string(loss) + " delay ≤ " + std::to_string(delay) +
                               " pattern " + std::to_string(pattern);
      const testing::Outcome o =
          testing::fly(true, group_entry, loss, delay, 1000 + pattern, pattern % 2 == 0);
      EXPECT_EQ(o.infeasible, 0) << what << "\n" << o.reasons;
      EXPECT_EQ(o.unclear_ticks, 0) << what;
      EXPECT_LE(o.max_excess, 1e-9) << what;
      commits += o.commits;
      aborts += o.aborts;
    }
  std::printf("[commit, 400 patterns] %lld commits, %lld aborts\n", static_cast<long long>(commits),
              static_cast<long long>(aborts));
  EXPECT_GT(commits, 0);
}

// Relevance from the states (robust_design.md §8.8) where it decides most: no radio at all, four
// vehicles crossing a square of random side (6-20 m) towards each other's corners, kicks inside W
// (every second run at its vertices), relevance by the states and by the speed bound. A vehicle may
// only commit plans that no plan of a vehicle it cannot hear can come near, so the invariant is
// the whole test: (I) at every tick, A1 at every update, no infeasible solve.
TEST(RadioCommitSlow, WithoutAnyRadioTheStateBoundKeepsTheInvariantOver100Squares) {
  std::mt19937_64 draw(2027);
  std::uniform_real_distribution<double> side(6.0, 20.0);
  int64_t commits[2] = {0, 0};
  double closest[2] = {1e9, 1e9};
  for (uint64_t pattern = 1; pattern <= 100; ++pattern) {
    const double s = side(draw);
    const bool group_entry = pattern % 3 == 0;
    for (int velocities = 0; velocities < 2; ++velocities) {
      const std::string what = std::string(velocities ? "states" : "speed bound") + " side " +
                               std::to_string(s) + " pattern " + std::to_string(pattern);
      const testing::Outcome o =
          testing::fly(true, group_entry, /*loss=*/1.0, /*max_delay=*/0, 2000 + pattern,
                       pattern % 2 == 0, s, 150, velocities == 1);
      EXPECT_EQ(o.infeasible, 0) << what << "\n" << o.reasons;
      EXPECT_EQ(o.unclear_ticks, 0) << what;
      EXPECT_LE(o.max_excess, 1e-9) << what;
      commits[velocities] += o.commits;
      closest[velocities] = std::min(closest[velocities], o.min_gap);
    }
  }
  std::printf(
      "[no radio, 100 squares] commits: states %lld, speed bound %lld; closest (any "
      "tick): %.3f / %.3f m\n",
      static_cast<long long>(commits[1]), static_cast<long long>(commits[0]), closest[1],
      closest[0]);
  // the state bound lets the vehicles commit more (they come closer before they stop)
  EXPECT_GT(commits[1], commits[0]);
}

}  // namespace
}  // namespace skein::controller
