// The formation as the periodic system (9): exact held-command model, monodromy (B.6)-(B.7).
// Eigen 3.4's Hessenberg step trips a GCC 12 -Wmaybe-uninitialized false positive (trmv_selector).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <algorithm>
#include <complex>
#include <iostream>

#include <gtest/gtest.h>

#include "controller/formation_system.h"
#include "tests/controller/controller_math_support.h"

namespace skein::controller {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using testing::dare_by_symplectic_eigenvectors;
using testing::expect_invalid;

const MatrixXd kQ = MatrixXd::Identity(4, 4);
const MatrixXd kR = 0.1 * MatrixXd::Identity(2, 2);

// eigenvalues as a sorted multiset (by modulus, then argument), for spectrum comparisons
std::vector<std::complex<double>> sorted(const Eigen::VectorXcd& ev) {
  std::vector<std::complex<double>> v(ev.data(), ev.data() + ev.size());
  std::sort(v.begin(), v.end(), [](auto a, auto b) {
    if (std::abs(std::abs(a) - std::abs(b)) > 1e-7) return std::abs(a) < std::abs(b);
    return std::arg(a) < std::arg(b);
  });
  return v;
}

void expect_same_spectrum(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  ASSERT_EQ(a.size(), b.size());
  // compare moduli (robust to clustered zeros) and the characteristic polynomial's traces
  auto sa = sorted(a), sb = sorted(b);
  for (size_t i = 0; i < sa.size(); ++i) EXPECT_NEAR(std::abs(sa[i]), std::abs(sb[i]), 1e-6);
  std::complex<double> ta = 0, tb = 0, ta2 = 0, tb2 = 0;
  for (size_t i = 0; i < sa.size(); ++i) {
    ta += sa[i];
    tb += sb[i];
    ta2 += sa[i] * sa[i];
    tb2 += sb[i] * sb[i];
  }
  EXPECT_NEAR(std::abs(ta - tb), 0.0, 1e-8);
  EXPECT_NEAR(std::abs(ta2 - tb2), 0.0, 1e-8);
}

// σ for a fleet of `n` (the sequence type validates on construction)
UpdateSequence seq_of(std::vector<std::vector<int>> e, int n = 3) { return UpdateSequence(std::move(e), n); }

TEST(FormationMonodromy, PaperSetupIsStable) {
  const std::vector<AutopilotModel> v(3, AutopilotModel{4, 3, 2});
  for (const UpdateSequence& seq : {seq_of({{0}, {1}, {2}}), seq_of({{0}, {1}, {0}, {2}})}) {
    const MonodromyReport r = formation_monodromy(v, 0.1, seq, kQ, kR);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.residual, 1e-9);
    EXPECT_TRUE(r.stable);
    EXPECT_LT(r.spectral_radius, 1.0);
    EXPECT_EQ(r.Psi.rows(), 18);
    std::cout << "  sigma of length " << seq.period() << ": spectral radius of Psi = " << r.spectral_radius
              << " (Riccati sweeps " << r.iterations << ", residual " << r.residual << ")\n";
    RecordProperty(seq.period() == 3 ? "rho_123" : "rho_1213", std::to_string(r.spectral_radius));
    const std::string text = describe(r, seq);
    EXPECT_NE(text.find(seq.period() == 3 ? "(1,2,3)" : "(1,2,1,3)"), std::string::npos) << text;
    EXPECT_NE(text.find("stable"), std::string::npos);
  }
}

TEST(FormationMonodromy, SpectrumInvariantUnderCyclicShifts) {
  std::vector<AutopilotModel> v{AutopilotModel{4, 3, 2}, AutopilotModel{6, 2, 2}, AutopilotModel{3, 4, 2}};
  for (std::vector<std::vector<int>> e : {std::vector<std::vector<int>>{{0}, {1}, {2}},
                                          std::vector<std::vector<int>>{{0}, {1}, {0}, {2}},
                                          std::vector<std::vector<int>>{{0, 1}, {2}, {1}}}) {
    const MonodromyReport ref = formation_monodromy(v, 0.1, seq_of(e), kQ, kR);
    for (size_t shift = 1; shift < e.size(); ++shift) {
      std::rotate(e.begin(), e.begin() + 1, e.end());
      const MonodromyReport r = formation_monodromy(v, 0.1, seq_of(e), kQ, kR);
      expect_same_spectrum(ref.eigenvalues, r.eigenvalues);
      EXPECT_NEAR(ref.spectral_radius, r.spectral_radius, 1e-9);
    }
  }
}

