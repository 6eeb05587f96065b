// Update schedules and plan sampling (controller.md §1, §3).
#include "controller/schedule.h"

#include <gtest/gtest.h>

#include "controller/plan.h"

namespace skein::controller {
namespace {

TEST(Schedule, MultiplexedStepsFollowTheGaps) {
  UpdateSequence s({{0}, {1}, {0}, {2}}, 3);  // Case 5: (1,2,1,3)
  EXPECT_EQ(s.updating_at(0, Scheme::multiplexed), std::vector<int>{0});
  EXPECT_EQ(s.updating_at(3, Scheme::multiplexed), std::vector<int>{2});
  EXPECT_EQ(s.step_ticks(0, 0, 3, Scheme::multiplexed), (std::vector<int64_t>{2, 2, 2}));
  EXPECT_EQ(s.step_ticks(1, 1, 3, Scheme::multiplexed), (std::vector<int64_t>{4, 4, 4}));
  EXPECT_EQ(s.gaps(2), std::vector<int64_t>{4});
  // simultaneous / centralized: everyone at k mod L = 0, steps of L ticks
  EXPECT_EQ(s.updating_at(4, Scheme::simultaneous), (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(s.updating_at(5, Scheme::centralized).empty());
  EXPECT_EQ(s.step_ticks(1, 4, 2, Scheme::simultaneous), (std::vector<int64_t>{4, 4}));
}

TEST(Schedule, UnevenGapsGiveAPeriodicModelAndGroupsUpdateTogether) {
  UpdateSequence s({{0, 1}, {0}, {2}}, 3);  // vehicle 0 at phases 0, 1: gaps 1, 2
  EXPECT_EQ(s.gaps(0), (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(s.step_ticks(0, 0, 4, Scheme::multiplexed), (std::vector<int64_t>{1, 2, 1, 2}));
  EXPECT_EQ(s.step_ticks(0, 1, 3, Scheme::multiplexed), (std::vector<int64_t>{2, 1, 2}));
  EXPECT_EQ(s.updating_at(3, Scheme::multiplexed), (std::vector<int>{0, 1}));
}

TEST(Schedule, RefusesBadSequencesNamingTheValue) {
  auto msg = [](std::vector<std::vector<int>> seq) {
    try {
      UpdateSequence s(seq, 3);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg({{0}, {1}}).find("never updates vehicle 3"),
            std::string::npos);  // 1-based, as σ is written
  EXPECT_NE(msg({{0}, {1}, {7}}).find("update_sequence[2] = 7: vehicle index out of range"),
            std::string::npos);
  EXPECT_NE(msg({{0}, {}, {1, 2}}).find("update_sequence[1] = {}"), std::string::npos);
  EXPECT_NE(msg({{0, 0}, {1, 2}}).find("update_sequence[0] = 1: vehicle repeated"),
            std::string::npos);
}

TEST(Plan, SamplingInterpolatesAndPropagatesTheTerminalLaw) {
  Plan p;
  p.start_tick = 10;
  p.t_ticks = {0, 3, 6};
  Eigen::VectorXd x0(2), x1(2), x2(2);
  x0 << 0, 1;
  x1 << 3, 1;
  x2 << 6, 0;
  p.x = {x0, x1, x2};
  p.u = {Eigen::VectorXd::Constant(1, 3.0), Eigen::VectorXd::Constant(1, 6.0)};
  p.terminal_point_m = Eigen::VectorXd::Constant(1, 6.0);
  p.terminal_A_cl = Eigen::MatrixXd::Identity(2, 2);
  p.terminal_A_cl(0, 1) = 1.0;  // p⁺ = p + v, v⁺ = v (every 2 ticks)
  p.terminal_c = Eigen::VectorXd::Zero(2);
  p.terminal_step_ticks = 2;
  EXPECT_NEAR(sample_position(p, 5)(0), 0.0, 1e-12);   // before the start: x0
  EXPECT_NEAR(sample_position(p, 11)(0), 1.0, 1e-12);  // interpolated
  EXPECT_NEAR(sample_position(p, 16)(0), 6.0, 1e-12);
  Eigen::VectorXd x2b = x2;
  x2b(1) = 0.5;
  p.x[2] = x2b;
  EXPECT_NEAR(sample_position(p, 18)(0), 6.5, 1e-12);   // one terminal step
  EXPECT_NEAR(sample_position(p, 19)(0), 6.75, 1e-12);  // and half of the next
  EXPECT_EQ(command_at(p, 12)(0), 3.0);
  EXPECT_EQ(command_at(p, 13)(0), 6.0);
  EXPECT_EQ(command_at(p, 40)(0), 6.0);  // after the horizon: the terminal point
}

}  // namespace
}  // namespace skein::controller
