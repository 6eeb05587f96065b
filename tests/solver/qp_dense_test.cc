// The dense Goldfarb–Idnani node QP against Clp (the reference) and an independent KKT check, on
// random QPs (incl. degenerate and infeasible ones) and on node QPs of MPC-shaped MIQPs; bad
// input; warm starts; and the branch-and-bound with dense nodes against Clp nodes and brute force.
#include "controller/solver/qp_dense.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include "controller/solver/miqp.h"
#include "controller/solver/qp_clp.h"
#include "tests/solver/miqp_support.h"

namespace skein::solver {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kQpTol = 1e-9;   // the primal tolerance both backends are given (as in the B&B)
constexpr double kObjRel = 1e-9;  // dense vs Clp objective, relative to max(1, |J|)
constexpr double kKkt = 1e-9;     // KKT residuals, each relative to its own scale (see kkt())

// The rows of a node QP written out by the test itself, in the order DenseNodeQp documents
// (equalities, inequalities, finite bounds, alternative rows), so the KKT check does not read
// the solver's copy.
struct Rows {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  int n_eq = 0;
  std::vector<char> on;
};

Rows rows_of(const MiqpProblem& p, const std::vector<int>& chosen) {
  const int n = static_cast<int>(p.f.size());
  std::vector<Eigen::RowVectorXd> a;
  std::vector<double> b;
  std::vector<char> on;
  auto push = [&](const Eigen::RowVectorXd& r, double rhs, bool is_on) {
    a.push_back(r);
    b.push_back(rhs);
    on.push_back(is_on ? 1 : 0);
  };
  for (Eigen::Index i = 0; i < p.equalities.A.rows(); ++i)
    push(p.equalities.A.row(i), p.equalities.b(i), true);
  for (Eigen::Index i = 0; i < p.inequalities.A.rows(); ++i)
    push(p.inequalities.A.row(i), p.inequalities.b(i), true);
  for (int j = 0; j < n; ++j) {
    Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(n);
    e(j) = 1.0;
    if (std::isfinite(p.lb(j))) push(-e, -p.lb(j), true);
    if (std::isfinite(p.ub(j))) push(e, p.ub(j), true);
  }
  for (size_t d = 0; d < p.disjunctions.size(); ++d) {
    for (size_t k = 0; k < p.disjunctions[d].alternatives.size(); ++k) {
      const LinearRows& alt = p.disjunctions[d].alternatives[k];
      const bool is_on = !chosen.empty() && chosen[d] == static_cast<int>(k);
      for (Eigen::Index i = 0; i < alt.A.rows(); ++i) push(alt.A.row(i), alt.b(i), is_on);
    }
  }
  Rows r;
  r.A.resize(static_cast<Eigen::Index>(a.size()), n);
  r.b.resize(static_cast<Eigen::Index>(b.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    r.A.row(static_cast<Eigen::Index>(i)) = a[i];
    r.b(static_cast<Eigen::Index>(i)) = b[i];
  }
  r.n_eq = static_cast<int>(p.equalities.A.rows());
  r.on = on;
  return r;
}

// Worst of the four KKT residuals, each relative:
//  stationarity ‖Hz + f + A'λ‖∞ / (1 + ‖f‖∞ + ‖Hz‖∞ + max_i ‖λ_i a_i‖∞),
//  primal (a'z − b)₊ / (1 + |b|) (equalities |a'z − b|), dual (−λ_i)₊ for inequalities,
//  complementarity |λ_i (a_i'z − b_i)| / ((1 + |b_i|)(1 + ‖λ‖∞)); switched-off rows need λ = 0.
double kkt(const MiqpProblem& p, const Rows& r, const Eigen::VectorXd& z,
           const Eigen::VectorXd& lambda) {
  const Eigen::VectorXd Hz = p.H * z;
  Eigen::VectorXd g = Hz + p.f;
  double lam_scale = 0.0;
  for (Eigen::Index i = 0; i < r.A.rows(); ++i) {
    g += lambda(i) * r.A.row(i).transpose();
    lam_scale = std::max(lam_scale, std::abs(lambda(i)) * r.A.row(i).cwiseAbs().maxCoeff());
  }
  double worst = g.cwiseAbs().maxCoeff() /
                 (1.0 + p.f.cwiseAbs().maxCoeff() + Hz.cwiseAbs().maxCoeff() + lam_scale);
  const double lmax = lambda.size() ? lambda.cwiseAbs().maxCoeff() : 0.0;
  for (Eigen::Index i = 0; i < r.A.rows(); ++i) {
    const double s = r.A.row(i).dot(z) - r.b(i);
    const double scale = 1.0 + std::abs(r.b(i));
    if (!r.on[i]) {
      worst = std::max(worst, std::abs(lambda(i)));
      continue;
    }
    if (i < r.n_eq) {
      worst = std::max(worst, std::abs(s) / scale);
      continue;
    }
    worst = std::max(worst, std::max(0.0, s) / scale);
    worst = std::max(worst, std::max(0.0, -lambda(i)));
    worst = std::max(worst, std::abs(lambda(i) * s) / (scale * (1.0 + lmax)));
  }
  return worst;
}

struct Compared {
  QpStatus dense = QpStatus::failed, clp = QpStatus::failed;
  double dense_J = 0.0, clp_J = 0.0, kkt = kInf;
  Eigen::VectorXd z;  // the dense point
};

// Solve the node QP with `chosen` alternatives switched on with both backends, from cold.
Compared compare(const MiqpProblem& p, const std::vector<int>& chosen) {
  Compared c;
  DenseNodeQp dense(p, kQpTol);
  ClpNodeQp clp(p, kQpTol);
  for (size_t d = 0; d < chosen.size(); ++d) {
    if (chosen[d] < 0) continue;
    dense.set_alternative(static_cast<int>(d), chosen[d], true);
    clp.set_alternative(static_cast<int>(d), chosen[d], true);
  }
  Eigen::VectorXd zd, zc;
  c.dense = dense.solve(zd, c.dense_J);
  c.clp = clp.solve(zc, c.clp_J);
  if (c.dense == QpStatus::optimal) {
    EXPECT_TRUE(zd.allFinite());
    c.kkt = kkt(p, rows_of(p, chosen), zd, dense.multipliers());
    c.z = zd;
  }
  return c;
}

// A random strictly convex QP: n in [2, 30], H = M'M + δI, rows around a feasible point, some
// bounds, some equalities; `kind` adds the degenerate features.
enum class Kind { plain, duplicates, parallel, redundant_equalities, active_bounds, infeasible };

MiqpProblem random_qp(std::mt19937_64& rng, Kind kind) {
  std::uniform_int_distribution<int> dn(2, 30);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const int n = dn(rng);
  MiqpProblem p;
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = g(rng);
  p.H = M.transpose() * M + (0.05 + u01(rng)) * Eigen::MatrixXd::Identity(n, n);
  p.H = 0.5 * (p.H + p.H.transpose()).eval();
  p.f.resize(n);
  for (int j = 0; j < n; ++j) p.f(j) = 10.0 * g(rng);
  Eigen::VectorXd z_feas(n);
  for (int j = 0; j < n; ++j) z_feas(j) = g(rng);
  const int m = std::uniform_int_distribution<int>(0, 3 * n)(rng);
  p.inequalities.A.resize(m, n);
  p.inequalities.b.resize(m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) p.inequalities.A(i, j) = g(rng);
    // the feasible point strictly inside or on the row (u01 < 0.2: on it, degenerate)
    const double slack = u01(rng) < 0.2 ? 0.0 : u01(rng);
    p.inequalities.b(i) = p.inequalities.A.row(i).dot(z_feas) + slack;
  }
  const int me = std::uniform_int_distribution<int>(0, std::max(0, n / 3))(rng);
  p.equalities.A.resize(me, n);
  p.equalities.b.resize(me);
  for (int i = 0; i < me; ++i) {
    for (int j = 0; j < n; ++j) p.equalities.A(i, j) = g(rng);
    p.equalities.b(i) = p.equalities.A.row(i).dot(z_feas);
  }
  p.lb = Eigen::VectorXd::Constant(n, -kInf);
  p.ub = Eigen::VectorXd::Constant(n, kInf);
  for (int j = 0; j < n; ++j) {
    if (u01(rng) < 0.5) p.lb(j) = z_feas(j) - 2.0 * u01(rng);
    if (u01(rng) < 0.5) p.ub(j) = z_feas(j) + 2.0 * u01(rng);
  }
  auto append = [&](LinearRows& rows, const Eigen::RowVectorXd& a, double b) {
    const Eigen::Index k = rows.A.rows();
    rows.A.conservativeResize(k + 1, n);
    rows.b.conservativeResize(k + 1);
    rows.A.row(k) = a;
    rows.b(k) = b;
  };
  switch (kind) {
    case Kind::plain:
      break;
    case Kind::duplicates:  // exact copies of rows (several of them through z_feas)
      for (int i = 0; i < m; i += 2)
        append(p.inequalities, p.inequalities.A.row(i), p.inequalities.b(i));
      break;
    case Kind::parallel:  // the same half-space scaled, and a parallel row further out
      for (int i = 0; i < m; i += 2) {
        const double s = 0.1 + 10.0 * u01(rng);
        append(p.inequalities, s * p.inequalities.A.row(i), s * p.inequalities.b(i));
        append(p.inequalities, p.inequalities.A.row(i), p.inequalities.b(i) + u01(rng));
      }
      break;
    case Kind::redundant_equalities:  // combinations of the equalities, consistent
      if (me > 0) {
        Eigen::RowVectorXd a = Eigen::RowVectorXd::Zero(n);
        double b = 0.0;
        for (int i = 0; i < me; ++i) {
          const double w = g(rng);
          a += w * p.equalities.A.row(i);
          b += w * p.equalities.b(i);
        }
        append(p.equalities, a, b);
        append(p.equalities, p.equalities.A.row(0), p.equalities.b(0));
      }
      break;
    case Kind::active_bounds: {  // a tight box around the feasible point cuts the optimum
      for (int j = 0; j < n; ++j) {
        p.lb(j) = z_feas(j) - 0.1 * u01(rng);
        p.ub(j) = z_feas(j) + 0.1 * u01(rng);
        if (u01(rng) < 0.1) p.lb(j) = p.ub(j) = z_feas(j);  // a fixed variable
      }
      break;
    }
    case Kind::infeasible: {  // a row and its reversal with a gap, or a row outside the box
      if (u01(rng) < 0.5 || m == 0) {
        Eigen::RowVectorXd a(n);
        for (int j = 0; j < n; ++j) a(j) = g(rng);
        const double b = a.dot(z_feas);
        append(p.inequalities, a, b - 0.5);
        append(p.inequalities, -a, -b - 0.5 * u01(rng) - 1e-3);
      } else {
        const int j = std::uniform_int_distribution<int>(0, n - 1)(rng);
        p.ub(j) = z_feas(j);
        p.lb(j) = -kInf;
        Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(n);
        e(j) = -1.0;
        append(p.inequalities, e, -z_feas(j) - 0.01 - u01(rng));
      }
      break;
    }
  }
  return p;
}

// Same status and objective as Clp, and the KKT certificate. The one accepted difference is
// Clp being wrong, proven: the dense point has the KKT certificate AND passes check_solution (so
// the QP is feasible), and Clp said infeasible, failed, or returned a higher objective. Such
// cases are counted and reported by the campaigns (docs/benchmarks/solver.md).
void expect_agree(const MiqpProblem& p, const Compared& c, const std::string& what,
                  int* clp_wrong) {
  ASSERT_NE(c.dense, QpStatus::failed) << what;
  const bool dense_proven =
      c.dense == QpStatus::optimal && c.kkt <= kKkt &&
      check_solution(p, c.z, 1e-7).feasible;  // the B&B default feasibility_tol
  const bool clp_worse = c.clp == QpStatus::infeasible || c.clp == QpStatus::failed ||
                         (c.clp == QpStatus::optimal &&
                          c.clp_J - c.dense_J > kObjRel * std::max(1.0, std::abs(c.clp_J)));
  if (dense_proven && clp_worse) {
    ++*clp_wrong;
    if (*clp_wrong <= 5) {
      std::printf(
          "[dense qp] %s: Clp status %d objective %.12g, dense %.12g with KKT residual %.1e\n",
          what.c_str(), static_cast<int>(c.clp), c.clp_J, c.dense_J, c.kkt);
    }
    return;
  }
  ASSERT_EQ(c.dense, c.clp) << what;
  if (c.dense != QpStatus::optimal) return;
  EXPECT_LE(std::abs(c.dense_J - c.clp_J), kObjRel * std::max(1.0, std::abs(c.clp_J)))
      << what << ": dense " << c.dense_J << " clp " << c.clp_J;
  EXPECT_LE(c.kkt, kKkt) << what;
}

TEST(DenseQp, MatchesClpOnTwelveThousandRandomQps) {
  std::mt19937_64 rng(19830101);
  const Kind kinds[] = {Kind::plain,         Kind::duplicates,
                        Kind::parallel,      Kind::redundant_equalities,
                        Kind::active_bounds, Kind::infeasible};
  int optimal = 0, infeasible = 0, clp_wrong = 0;
  double worst_rel = 0.0, worst_kkt = 0.0;
  for (int i = 0; i < 12000; ++i) {
    const Kind kind = kinds[i % 6];
    const MiqpProblem p = random_qp(rng, kind);
    const Compared c = compare(p, {});
    const int wrong_before = clp_wrong;
    expect_agree(p, c,
                 "random QP " + std::to_string(i) + " kind " + std::to_string(i % 6) + " n " +
                     std::to_string(p.f.size()),
                 &clp_wrong);
    if (kind == Kind::infeasible) {
      EXPECT_EQ(c.dense, QpStatus::infeasible) << i;
    }
    if (c.dense == QpStatus::optimal && c.clp == QpStatus::optimal && clp_wrong == wrong_before) {
      ++optimal;
      worst_rel =
          std::max(worst_rel, std::abs(c.dense_J - c.clp_J) / std::max(1.0, std::abs(c.clp_J)));
      worst_kkt = std::max(worst_kkt, c.kkt);
    }
    infeasible += c.dense == QpStatus::infeasible;
    if (::testing::Test::HasFatalFailure()) return;
  }
  std::printf(
      "[dense qp] random: %d optimal, %d infeasible, worst |ΔJ|/max(1,|J|) %.1e, worst KKT %.1e, "
      "Clp wrongly infeasible %d\n",
      optimal, infeasible, worst_rel, worst_kkt, clp_wrong);
  // measured: 201 of 12000 (Clp infeasible, failed or above the certified optimum; none on the
  // MPC node QPs below); the bound only catches a change in kind
  EXPECT_LE(clp_wrong, 300) << "more than 2.5% proven Clp errors: look at them";
  EXPECT_GE(optimal, 7500);
  EXPECT_GE(infeasible, 2000);
}

TEST(DenseQp, MatchesClpOnMpcNodeQps) {
  // node QPs of MPC-shaped MIQPs: every disjunction's alternative drawn at random (most
  // combinations are infeasible: that is the point of the branch-and-bound), and the root
  std::mt19937_64 rng(20260101);
  int optimal = 0, infeasible = 0, clp_wrong = 0;
  double worst_rel = 0.0, worst_kkt = 0.0;
  for (int i = 0; i < 600; ++i) {
    testing::InstanceOptions o;
    const MiqpProblem p = testing::campaign_instance(rng, &o);
    for (int k = 0; k < 10; ++k) {
      std::vector<int> chosen(p.disjunctions.size(), -1);
      if (k > 0) {
        for (size_t d = 0; d < chosen.size(); ++d) {
          // k = 1..3: a few disjunctions fixed (shallow nodes), else all (leaves)
          if (k <= 3 && rng() % 3 != 0) continue;
          chosen[d] = static_cast<int>(rng() % p.disjunctions[d].alternatives.size());
        }
      }
      const Compared c = compare(p, chosen);
      expect_agree(p, c, "instance " + std::to_string(i) + " node " + std::to_string(k),
                   &clp_wrong);
      if (::testing::Test::HasFatalFailure()) return;
      if (c.dense == QpStatus::optimal) {
        ++optimal;
        worst_rel =
            std::max(worst_rel, std::abs(c.dense_J - c.clp_J) / std::max(1.0, std::abs(c.clp_J)));
        worst_kkt = std::max(worst_kkt, c.kkt);
      }
      infeasible += c.dense == QpStatus::infeasible;
    }
  }
  std::printf(
      "[dense qp] MPC nodes: %d optimal, %d infeasible, worst |ΔJ|/max(1,|J|) %.1e, worst KKT "
      "%.1e, "
      "Clp wrongly infeasible %d\n",
      optimal, infeasible, worst_rel, worst_kkt, clp_wrong);
  EXPECT_EQ(clp_wrong, 0);
  EXPECT_GE(optimal, 800);
  EXPECT_GE(infeasible, 3000);
}

TEST(DenseQp, WarmStartsAgreeWithColdSolves) {
  // the branch-and-bound's two warm paths on MPC instances: a child adding rows to the solved
  // parent (continue from its optimum), and a node restarted from an ancestor's active set after
  // the solver's state was discarded (an active row switched off)
  std::mt19937_64 rng(555);
  int warm_child = 0, warm_restart = 0;
  int64_t warm_iterations = 0, cold_iterations = 0;
  for (int i = 0; i < 400; ++i) {
    const MiqpProblem p = testing::campaign_instance(rng);
    const int D = static_cast<int>(p.disjunctions.size());
    DenseNodeQp qp(p, kQpTol);
    Eigen::VectorXd z;
    double J = 0.0;
    ASSERT_EQ(qp.solve(z, J), QpStatus::optimal);
    std::vector<int> chosen(D, -1);
    for (int d = 0; d < D; ++d) {
      std::vector<int> parent_active;
      qp.active_set(parent_active);
      const int a = static_cast<int>(rng() % p.disjunctions[d].alternatives.size());
      qp.set_alternative(d, a, true);
      chosen[d] = a;
      const QpStatus st = qp.solve(z, J);
      const Compared ref = compare(p, chosen);
      ASSERT_EQ(st, ref.clp) << "instance " << i << " depth " << d;
      if (st != QpStatus::optimal) break;
      EXPECT_TRUE(qp.last_was_warm());
      ++warm_child;
      warm_iterations += qp.last_iterations();
      {
        // the same node from cold, for the iteration count
        DenseNodeQp cold(p, kQpTol);
        for (int e = 0; e <= d; ++e) cold.set_alternative(e, chosen[e], true);
        Eigen::VectorXd zc;
        double Jc = 0.0;
        ASSERT_EQ(cold.solve(zc, Jc), QpStatus::optimal);
        EXPECT_FALSE(cold.last_was_warm());
        cold_iterations += cold.last_iterations();
      }
      EXPECT_LE(std::abs(J - ref.clp_J), kObjRel * std::max(1.0, std::abs(ref.clp_J)));
      EXPECT_LE(kkt(p, rows_of(p, chosen), z, qp.multipliers()), kKkt);
      // a sibling: switch this alternative off (state discarded if it was active) and another
      // on, restarted from the parent's active set
      const int b = (a + 1) % static_cast<int>(p.disjunctions[d].alternatives.size());
      qp.set_alternative(d, a, false);
      qp.set_alternative(d, b, true);
      chosen[d] = b;
      const QpStatus sb = qp.solve(z, J, &parent_active);
      const Compared rb = compare(p, chosen);
      ASSERT_EQ(sb, rb.clp) << "instance " << i << " sibling at depth " << d;
      if (sb == QpStatus::optimal) {
        warm_restart += qp.last_was_warm();
        EXPECT_LE(std::abs(J - rb.clp_J), kObjRel * std::max(1.0, std::abs(rb.clp_J)));
        EXPECT_LE(kkt(p, rows_of(p, chosen), z, qp.multipliers()), kKkt);
      }
      // back to the first alternative to go on down (cold or warm, whatever the state says)
      qp.set_alternative(d, b, false);
      qp.set_alternative(d, a, true);
      chosen[d] = a;
      ASSERT_EQ(qp.solve(z, J, &parent_active), QpStatus::optimal);
    }
  }
  std::printf(
      "[dense qp] warm children %d (%lld active-set changes, %lld from cold), warm restarts %d\n",
      warm_child, static_cast<long long>(warm_iterations), static_cast<long long>(cold_iterations),
      warm_restart);
  EXPECT_LT(2 * warm_iterations, cold_iterations);  // the point of the warm start
  EXPECT_GE(warm_child, 250);
  EXPECT_GE(warm_restart, 40);
}

MiqpProblem box_problem(const Eigen::MatrixXd& H, const Eigen::VectorXd& f) {
  MiqpProblem p;
  p.H = H;
  p.f = f;
  p.lb = Eigen::VectorXd::Constant(f.size(), -1.0);
  p.ub = Eigen::VectorXd::Constant(f.size(), 1.0);
  return p;
}

TEST(DenseQp, BadInputIsAStatusNeverAHangOrNaN) {
  Eigen::VectorXd z = Eigen::VectorXd::Constant(2, 7.0);
  double J = 3.0;
  // singular (PSD, rank 1) and indefinite H
  for (const Eigen::Matrix2d& H : {Eigen::Matrix2d((Eigen::Matrix2d() << 1, 1, 1, 1).finished()),
                                   Eigen::Matrix2d((Eigen::Matrix2d() << 1, 0, 0, -1).finished()),
                                   Eigen::Matrix2d::Zero().eval()}) {
    DenseNodeQp qp(box_problem(H, Eigen::Vector2d(1.0, -1.0)), kQpTol);
    EXPECT_FALSE(qp.usable());
    EXPECT_EQ(qp.solve(z, J), QpStatus::failed);
    EXPECT_NE(std::string(qp.why_unusable()), "");
  }
  EXPECT_EQ(z, Eigen::VectorXd::Constant(2, 7.0));  // untouched on failure
  // NaN in a row
  MiqpProblem p = box_problem(Eigen::Matrix2d::Identity(), Eigen::Vector2d(1.0, -1.0));
  p.inequalities.A = Eigen::RowVector2d(1.0, std::nan(""));
  p.inequalities.b = Eigen::VectorXd::Constant(1, 0.0);
  {
    DenseNodeQp qp(p, kQpTol);
    EXPECT_EQ(qp.solve(z, J), QpStatus::failed);
  }
  // contradictory equalities (z0 + z1 = 1 and = 2) → infeasible; consistent copies are fine
  p.inequalities = LinearRows{};
  p.equalities.A = (Eigen::Matrix2d() << 1, 1, 1, 1).finished();
  p.equalities.b = Eigen::Vector2d(1.0, 2.0);
  {
    DenseNodeQp qp(p, kQpTol);
    EXPECT_EQ(qp.solve(z, J), QpStatus::infeasible);
    ClpNodeQp clp(p, kQpTol);
    EXPECT_EQ(clp.solve(z, J), QpStatus::infeasible);
  }
  p.equalities.b = Eigen::Vector2d(1.0, 1.0);
  {
    DenseNodeQp qp(p, kQpTol);
    ASSERT_EQ(qp.solve(z, J), QpStatus::optimal);
    // min ½|z|² + z0 − z1 on z0 + z1 = 1: z = (0, 1)
    EXPECT_NEAR(z(0), 0.0, 1e-12);
    EXPECT_NEAR(z(1), 1.0, 1e-12);
  }
  // more equalities than variables, all consistent (a fixed point)
  p.equalities.A = (Eigen::Matrix<double, 3, 2>() << 1, 0, 0, 1, 1, 1).finished();
  p.equalities.b = Eigen::Vector3d(0.25, 0.5, 0.75);
  {
    DenseNodeQp qp(p, kQpTol);
    ASSERT_EQ(qp.solve(z, J), QpStatus::optimal);
    EXPECT_NEAR(z(0), 0.25, 1e-12);
    EXPECT_NEAR(z(1), 0.5, 1e-12);
  }
}

TEST(DenseQp, IterationLimitIsAFailedStatus) {
  // min ½|z − c|² with c far outside the box: every one of the 2n bounds on the far side
  // must enter, one iteration each
  const int n = 12;
  MiqpProblem p = box_problem(Eigen::MatrixXd::Identity(n, n), Eigen::VectorXd::Constant(n, -5.0));
  Eigen::VectorXd z;
  double J = 0.0;
  {
    DenseNodeQp qp(p, kQpTol, n - 1);
    EXPECT_EQ(qp.solve(z, J), QpStatus::failed);
    EXPECT_EQ(qp.last_iterations(), n);  // the one over the limit stopped it
  }
  DenseNodeQp qp(p, kQpTol, n);
  ASSERT_EQ(qp.solve(z, J), QpStatus::optimal);
  EXPECT_EQ(qp.last_iterations(), n);
  EXPECT_LE((z - Eigen::VectorXd::Ones(n)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(DenseQp, HighlyDegenerateVertexTerminates) {
  // 40 rows through one point (many copies, scaled copies and rows that are combinations of
  // others), with the unconstrained minimum outside: the classic setting for cycling. It must
  // end optimal, agree with Clp, and stay within the iteration limit.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = 4;
  MiqpProblem p = box_problem(Eigen::MatrixXd::Identity(n, n), Eigen::VectorXd::Constant(n, -3.0));
  p.lb.setConstant(-kInf);
  p.ub.setConstant(kInf);
  p.inequalities.A.resize(40, n);
  p.inequalities.b.setZero(40);
  for (int i = 0; i < 40; ++i) {
    if (i < 4) {
      p.inequalities.A.row(i) = Eigen::RowVectorXd::Unit(n, i);
    } else if (i < 20) {
      p.inequalities.A.row(i) = (1.0 + (i % 3)) * Eigen::RowVectorXd::Unit(n, i % 4);
    } else {
      for (int j = 0; j < n; ++j) p.inequalities.A(i, j) = std::abs(g(rng));
    }
  }
  const Compared c = compare(p, {});
  int clp_wrong = 0;
  expect_agree(p, c, "degenerate vertex", &clp_wrong);
  EXPECT_EQ(clp_wrong, 0);
  DenseNodeQp qp(p, kQpTol);
  Eigen::VectorXd z;
  double J = 0.0;
  ASSERT_EQ(qp.solve(z, J), QpStatus::optimal);
  EXPECT_LE(z.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE(qp.last_iterations(), 50);
}

// --- the branch-and-bound with dense nodes

MiqpSettings dense_settings() {
  MiqpSettings s;
  s.node_qp = NodeQpBackend::dense;
  return s;
}

// the reference, explicit: the default may change
MiqpSettings clp_settings() {
  MiqpSettings s;
  s.node_qp = NodeQpBackend::clp;
  return s;
}

bool same(double a, double b) { return std::abs(a - b) <= kObjRel * std::max(1.0, std::abs(b)); }

TEST(DenseMiqp, MatchesClpNodesOnThe200InstanceCampaign) {
  // the campaign of MiqpCampaign.BranchAndBoundMatchesBonminOn200Instances (same seed)
  std::mt19937_64 rng(20110101);
  auto bnb = make_branch_and_bound_solver();
  int optimal = 0, same_nodes = 0;
  int64_t nodes_dense = 0, nodes_clp = 0, fallbacks = 0;
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const MiqpProblem p = testing::campaign_instance(rng);
    const MiqpResult c = bnb->solve(p, clp_settings());
    const MiqpResult d = bnb->solve(p, dense_settings());
    ASSERT_EQ(d.status, c.status) << "instance " << i << ": " << d.message;
    fallbacks += d.node_qp_fallbacks;
    nodes_dense += d.nodes;
    nodes_clp += c.nodes;
    same_nodes += d.nodes == c.nodes;
    if (!has_solution(c.status)) continue;
    ++optimal;
    EXPECT_TRUE(same(d.objective, c.objective))
        << "instance " << i << ": dense " << d.objective << " clp " << c.objective;
    worst =
        std::max(worst, std::abs(d.objective - c.objective) / std::max(1.0, std::abs(c.objective)));
    EXPECT_TRUE(check_solution(p, d.z, 1e-7).feasible);
    EXPECT_LE(d.best_bound, d.objective);
  }
  std::printf(
      "[dense miqp] campaign: %d optimal, worst |ΔJ|/max(1,|J|) %.1e, nodes dense %lld clp %lld "
      "(equal on %d), fallbacks %lld\n",
      optimal, worst, static_cast<long long>(nodes_dense), static_cast<long long>(nodes_clp),
      same_nodes, static_cast<long long>(fallbacks));
  EXPECT_EQ(fallbacks, 0);
}

TEST(DenseMiqp, MatchesBruteForceOnTinyInstances) {
  std::mt19937_64 rng(424242);
  auto bnb = make_branch_and_bound_solver();
  int feasible = 0;
  for (int i = 0; i < 40; ++i) {
    testing::InstanceOptions o;
    o.dim = 2;
    o.horizon = 2;
    o.obstacles = 1;
    o.neighbours = 1;
    o.inter_sample = i % 5 == 4;
    o.force_infeasible = i % 10 == 9;
    const MiqpProblem p = testing::make_mpc_instance(rng, o);
    const testing::BruteForce ref = testing::brute_force(p);
    for (MiqpSearch search : {MiqpSearch::depth_first_then_best_bound, MiqpSearch::best_bound}) {
      MiqpSettings s = dense_settings();
      s.search = search;
      const MiqpResult r = bnb->solve(p, s);
      if (!ref.feasible) {
        EXPECT_EQ(r.status, MiqpStatus::infeasible) << i;
        continue;
      }
      ASSERT_EQ(r.status, MiqpStatus::optimal) << r.message;
      EXPECT_TRUE(same(r.objective, ref.objective))
          << i << ": " << r.objective << " vs " << ref.objective;
    }
    feasible += ref.feasible;
  }
  EXPECT_GE(feasible, 25);
}

TEST(DenseMiqp, WarmStartChoicesAndBestBoundAgree) {
  std::mt19937_64 rng(99);
  auto bnb = make_branch_and_bound_solver();
  for (int i = 0; i < 60; ++i) {
    const MiqpProblem p = testing::campaign_instance(rng);
    const MiqpResult c = bnb->solve(p, clp_settings());
    MiqpSettings s = dense_settings();
    s.search = MiqpSearch::best_bound;
    const MiqpResult b = bnb->solve(p, s);
    ASSERT_EQ(b.status, c.status) << i;
    if (c.status != MiqpStatus::optimal) continue;
    EXPECT_TRUE(same(b.objective, c.objective)) << i;
    const MiqpResult w = bnb->solve(p, dense_settings(), c.chosen);
    ASSERT_EQ(w.status, MiqpStatus::optimal) << i;
    EXPECT_TRUE(same(w.objective, c.objective)) << i;
  }
}

TEST(DenseMiqp, DeterministicBitForBitAndNodeLimits) {
  std::mt19937_64 rng(5);
  int limited = 0;
  for (int i = 0; i < 30; ++i) {
    const MiqpProblem p = testing::campaign_instance(rng);
    auto s1 = make_branch_and_bound_solver();
    const MiqpResult a = s1->solve(p, dense_settings());
    const MiqpResult b = s1->solve(p, dense_settings());
    const MiqpResult c = make_branch_and_bound_solver()->solve(p, dense_settings());
    for (const MiqpResult* r : {&b, &c}) {
      ASSERT_EQ(a.status, r->status);
      ASSERT_EQ(a.z.size(), r->z.size());
      EXPECT_EQ(std::memcmp(a.z.data(), r->z.data(), sizeof(double) * a.z.size()), 0) << i;
      EXPECT_EQ(std::memcmp(&a.objective, &r->objective, sizeof(double)), 0) << i;
      EXPECT_EQ(a.chosen, r->chosen);
      EXPECT_EQ(a.nodes, r->nodes);
    }
    if (a.status != MiqpStatus::optimal || a.nodes < 3) continue;
    // a node limit: the same answer as Clp nodes under the same limit (the trees are the same)
    MiqpSettings ld = dense_settings(), lc = clp_settings();
    ld.node_limit = lc.node_limit = a.nodes / 2;
    const MiqpResult d = s1->solve(p, ld);
    const MiqpResult e = s1->solve(p, lc);
    ASSERT_EQ(d.status, e.status) << i;
    EXPECT_LE(d.nodes, ld.node_limit);
    if (has_solution(d.status)) {
      EXPECT_TRUE(same(d.objective, e.objective)) << i;
    }
    ++limited;
  }
  EXPECT_GE(limited, 3);
}

TEST(DenseMiqp, SemidefiniteHFallsBackToClpOnEveryNode) {
  // H singular (a zero direction the box closes): the dense QP refuses, Clp answers each node
  MiqpProblem p;
  p.H = Eigen::Matrix2d((Eigen::Matrix2d() << 2, 0, 0, 0).finished());
  p.f = Eigen::Vector2d(-7.0, 1.0);  // (z0 − 3.5)² + z1 − 12.25
  p.lb = Eigen::Vector2d(-10.0, -10.0);
  p.ub = Eigen::Vector2d(10.0, 10.0);
  LinearRows left, right;
  left.A = Eigen::RowVector2d(1.0, 0.0);
  left.b = Eigen::VectorXd::Constant(1, 1.0);
  right.A = Eigen::RowVector2d(-1.0, 0.0);
  right.b = Eigen::VectorXd::Constant(1, -5.0);
  p.disjunctions.push_back(Disjunction{{left, right}, "gap"});
  auto bnb = make_branch_and_bound_solver();
  const MiqpResult c = bnb->solve(p, clp_settings());
  const MiqpResult d = bnb->solve(p, dense_settings());
  ASSERT_EQ(c.status, MiqpStatus::optimal) << c.message;
  ASSERT_EQ(d.status, MiqpStatus::optimal) << d.message;
  EXPECT_EQ(d.node_qp_fallbacks, d.nodes);
  EXPECT_GT(d.nodes, 0);
  EXPECT_EQ(c.node_qp_fallbacks, 0);
  EXPECT_TRUE(same(d.objective, c.objective));
  EXPECT_NEAR(d.z(0), 5.0, 1e-7);  // 2.25 on the z0 ≥ 5 side against 6.25 at z0 = 1
  EXPECT_NEAR(d.z(1), -10.0, 1e-7);
}

}  // namespace
}  // namespace skein::solver
