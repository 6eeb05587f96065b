// The formation as the periodic system (9): exact held-command model, monodromy (B.6)-(B.7).
// Eigen 3.4's Hessenberg step trips a GCC 12 -Wmaybe-uninitialized false positive (trmv_selector).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <complex>
#include <iostream>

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
UpdateSequence seq_of(std::vector<std::vector<int>> e, int n = 3) {
  return UpdateSequence(std::move(e), n);
}

TEST(FormationMonodromy, PaperSetupIsStable) {
  const std::vector<AutopilotModel> v(3, AutopilotModel{4, 3, 2});
  for (const UpdateSequence& seq : {seq_of({{0}, {1}, {2}}), seq_of({{0}, {1}, {0}, {2}})}) {
    const MonodromyReport r = formation_monodromy(v, 0.1, seq, kQ, kR);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.residual, 1e-9);
    EXPECT_TRUE(r.stable);
    EXPECT_LT(r.spectral_radius, 1.0);
    EXPECT_EQ(r.Psi.rows(), 18);
    std::cout << "  sigma of length " << seq.period()
              << ": spectral radius of Psi = " << r.spectral_radius << " (Riccati sweeps "
              << r.iterations << ", residual " << r.residual << ")\n";
    RecordProperty(seq.period() == 3 ? "rho_123" : "rho_1213", std::to_string(r.spectral_radius));
    const std::string text = describe(r, seq);
    EXPECT_NE(text.find(seq.period() == 3 ? "(1,2,3)" : "(1,2,1,3)"), std::string::npos) << text;
    EXPECT_NE(text.find("stable"), std::string::npos);
  }
}

TEST(FormationMonodromy, SpectrumInvariantUnderCyclicShifts) {
  std::vector<AutopilotModel> v{AutopilotModel{4, 3, 2}, AutopilotModel{6, 2, 2},
                                AutopilotModel{3, 4, 2}};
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
  expect_invalid(
      [&] {
        UpdateSequence::from_names({{"a"}, {"c"}}, {"a", "b"});
      },
      "update_sequence[1]", "c");
  expect_invalid(
      [&] {
        formation_monodromy(v, 0.1, seq_of({{0}, {1}}, 2), kQ, kR);
      },
      "sequence.vehicle_count()", "2");
  expect_invalid(
      [&] {
        formation_monodromy(v, 0.0, seq_of({{0}, {1}, {2}}), kQ, kR);
      },
      "tick_s", "0");
  expect_invalid(
      [&] {
        formation_monodromy(v, -0.1, seq_of({{0}, {1}, {2}}), kQ, kR);
      },
      "tick_s", "-0.1");
  expect_invalid(
      [&] {
        formation_monodromy(v, 0.1, seq_of({{0}, {1}, {2}}), kQ, MatrixXd::Zero(2, 2));
      },
      "R min eigenvalue", "0");
}

// ---- the per-vehicle (block) analysis against the dense reference

// The claim formation_monodromy_blocks rests on: the dense Psi is block diagonal over the
// vehicles' [x_i; c_i], each block is that vehicle's own periodic monodromy, and the spectrum is
// the union. Checked on small fleets with distinct models, group entries and uneven sequences.
TEST(FormationMonodromyBlocks, MatchDenseComputation) {
  const std::vector<AutopilotModel> models{AutopilotModel{4, 3, 2}, AutopilotModel{6, 2, 2},
                                           AutopilotModel{3, 4, 2}, AutopilotModel{5, 3.5, 2}};
  struct Case {
    std::vector<std::vector<int>> entries;
    int n;
  };
  const std::vector<Case> cases{
      {{{0}, {1}, {2}}, 3},
      {{{0}, {1}, {0}, {2}}, 3},       // (1,2,1,3): uneven gaps for the leader... and period 4
      {{{0, 1}, {2}}, 3},              // a group entry
      {{{0, 1}, {2}, {1}}, 3},         // group entry and an uneven vehicle
      {{{0}, {0}, {1}, {0}, {1}}, 2},  // gaps (1,2,2) and (2,3)
      {{{0, 2}, {1, 3}, {0}, {3}, {2, 1}}, 4},  // groups of two, uneven for everyone
      {{{0, 1, 2, 3}}, 4},                      // simultaneous-like: all every tick
  };
  for (const Case& c : cases) {
    const std::vector<AutopilotModel> v(models.begin(), models.begin() + c.n);
    const UpdateSequence seq = seq_of(c.entries, c.n);
    SCOPED_TRACE("sigma = (" + seq.text() + ")");
    const MonodromyReport dense = formation_monodromy(v, 0.1, seq, kQ, kR);
    const BlockMonodromyReport blocks = formation_monodromy_blocks(v, 0.1, seq, kQ, kR);
    ASSERT_EQ(blocks.state_dim, dense.system.state_dim);
    ASSERT_EQ(static_cast<int>(blocks.blocks.size()), c.n);
    EXPECT_TRUE(blocks.converged);
    EXPECT_LT(blocks.residual, 1e-9);
    const double scale = std::max(1.0, dense.Psi.cwiseAbs().maxCoeff());
    for (int i = 0; i < c.n; ++i) {
      const int oi = dense.system.state_offset[static_cast<size_t>(i)];
      // the diagonal block equals vehicle i's own monodromy
      EXPECT_LT((dense.Psi.block(oi, oi, 6, 6) - block_psi(blocks, i)).cwiseAbs().maxCoeff(),
                1e-8 * scale)
          << "vehicle " << i << "\ndense block:\n"
          << dense.Psi.block(oi, oi, 6, 6) << "\nper vehicle:\n"
          << block_psi(blocks, i);
      // and nothing couples it to the others
      for (int j = 0; j < c.n; ++j) {
        if (j == i) continue;
        const int oj = dense.system.state_offset[static_cast<size_t>(j)];
        EXPECT_LT(dense.Psi.block(oi, oj, 6, 6).cwiseAbs().maxCoeff(), 1e-10 * scale)
            << i << "," << j;
      }
    }
    expect_same_spectrum(dense.eigenvalues, blocks.eigenvalues);
    EXPECT_NEAR(dense.spectral_radius, blocks.spectral_radius, 1e-9);
    EXPECT_EQ(dense.stable, blocks.stable);
  }
}

