// Longer dense-vs-Clp node QP campaigns for the branch-and-bound (label slow): the 600 + 60
// instances of miqp_slow_test.cc (same seeds) and 100 at N = 10, where Bonmin cannot be the
// reference (docs/miqp.md). Same status, objective within 1e-9 relative, no Clp fallback.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "controller/solver/miqp.h"
#include "tests/solver/miqp_support.h"

namespace skein::solver {
namespace {

void dense_against_clp(std::mt19937_64& rng, int count, int horizon) {
  auto bnb = make_branch_and_bound_solver();
  MiqpSettings clp, dense;
  clp.node_qp = NodeQpBackend::clp;
  dense.node_qp = NodeQpBackend::dense;
  int optimal = 0, infeasible = 0, same_nodes = 0;
  int64_t fallbacks = 0, nodes_dense = 0, nodes_clp = 0;
  double worst = 0.0;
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
    const MiqpResult c = bnb->solve(p, clp);
    const MiqpResult d = bnb->solve(p, dense);
    ASSERT_EQ(d.status, c.status) << d.message << " / " << c.message;
    fallbacks += d.node_qp_fallbacks;
    nodes_dense += d.nodes;
    nodes_clp += c.nodes;
    same_nodes += d.nodes == c.nodes;
    if (!has_solution(c.status)) {
      ++infeasible;
      continue;
    }
    ++optimal;
    const double rel = std::abs(d.objective - c.objective) / std::max(1.0, std::abs(c.objective));
    worst = std::max(worst, rel);
    EXPECT_LE(rel, 1e-9) << "dense " << d.objective << " clp " << c.objective;
    EXPECT_TRUE(check_solution(p, d.z, 1e-7).feasible);
  }
  std::printf(
      "[dense vs clp N=%d] %d optimal, %d infeasible, worst |ΔJ|/max(1,|J|) %.1e, nodes dense %lld "
      "clp %lld (equal on %d), fallbacks %lld\n",
      horizon, optimal, infeasible, worst, static_cast<long long>(nodes_dense),
      static_cast<long long>(nodes_clp), same_nodes, static_cast<long long>(fallbacks));
  EXPECT_EQ(fallbacks, 0);
}

TEST(DenseMiqpSlow, SixHundredInstancesAgainstClpNodes) {
  std::mt19937_64 rng(777);
  dense_against_clp(rng, 600, 3);
}

TEST(DenseMiqpSlow, HorizonFiveAgainstClpNodes) {
  std::mt19937_64 rng(555);
  dense_against_clp(rng, 60, 5);
}

TEST(DenseMiqpSlow, HorizonTenAgainstClpNodes) {
  std::mt19937_64 rng(1010);
  dense_against_clp(rng, 100, 10);
}

}  // namespace
}  // namespace skein::solver