TEST(FormationMonodromy, HeldCommandModelIsExact) {
  // vehicle 0 updated at tick 0 then held for two ticks equals one 0.3 s step of its own model
  const AutopilotModel am{4, 3, 2};
  const FormationPeriodicSystem sys =
      formation_periodic_system({am, am, am}, 0.1, seq_of({{0}, {1}, {2}}));
  ASSERT_EQ(sys.state_dim, 18);
  VectorXd z = VectorXd::Zero(18);
  z.head(4) << 1, 2, 0.5, -0.5;
  VectorXd u0(2), u1(2), u2(2);
  u0 << 5, -1;
  u1 << 0, 3;
  u2 << -2, 2;
  z = sys.phases[0].A * z + sys.phases[0].B * u0;
  z = sys.phases[1].A * z + sys.phases[1].B * u1;
  z = sys.phases[2].A * z + sys.phases[2].B * u2;
  const LinearModel big = discretize(am, 0.3);
  VectorXd x0(4);
  x0 << 1, 2, 0.5, -0.5;
  EXPECT_LT((z.head(4) - (big.A * x0 + big.B * u0)).norm(), 1e-12);
  EXPECT_LT((z.segment(4, 2) - u0).norm(), 0.0 + 1e-15);  // held command stored
  EXPECT_LT((z.segment(16, 2) - u2).norm(), 1e-15);
}

TEST(FormationMonodromy, SingleVehicleUpdatedEveryTickMatchesItsDare) {
  // sigma = (0): the held command is overwritten every tick, so Psi's spectrum is the DARE closed
  // loop of the tick model plus d zeros
  const AutopilotModel am{4, 3, 2};
  const MonodromyReport r = formation_monodromy({am}, 0.1, seq_of({{0}}, 1), kQ, kR);
  const LinearModel lm = discretize(am, 0.1);
  const MatrixXd P = dare_by_symplectic_eigenvectors(lm.A, lm.B, kQ, kR);
  const MatrixXd K = -(kR + lm.B.transpose() * P * lm.B).ldlt().solve(lm.B.transpose() * P * lm.A);
  Eigen::VectorXcd ref(6);
  ref.head(4) = Eigen::EigenSolver<MatrixXd>(lm.A + lm.B * K, false).eigenvalues();
  ref.tail(2).setZero();
  expect_same_spectrum(ref, r.eigenvalues);
}

TEST(FormationMonodromy, UpdateGaps) {
  const UpdateSequence s = seq_of({{0}, {1}, {0}, {2}});
  EXPECT_EQ(s.gaps(0), (std::vector<int64_t>{2, 2}));
  EXPECT_EQ(s.gaps(1), (std::vector<int64_t>{4}));
  EXPECT_EQ(s.gaps(2), (std::vector<int64_t>{4}));
  EXPECT_EQ(s.first_update(2), 3);
  EXPECT_EQ(s.text(), "1,2,1,3");
  const UpdateSequence u = seq_of({{0}, {0}, {1}, {0}, {1}}, 2);
  EXPECT_EQ(u.gaps(0), (std::vector<int64_t>{1, 2, 2}));
  EXPECT_EQ(u.gaps(1), (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(seq_of({{0, 1}, {2}}).text(), "{1 2},3");
}

TEST(FormationMonodromy, BadInputIsRejectedWithNameAndValue) {
  const std::vector<AutopilotModel> v(3, AutopilotModel{});
  // the sequence refuses itself when it is made, naming the entry and the value
  expect_invalid([&] { seq_of({{0}, {1}, {0}}); }, "update_sequence", "never updates vehicle 3");
  expect_invalid([&] { seq_of({{0}, {3}, {2}}); }, "update_sequence[1]", "3");
  expect_invalid([&] { seq_of({{0}, {}, {1, 2}}); }, "update_sequence[1]", "{}");
  expect_invalid([&] { seq_of({{0, 0}, {1, 2}}); }, "update_sequence[0]", "1");
  expect_invalid([&] { UpdateSequence::from_names({{"a"}, {"c"}}, {"a", "b"}); }, "update_sequence[1]", "c");
  expect_invalid([&] { formation_monodromy(v, 0.1, seq_of({{0}, {1}}, 2), kQ, kR); }, "sequence.vehicle_count()", "2");
  expect_invalid([&] { formation_monodromy(v, 0.0, seq_of({{0}, {1}, {2}}), kQ, kR); }, "tick_s", "0");
  expect_invalid([&] { formation_monodromy(v, -0.1, seq_of({{0}, {1}, {2}}), kQ, kR); }, "tick_s", "-0.1");
  expect_invalid([&] { formation_monodromy(v, 0.1, seq_of({{0}, {1}, {2}}), kQ, MatrixXd::Zero(2, 2)); },
                 "R min eigenvalue", "0");
}

}  // namespace
}  // namespace skein::controller