TEST(FormationMonodromyBlocks, IdenticalPatternsShareOneSolve) {
  // ten vehicles, two per entry: five update patterns, one model
  std::vector<std::vector<int>> e;
  for (int j = 0; j < 5; ++j) e.push_back({j, j + 5});
  const std::vector<AutopilotModel> v(10, AutopilotModel{4, 3, 2});
  const BlockMonodromyReport r = formation_monodromy_blocks(v, 0.1, seq_of(e, 10), kQ, kR);
  EXPECT_EQ(r.solutions.size(), 5u);
  EXPECT_EQ(r.blocks[2].solution, r.blocks[7].solution);
  EXPECT_NE(r.blocks[2].solution, r.blocks[3].solution);
  // the phase-shifted patterns have the same spectrum (cyclic invariance)
  expect_same_spectrum(r.solutions[0].eigenvalues, r.solutions[3].eigenvalues);
  EXPECT_TRUE(r.stable);
}

TEST(FormationMonodromyBlocks, ScalesToAThousandVehicles) {
  // 1000 vehicles in 100 entries of 10 (one per group): dense would be 9000 x 9000 per phase
  const int m = 1000, L = 100;
  std::vector<std::vector<int>> e(static_cast<size_t>(L));
  for (int i = 0; i < m; ++i) e[static_cast<size_t>(i % L)].push_back(i);
  const std::vector<AutopilotModel> v(static_cast<size_t>(m), AutopilotModel{4, 3, 3});
  const auto t0 = std::chrono::steady_clock::now();
  const BlockMonodromyReport r = formation_monodromy_blocks(
      v, 0.1, seq_of(e, m), MatrixXd::Identity(6, 6), 0.1 * MatrixXd::Identity(3, 3));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.state_dim, 9000);
  EXPECT_EQ(r.eigenvalues.size(), 9000);
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.stable);
  // printed, not asserted: a wall-clock bound fails on a loaded machine or under a sanitizer
  // (53 s under ASan at load 6); the figure belongs to the benchmarks (docs/benchmarks.md)
  std::cout << "  1000 vehicles, L = 100: " << r.solutions.size() << " distinct blocks, " << s
            << " s, rho = " << r.spectral_radius << "\n";
}

TEST(FormationMonodromyBlocks, BadInputIsRejectedLikeTheDensePath) {
  const std::vector<AutopilotModel> v(3, AutopilotModel{});
  expect_invalid(
      [&] {
        formation_monodromy_blocks(v, 0.1, seq_of({{0}, {1}}, 2), kQ, kR);
      },
      "sequence.vehicle_count()", "2");
  expect_invalid(
      [&] {
        formation_monodromy_blocks(v, 0.0, seq_of({{0}, {1}, {2}}), kQ, kR);
      },
      "tick_s", "0");
  expect_invalid(
      [&] {
        formation_monodromy_blocks(v, 0.1, seq_of({{0}, {1}, {2}}), kQ, MatrixXd::Zero(2, 2));
      },
      "R min eigenvalue", "0");
}

}  // namespace
}  // namespace skein::controller
