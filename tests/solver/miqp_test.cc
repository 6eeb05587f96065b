// MIQP solver tests: validation, small exact cases, the branch-and-bound against Bonmin (200
// random MPC-like instances) and against brute-force enumeration (tiny instances), independent
// feasibility of every returned point, node limits, warm starts, determinism.
#include "controller/solver/miqp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>

#include "controller/solver/bonmin/bonmin_solver.h"
#include "tests/solver/miqp_support.h"

namespace skein::solver {
namespace {

using testing::BruteForce;
using testing::InstanceOptions;

// The branch-and-bound, and Bonmin where it was built (it is optional).
std::vector<std::unique_ptr<MiqpSolver>> solvers_under_test() {
  std::vector<std::unique_ptr<MiqpSolver>> s;
  s.push_back(make_branch_and_bound_solver());
  if (bonmin_available()) s.push_back(make_bonmin_solver());
  return s;
}

// Tolerances stated once: a returned point must satisfy every row, bound and at least one
// alternative of every disjunction to kCheckTol (the solver works to feasibility_tol = 1e-7;
// Bonmin's big-M rows carry its integer tolerance times M); objectives agree to kObjRel relative.
constexpr double kCheckTol = 1e-6;
constexpr double kObjRel = 1e-6;

bool same_objective(double a, double b) {
  return std::abs(a - b) <= kObjRel * std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

LinearRows row(std::initializer_list<double> a, double b) {
  LinearRows r;
  r.A.resize(1, static_cast<Eigen::Index>(a.size()));
  Eigen::Index j = 0;
  for (double v : a) r.A(0, j++) = v;
  r.b.resize(1);
  r.b(0) = b;
  return r;
}

// min (z − c)² on [−10, 10] with z ≤ 1 ∨ z ≥ 5
MiqpProblem one_dimensional(double c) {
  MiqpProblem p;
  p.H = Eigen::MatrixXd::Constant(1, 1, 2.0);
  p.f = Eigen::VectorXd::Constant(1, -2.0 * c);
  p.constant = c * c;
  p.lb = Eigen::VectorXd::Constant(1, -10.0);
  p.ub = Eigen::VectorXd::Constant(1, 10.0);
  Disjunction d;
  d.label = "gap";
  d.alternatives = {row({1.0}, 1.0), row({-1.0}, -5.0)};
  p.disjunctions.push_back(d);
  return p;
}

template <typename F>
std::string invalid_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no std::invalid_argument>";
}

TEST(Miqp, OneDimensionalGapPicksTheNearerSide) {
  auto solver = make_branch_and_bound_solver();
  ASSERT_TRUE(solver->available());
  MiqpResult r = solver->solve(one_dimensional(3.5));
  ASSERT_EQ(r.status, MiqpStatus::optimal) << r.message;
  EXPECT_NEAR(r.z(0), 5.0, 1e-7);
  EXPECT_NEAR(r.objective, 2.25, 1e-7);
  EXPECT_EQ(r.chosen, std::vector<int>({1}));
  r = solver->solve(one_dimensional(2.5));
  ASSERT_EQ(r.status, MiqpStatus::optimal);
  EXPECT_NEAR(r.z(0), 1.0, 1e-7);
  EXPECT_EQ(r.chosen, std::vector<int>({0}));
  // unconstrained optimum already satisfies the disjunction: one QP, no branching
  r = solver->solve(one_dimensional(7.0));
  ASSERT_EQ(r.status, MiqpStatus::optimal);
  EXPECT_NEAR(r.z(0), 7.0, 1e-7);
  EXPECT_NEAR(r.objective, 0.0, 1e-9);
  EXPECT_EQ(r.nodes, 1);
}

TEST(Miqp, InfeasibleWhenNoAlternativeFitsTheBox) {
  MiqpProblem p = one_dimensional(3.0);
  p.lb(0) = 2.0;
  p.ub(0) = 4.0;
  for (auto& solver : solvers_under_test()) {
    const MiqpResult r = solver->solve(p);
    EXPECT_EQ(r.status, MiqpStatus::infeasible) << solver->name() << ": " << r.message;
    EXPECT_TRUE(r.z.allFinite());
    EXPECT_EQ(r.z.size(), 1);
    EXPECT_EQ(r.chosen, std::vector<int>({-1}));
  }
}

TEST(Miqp, InfeasibleThroughRows) {
  // box allows either side, but the rows z ≥ 2, z ≤ 4 do not: needs a QP per alternative
  MiqpProblem p = one_dimensional(3.0);
  p.inequalities.A.resize(2, 1);
  p.inequalities.A << -1.0, 1.0;
  p.inequalities.b.resize(2);
  p.inequalities.b << -2.0, 4.0;
  const MiqpResult r = make_branch_and_bound_solver()->solve(p);
  EXPECT_EQ(r.status, MiqpStatus::infeasible) << r.message;
  EXPECT_GE(r.qp_solves, 2);
  if (bonmin_available()) {
    EXPECT_EQ(make_bonmin_solver()->solve(p).status, MiqpStatus::infeasible);
  }
}

TEST(Miqp, EqualitiesAndTwoRowAlternatives) {
  // min ‖z − (3, 3)‖², z0 + z1 = 4 (equality), disjunction: (z0 ≤ 0 and z1 ≤ 0) ∨ (z0 ≥ 3)
  MiqpProblem p;
  p.H = 2.0 * Eigen::MatrixXd::Identity(2, 2);
  p.f = Eigen::Vector2d(-6.0, -6.0);
  p.constant = 18.0;
  p.lb = Eigen::Vector2d::Constant(-10.0);
  p.ub = Eigen::Vector2d::Constant(10.0);
  p.equalities.A.resize(1, 2);
  p.equalities.A << 1.0, 1.0;
  p.equalities.b = Eigen::VectorXd::Constant(1, 4.0);
  LinearRows both;
  both.A = Eigen::MatrixXd::Identity(2, 2);
  both.b = Eigen::Vector2d::Zero();
  Disjunction d;
  d.alternatives = {both, row({-1.0, 0.0}, -3.0)};
  p.disjunctions.push_back(d);
  // alternative 0 with the equality is infeasible (z0 + z1 ≤ 0); alternative 1: z = (3, 1)
  for (auto& solver : solvers_under_test()) {
    const MiqpResult r = solver->solve(p);
    ASSERT_EQ(r.status, MiqpStatus::optimal) << solver->name() << ": " << r.message;
    EXPECT_NEAR(r.z(0), 3.0, 1e-6);
    EXPECT_NEAR(r.z(1), 1.0, 1e-6);
    EXPECT_NEAR(r.objective, 4.0, 1e-6);
    EXPECT_EQ(r.chosen, std::vector<int>({1}));
  }
}

TEST(Miqp, BadInputIsRejectedNamingTheField) {
  auto solver = make_branch_and_bound_solver();
  const MiqpProblem good = one_dimensional(3.0);
  EXPECT_NO_THROW(validate(good));
  {
    MiqpProblem p = good;
    p.H = Eigen::MatrixXd::Identity(2, 2);
    EXPECT_NE(invalid_message([&] { solver->solve(p); }).find("H is 2x2, expected 1x1"),
              std::string::npos);
  }
  {
    MiqpProblem p = good;
    p.f(0) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NE(invalid_message([&] { validate(p); }).find("f[0] = nan"), std::string::npos);
  }
  {
    MiqpProblem p;
    p.H = Eigen::Matrix2d(Eigen::Matrix2d::Identity());
    p.H(0, 1) = 0.5;
    p.f = Eigen::Vector2d::Zero();
    p.lb = Eigen::Vector2d::Constant(-1);
    p.ub = Eigen::Vector2d::Constant(1);
    EXPECT_NE(invalid_message([&] { validate(p); }).find("H is not symmetric"), std::string::npos);
    p.H << 1.0, 2.0, 2.0, 1.0;  // eigenvalues 3, −1
    EXPECT_NE(invalid_message([&] { validate(p); }).find("not positive semidefinite"),
              std::string::npos);
  }
  {
    MiqpProblem p = good;
    p.disjunctions[0].alternatives[1].A.resize(1, 2);
    p.disjunctions[0].alternatives[1].A.setZero();
    EXPECT_NE(invalid_message([&] {
                validate(p);
              }).find("disjunctions[0] (gap).alternatives[1].A is 1x2, expected 1 columns"),
              std::string::npos);
  }
  {
    MiqpProblem p = good;
    p.disjunctions[0].alternatives.clear();
    EXPECT_NE(invalid_message([&] { validate(p); }).find("has no alternatives"), std::string::npos);
  }
  {
    MiqpProblem p = good;
    p.lb(0) = 11.0;
    EXPECT_NE(invalid_message([&] { validate(p); }).find("lb[0] = 11 > ub[0] = 10"),
              std::string::npos);
  }
  {
    MiqpProblem p = good;
    p.inequalities.A = Eigen::MatrixXd::Ones(2, 1);
    p.inequalities.b = Eigen::VectorXd::Ones(3);
    EXPECT_NE(invalid_message([&] { validate(p); }).find("inequalities.b has size 3, expected 2"),
              std::string::npos);
  }
  {
    MiqpSettings s;
    s.node_limit = 0;
    EXPECT_NE(invalid_message([&] { solver->solve(good, s); }).find("node_limit = 0"),
              std::string::npos);
    s = MiqpSettings{};
    s.feasibility_tol = 0.0;
    EXPECT_NE(invalid_message([&] { solver->solve(good, s); }).find("feasibility_tol"),
              std::string::npos);
    s = MiqpSettings{};
    s.relative_gap = -1.0;
    EXPECT_NE(invalid_message([&] { validate(s); }).find("relative_gap"), std::string::npos);
  }
  EXPECT_NE(invalid_message([&] {
              solver->solve(good, {}, {0, 1});
            }).find("warm_start_choices has size 2"),
            std::string::npos);
  EXPECT_NE(
      invalid_message([&] { solver->solve(good, {}, {2}); }).find("warm_start_choices[0] = 2"),
      std::string::npos);
  // validation comes first in every backend, the stub without Bonmin included
  EXPECT_NE(invalid_message([&] {
              make_bonmin_solver()->solve(good, {}, {5});
            }).find("warm_start_choices"),
            std::string::npos);
}

TEST(Miqp, CheckSolutionIsIndependentOfTheSolver) {
  const MiqpProblem p = one_dimensional(3.0);
  EXPECT_TRUE(check_solution(p, Eigen::VectorXd::Constant(1, 1.0), 1e-9).feasible);
  EXPECT_TRUE(check_solution(p, Eigen::VectorXd::Constant(1, 5.0), 1e-9).feasible);
  const SolutionCheck c = check_solution(p, Eigen::VectorXd::Constant(1, 2.0), 1e-9);
  EXPECT_FALSE(c.feasible);
  EXPECT_NEAR(c.worst_violation, 1.0, 1e-12);  // nearest alternative z ≤ 1 is 1 away
  EXPECT_NE(c.worst_constraint.find("disjunction 0 (gap)"), std::string::npos);
  EXPECT_FALSE(check_solution(p, Eigen::VectorXd::Constant(1, 11.0), 1e-9).feasible);
  EXPECT_FALSE(check_solution(p, Eigen::VectorXd::Constant(2, 1.0), 1e-9).feasible);
  EXPECT_FALSE(
      check_solution(p, Eigen::VectorXd::Constant(1, std::numeric_limits<double>::quiet_NaN()), 1)
          .feasible);
}

// Every field of two results equal bit for bit (except the wall clock).
void expect_identical(const MiqpResult& a, const MiqpResult& b) {
  EXPECT_EQ(a.status, b.status);
  ASSERT_EQ(a.z.size(), b.z.size());
  EXPECT_EQ(std::memcmp(a.z.data(), b.z.data(), sizeof(double) * a.z.size()), 0);
  EXPECT_EQ(std::memcmp(&a.objective, &b.objective, sizeof(double)), 0);
  EXPECT_EQ(a.chosen, b.chosen);
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.qp_solves, b.qp_solves);
}

// The 200-instance campaign against Bonmin; feasibility of both answers checked independently.
TEST(MiqpCampaign, BranchAndBoundMatchesBonminOn200Instances) {
  if (!bonmin_available()) GTEST_SKIP() << "built without Bonmin";
  std::mt19937_64 rng(20110101);
  auto bnb = make_branch_and_bound_solver();
  auto bonmin = make_bonmin_solver();
  int optimal = 0, infeasible = 0, bonmin_worse = 0;
  double worst_rel = 0.0;
  for (int i = 0; i < 200; ++i) {
    InstanceOptions o;
    const MiqpProblem p = testing::campaign_instance(rng, &o);
    SCOPED_TRACE("instance " + std::to_string(i) + " dim " + std::to_string(o.dim) + " obstacles " +
                 std::to_string(o.obstacles) + " neighbours " + std::to_string(o.neighbours) +
                 (o.inter_sample ? " inter-sample" : "") +
                 (o.force_infeasible ? " forced-infeasible" : ""));
    const MiqpResult a = bnb->solve(p);
    const MiqpResult b = bonmin->solve(p);
    ASSERT_TRUE(a.status == MiqpStatus::optimal || a.status == MiqpStatus::infeasible) << a.message;
    EXPECT_TRUE(a.z.allFinite());
    if (o.force_infeasible) {
      EXPECT_EQ(a.status, MiqpStatus::infeasible);
    }
    if (a.status == MiqpStatus::infeasible) {
      ++infeasible;
      EXPECT_EQ(b.status, MiqpStatus::infeasible) << b.message;
      continue;
    }
    ++optimal;
    const SolutionCheck ca = check_solution(p, a.z, kCheckTol);
    EXPECT_TRUE(ca.feasible) << ca.worst_constraint << " violated by " << ca.worst_violation;
    EXPECT_NEAR(a.objective, objective_value(p, a.z), 1e-9 * std::max(1.0, std::abs(a.objective)));
    EXPECT_LE(a.best_bound, a.objective);
    ASSERT_EQ(b.status, MiqpStatus::optimal) << b.message;
    const SolutionCheck cb = check_solution(p, b.z, kCheckTol);
    EXPECT_TRUE(cb.feasible) << "bonmin: " << cb.worst_constraint << " violated by "
                             << cb.worst_violation;
    EXPECT_TRUE(same_objective(a.objective, b.objective))
        << "bnb " << a.objective << " bonmin " << b.objective;
    worst_rel = std::max(
        worst_rel, std::abs(a.objective - b.objective) / std::max(1.0, std::abs(b.objective)));
    if (b.objective > a.objective) ++bonmin_worse;
    // chosen alternatives hold at z
    for (size_t d = 0; d < p.disjunctions.size(); ++d) {
      const LinearRows& alt = p.disjunctions[d].alternatives[a.chosen[d]];
      EXPECT_LE((alt.A * a.z - alt.b).maxCoeff(), kCheckTol) << "disjunction " << d;
    }
  }
  RecordProperty("optimal", optimal);
  RecordProperty("infeasible", infeasible);
  std::printf(
      "[campaign] %d optimal, %d infeasible, worst relative objective difference %.2e, "
      "bonmin above bnb on %d\n",
      optimal, infeasible, worst_rel, bonmin_worse);
  EXPECT_GE(infeasible, 5);
  EXPECT_GE(optimal, 150);
}

TEST(MiqpCampaign, BranchAndBoundMatchesBruteForceOnTinyInstances) {
  std::mt19937_64 rng(424242);
  auto bnb = make_branch_and_bound_solver();
  int feasible = 0;
  for (int i = 0; i < 40; ++i) {
    InstanceOptions o;
    o.dim = 2;
    o.horizon = 2;
    o.obstacles = 1;
    o.neighbours = 1;
    o.inter_sample = i % 5 == 4;
    o.force_infeasible = i % 10 == 9;
    const MiqpProblem p = testing::make_mpc_instance(rng, o);
    SCOPED_TRACE("tiny instance " + std::to_string(i));
    ASSERT_LE(testing::combinations(p), 4096);
    const BruteForce ref = testing::brute_force(p);
    for (MiqpSearch search : {MiqpSearch::depth_first_then_best_bound, MiqpSearch::best_bound}) {
      MiqpSettings s;
      s.search = search;
      const MiqpResult r = bnb->solve(p, s);
      if (!ref.feasible) {
        EXPECT_EQ(r.status, MiqpStatus::infeasible);
        continue;
      }
      ASSERT_EQ(r.status, MiqpStatus::optimal) << r.message;
      EXPECT_TRUE(same_objective(r.objective, ref.objective))
          << r.objective << " vs " << ref.objective;
      EXPECT_LT(r.qp_solves, ref.combinations);
    }
    feasible += ref.feasible;
  }
  EXPECT_GE(feasible, 25);
}

TEST(MiqpCampaign, SearchOrdersAgree) {
  std::mt19937_64 rng(7);
  auto bnb = make_branch_and_bound_solver();
  MiqpSettings best;
  best.search = MiqpSearch::best_bound;
  for (int i = 0; i < 60; ++i) {
    const MiqpProblem p = testing::campaign_instance(rng);
    const MiqpResult a = bnb->solve(p);
    const MiqpResult b = bnb->solve(p, best);
    ASSERT_EQ(a.status, b.status);
    if (a.status == MiqpStatus::optimal) {
      EXPECT_TRUE(same_objective(a.objective, b.objective)) << i;
    }
  }
}

TEST(MiqpCampaign, WarmStartGivesTheSameOptimumWithFewerNodes) {
  std::mt19937_64 rng(99);
  auto bnb = make_branch_and_bound_solver();
  int64_t cold_nodes = 0, warm_nodes = 0;
  int compared = 0;
  for (int i = 0; i < 100; ++i) {
    const MiqpProblem p = testing::campaign_instance(rng);
    const MiqpResult cold = bnb->solve(p);
    if (cold.status != MiqpStatus::optimal) continue;
    const MiqpResult warm = bnb->solve(p, {}, cold.chosen);
    ASSERT_EQ(warm.status, MiqpStatus::optimal) << warm.message;
    EXPECT_TRUE(same_objective(cold.objective, warm.objective)) << i;
    EXPECT_TRUE(check_solution(p, warm.z, kCheckTol).feasible);
    cold_nodes += cold.nodes;
    warm_nodes += warm.nodes;
    ++compared;
    // a partial warm start (half the entries unknown) is still correct
    std::vector<int> partial = cold.chosen;
    for (size_t d = 0; d < partial.size(); d += 2) partial[d] = -1;
    const MiqpResult half = bnb->solve(p, {}, partial);
    EXPECT_TRUE(same_objective(cold.objective, half.objective)) << i;
    // a wrong warm start (every alternative 0) is still correct
    const MiqpResult wrong = bnb->solve(p, {}, std::vector<int>(partial.size(), 0));
    EXPECT_TRUE(same_objective(cold.objective, wrong.objective)) << i;
  }
  std::printf("[warm start] %d instances: %lld nodes cold, %lld warm\n", compared,
              static_cast<long long>(cold_nodes), static_cast<long long>(warm_nodes));
  EXPECT_LT(warm_nodes, cold_nodes);
}

TEST(MiqpCampaign, NodeLimitReturnsTheBestFeasiblePoint) {
  std::mt19937_64 rng(31337);
  auto bnb = make_branch_and_bound_solver();
  int with_incumbent = 0, without = 0;
  for (int i = 0; i < 80; ++i) {
    InstanceOptions o;
    o.dim = 3;
    o.obstacles = 3;
    o.neighbours = 2;
    const MiqpProblem p = testing::make_mpc_instance(rng, o);
    const MiqpResult full = bnb->solve(p);
    if (full.status != MiqpStatus::optimal || full.nodes < 4) continue;
    for (int64_t limit : {int64_t{1}, full.nodes / 2, full.nodes - 1}) {
      if (limit < 1) continue;
      MiqpSettings s;
      s.node_limit = limit;
      const MiqpResult r = bnb->solve(p, s);
      EXPECT_LE(r.nodes, limit);
      EXPECT_TRUE(r.z.allFinite());
      if (r.status == MiqpStatus::optimal) continue;  // proven early (pruned at the limit)
      if (r.status == MiqpStatus::node_limit) {
        ++with_incumbent;
        EXPECT_TRUE(check_solution(p, r.z, kCheckTol).feasible);
        EXPECT_GE(r.objective, full.objective - 1e-9 * std::max(1.0, std::abs(full.objective)));
        EXPECT_LE(r.best_bound, full.objective + 1e-9 * std::max(1.0, std::abs(full.objective)));
        EXPECT_FALSE(r.message.empty());
      } else {
        ASSERT_EQ(r.status, MiqpStatus::node_limit_no_feasible) << to_string(r.status);
        ++without;
        EXPECT_TRUE(r.z.isZero());
        EXPECT_EQ(r.chosen, std::vector<int>(p.disjunctions.size(), -1));
      }
    }
    // with the optimum as warm start, the first dive reaches a feasible leaf within
    // 1 + #disjunctions nodes (each dive node fixes one more preferred alternative); in
    // best-bound mode the preferred leaf is solved first, so one node is enough
    MiqpSettings dive;
    dive.node_limit = 1 + static_cast<int64_t>(p.disjunctions.size());
    const MiqpResult warm = bnb->solve(p, dive, full.chosen);
    ASSERT_TRUE(has_solution(warm.status)) << to_string(warm.status);
    MiqpSettings one;
    one.node_limit = 1;
    one.search = MiqpSearch::best_bound;
    const MiqpResult leaf = bnb->solve(p, one, full.chosen);
    ASSERT_TRUE(has_solution(leaf.status)) << to_string(leaf.status);
    EXPECT_TRUE(same_objective(leaf.objective, full.objective));
  }
  EXPECT_GT(with_incumbent, 0);
  EXPECT_GT(without, 0);
}

TEST(MiqpCampaign, DeterministicBitForBit) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 30; ++i) {
    const MiqpProblem p = testing::campaign_instance(rng);
    // a fresh solver object and a reused one give the same bits
    auto s1 = make_branch_and_bound_solver();
    const MiqpResult a = s1->solve(p);
    const MiqpResult b = s1->solve(p);
    const MiqpResult c = make_branch_and_bound_solver()->solve(p);
    expect_identical(a, b);
    expect_identical(a, c);
  }
}

