// Longer MIQP campaigns (label slow): 600 more instances against Bonmin, N = 5 against Bonmin,
// and brute force on N = 3 instances with one obstacle and one neighbour (4^6 = 4096
// QPs each).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "controller/solver/bonmin/bonmin_solver.h"
#include "controller/solver/miqp.h"
#include "tests/solver/miqp_support.h"

namespace skein::solver {
namespace {

bool same_objective(double a, double b) {
  return std::abs(a - b) <= 1e-6 * std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

void against_bonmin(std::mt19937_64& rng, int count, int horizon) {
  if (!bonmin_available()) GTEST_SKIP() << "built without Bonmin";
  auto bnb = make_branch_and_bound_solver();
  auto bonmin = make_bonmin_solver();
  int optimal = 0, infeasible = 0;
  for (int i = 0; i < count; ++i) {
    testing::InstanceOptions o;
    MiqpProblem p;
    if (horizon == 3) {
      p = testing::campaign_instance(rng, &o);
    } else {
      o.dim = i % 3 == 2 ? 3 : 2;
      o.horizon = horizon;
      o.obstacles = 1 + i % 2;
      o.neighbours = 1 + (i / 2) % 2;
      o.force_infeasible = i % 13 == 12;
      p = testing::make_mpc_instance(rng, o);
    }
    SCOPED_TRACE("instance " + std::to_string(i) + " N " + std::to_string(horizon));
    const MiqpResult a = bnb->solve(p);
    const MiqpResult b = bonmin->solve(p);
    ASSERT_TRUE(a.status == MiqpStatus::optimal || a.status == MiqpStatus::infeasible) << a.message;
    if (a.status == MiqpStatus::infeasible) {
      ++infeasible;
      EXPECT_EQ(b.status, MiqpStatus::infeasible);
      continue;
    }
    ++optimal;
    EXPECT_TRUE(check_solution(p, a.z, 1e-6).feasible);
    ASSERT_EQ(b.status, MiqpStatus::optimal) << b.message;
    EXPECT_TRUE(check_solution(p, b.z, 1e-6).feasible);
    EXPECT_TRUE(same_objective(a.objective, b.objective)) << a.objective << " vs " << b.objective;
  }
  std::printf("[slow campaign N=%d] %d optimal, %d infeasible\n", horizon, optimal, infeasible);
}

TEST(MiqpSlow, SixHundredMoreInstancesAgainstBonmin) {
  std::mt19937_64 rng(777);
  against_bonmin(rng, 600, 3);
}

// N = 10 is not cross-checked against Bonmin: B-OA took up to 30 s per instance there and
// aborted the process on a Cbc assertion (CbcBranchDynamic.cpp:541) within 30 instances.
TEST(MiqpSlow, HorizonFiveAgainstBonmin) {
  std::mt19937_64 rng(555);
  against_bonmin(rng, 60, 5);
}

TEST(MiqpSlow, BruteForceHorizonThree) {
  std::mt19937_64 rng(333);
  auto bnb = make_branch_and_bound_solver();
  for (int i = 0; i < 15; ++i) {
    testing::InstanceOptions o;
    o.dim = 2;
    o.horizon = 3;
    o.obstacles = 1;
    o.neighbours = 1;
    const MiqpProblem p = testing::make_mpc_instance(rng, o);
    const testing::BruteForce ref = testing::brute_force(p);
    const MiqpResult r = bnb->solve(p);
    if (!ref.feasible) {
      EXPECT_EQ(r.status, MiqpStatus::infeasible) << i;
      continue;
    }
    ASSERT_EQ(r.status, MiqpStatus::optimal) << i << ": " << r.message;
    EXPECT_TRUE(same_objective(r.objective, ref.objective)) << i;
  }
}

}  // namespace
}  // namespace skein::solver
