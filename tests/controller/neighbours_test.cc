// plans_within_range (controller/neighbours.h): when connectivity between a pair can be switched
// on (robust_design.md A7). Hand-made plans with hover boxes; the bounds are computed here from
// the definition (every grid instant of either plan, both margins, the boxes beyond the horizons).
#include "controller/neighbours.h"

#include <gtest/gtest.h>

#include <vector>

#include "controller/plan.h"

namespace skein::controller {
namespace {

using Eigen::VectorXd;

// A plan along x from x0 at speed v (m per tick) over 3 steps of 2 ticks, hovering at its end
// point with box b.
Plan line_plan(int vehicle, double x0, double y, double v, double b) {
  Plan p;
  p.vehicle = vehicle;
  p.start_tick = 0;
  p.t_ticks = {0, 2, 4, 6};
  for (int64_t t : p.t_ticks) {
    VectorXd x(4);
    x << x0 + v * static_cast<double>(t), y, v / 0.1, 0.0;
    p.x.push_back(x);
  }
  for (int s = 0; s < 3; ++s) p.u.push_back(p.x[static_cast<size_t>(s) + 1].head(2));
  p.terminal_point_m = p.x.back().head(2);
  p.hold_box_m = b;
  return p;
}

TEST(PlansWithinRange, BoundIsTheLargestGapPlusBothMarginsAndBoxes) {
  // i at rest at (0, 0), j at rest at (0, 3): gap 3 m on y at every instant, boxes 0.5 and 0.25,
  // margins 0.1 per step after the first
  const Plan pi = line_plan(0, 0.0, 0.0, 0.0, 0.5);
  const Plan pj = line_plan(1, 0.0, 3.0, 0.0, 0.25);
  const std::vector<double> m = {0.0, 0.1, 0.2, 0.3};
  // box vs box needs d_com ≥ 3 + 0.5 + 0.25; the points 3 + 0.3 + 0.3 at the last instant
  EXPECT_TRUE(plans_within_range(pi, m, pj, m, 3.75));
  EXPECT_FALSE(plans_within_range(pi, m, pj, m, 3.749));
  // without margins the boxes still decide
  EXPECT_TRUE(plans_within_range(pi, {}, pj, {}, 3.75));
  EXPECT_FALSE(plans_within_range(pi, {}, pj, {}, 3.7));
  // symmetric
  EXPECT_EQ(plans_within_range(pj, m, pi, m, 3.75), plans_within_range(pi, m, pj, m, 3.75));
  EXPECT_EQ(plans_within_range(pj, m, pi, m, 3.749), plans_within_range(pi, m, pj, m, 3.749));
}

TEST(PlansWithinRange, ALeaderRunningAwayIsOutOfRange) {
  // j flies away along x at 0.5 m per tick: 3 m apart in x after 6 ticks, its box then 3 m from
  // i's; i hovers at the origin
  const Plan pi = line_plan(0, 0.0, 0.0, 0.0, 0.2);
  const Plan pj = line_plan(1, 0.0, 0.0, 0.5, 0.2);
  EXPECT_TRUE(plans_within_range(pi, {}, pj, {}, 3.401));
  EXPECT_FALSE(plans_within_range(pi, {}, pj, {}, 3.39));
}

TEST(PlansWithinRange, NothingPromisedBeyondTheHorizonIsNeverInRange) {
  const Plan pi = line_plan(0, 0.0, 0.0, 0.0, 0.2);
  Plan pj = line_plan(1, 0.0, 1.0, 0.0, 0.2);
  pj.hold_box_m = -1.0;  // no hover box: the plan's future after its horizon is unknown
  EXPECT_FALSE(plans_within_range(pi, {}, pj, {}, 100.0));
  EXPECT_FALSE(plans_within_range(pj, {}, pi, {}, 100.0));
  EXPECT_FALSE(plans_within_range(pi, {}, Plan{}, {}, 100.0));
}

}  // namespace
}  // namespace skein::controller