TEST(MiqpCampaign, SolversInParallelThreadsAgreeWithSerial) {
  if (!bonmin_available()) GTEST_SKIP() << "built without Bonmin";
  // one branch-and-bound object per thread; Bonmin objects share its internal mutex
  std::mt19937_64 rng(11);
  std::vector<MiqpProblem> problems;
  for (int i = 0; i < 6; ++i) problems.push_back(testing::campaign_instance(rng));
  std::vector<MiqpResult> serial, bonmin_serial;
  for (const auto& p : problems) {
    serial.push_back(make_branch_and_bound_solver()->solve(p));
    bonmin_serial.push_back(make_bonmin_solver()->solve(p));
  }
  std::vector<MiqpResult> par(problems.size()), bonmin_par(problems.size());
  auto work = [&](size_t first) {
    auto bnb = make_branch_and_bound_solver();
    auto bonmin = make_bonmin_solver();
    for (size_t i = first; i < problems.size(); i += 2) {
      par[i] = bnb->solve(problems[i]);
      bonmin_par[i] = bonmin->solve(problems[i]);
    }
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  for (size_t i = 0; i < problems.size(); ++i) {
    expect_identical(serial[i], par[i]);
    EXPECT_EQ(bonmin_serial[i].status, bonmin_par[i].status);
    if (has_solution(bonmin_serial[i].status)) {
      EXPECT_TRUE(same_objective(bonmin_serial[i].objective, bonmin_par[i].objective));
    }
  }
}

TEST(Miqp, UnboundedRelaxationIsAnErrorStatusNotANaN) {
  // H = 0 (an LP), f = −1 on a free variable: the relaxation is unbounded below
  MiqpProblem p;
  p.H = Eigen::MatrixXd::Zero(1, 1);
  p.f = Eigen::VectorXd::Constant(1, -1.0);
  p.lb = Eigen::VectorXd::Constant(1, -std::numeric_limits<double>::infinity());
  p.ub = Eigen::VectorXd::Constant(1, std::numeric_limits<double>::infinity());
  p.disjunctions.push_back(Disjunction{{row({1.0}, 1.0), row({-1.0}, -5.0)}, "gap"});
  const MiqpResult r = make_branch_and_bound_solver()->solve(p);
  EXPECT_EQ(r.status, MiqpStatus::error);
  EXPECT_NE(r.message.find("unbounded"), std::string::npos) << r.message;
  EXPECT_TRUE(r.z.allFinite());
  EXPECT_EQ(r.z.size(), 1);
  // the same LP with a bound is fine: z = 10 on the z ≥ 5 side
  p.ub(0) = 10.0;
  const MiqpResult b = make_branch_and_bound_solver()->solve(p);
  ASSERT_EQ(b.status, MiqpStatus::optimal) << b.message;
  EXPECT_NEAR(b.z(0), 10.0, 1e-9);
  EXPECT_EQ(b.chosen, std::vector<int>({1}));
}

TEST(Miqp, BonminNeedsFiniteBoundsForBigM) {
  MiqpProblem p = one_dimensional(3.0);
  p.lb(0) = -std::numeric_limits<double>::infinity();
  const MiqpResult r = make_bonmin_solver()->solve(p);
  EXPECT_EQ(r.status, MiqpStatus::error);
  EXPECT_NE(r.message.find("finite bounds"), std::string::npos);
  EXPECT_TRUE(r.z.allFinite());
  // the branch-and-bound does not need them
  const MiqpResult b = make_branch_and_bound_solver()->solve(p);
  EXPECT_EQ(b.status, MiqpStatus::optimal);
}

}  // namespace
}  // namespace skein::solver
