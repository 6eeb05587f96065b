#include "sim/disturbance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace skein::sim {
namespace {

TEST(WindModel, StaysWithinItsBoundAndIsNotTrivial) {
  const WindParams params{0.01, 0.5};
  WindModel wind(params, 1.0 / 400.0, 123);
  Eigen::Vector3d max_abs = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
  const int n = 400 * 600;  // 10 simulated minutes
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d f = wind.step();
    ASSERT_TRUE(f.allFinite());
    max_abs = max_abs.cwiseMax(f.cwiseAbs());
    sum += f;
    sum_sq += f.cwiseProduct(f);
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(max_abs(a), params.max_force_N) << a;
    // it does use a good part of the range, and is roughly centred
    EXPECT_GT(max_abs(a), 0.6 * params.max_force_N) << a;
    EXPECT_LT(std::abs(sum(a) / n), 0.2 * params.max_force_N) << a;
    EXPECT_GT(std::sqrt(sum_sq(a) / n), 0.2 * params.max_force_N) << a;
  }
}

TEST(WindModel, CorrelatedOverItsCorrelationTime) {
  // consecutive steps differ by at most blend * 2 * bound
  const WindParams params{1.0, 1.0};
  const double dt = 1.0 / 400.0;
  WindModel wind(params, dt, 5);
  Eigen::Vector3d prev = wind.step();
  for (int k = 0; k < 4000; ++k) {
    const Eigen::Vector3d f = wind.step();
    EXPECT_LE((f - prev).cwiseAbs().maxCoeff(), 2.0 * (1.0 - std::exp(-dt)) + 1e-15);
    prev = f;
  }
}

TEST(WindModel, SameSeedSameForceDifferentSeedDifferent) {
  const WindParams params{0.02, 0.3};
  WindModel a(params, 0.0025, 99), b(params, 0.0025, 99), c(params, 0.0025, 100);
  bool differs = false;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d fa = a.step(), fb = b.step(), fc = c.step();
    ASSERT_EQ(std::memcmp(fa.data(), fb.data(), sizeof(double) * 3), 0) << k;
    differs |= (fa != fc);
  }
  EXPECT_TRUE(differs);
}

TEST(WindModel, ZeroBoundIsExactlyZero) {
  WindModel wind(WindParams{}, 0.0025, 1);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(wind.step(), Eigen::Vector3d::Zero());
}

TEST(WindModel, InvalidParamsAreRejectedByName) {
  try {
    validate(WindParams{-1.0, 1.0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_force_N = -1"), std::string::npos) << e.what();
  }
  try {
    validate(WindParams{1.0, 0.0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("correlation_time_s = 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WindModel(WindParams{std::numeric_limits<double>::quiet_NaN(), 1.0}, 0.0025, 0),
               std::invalid_argument);
}

TEST(Kick, BoundedInChosenAxesOnly) {
  std::mt19937_64 rng(2011);
  const Eigen::Vector3d bound(1.0, 0.5, 0.0);  // Case 3: x, y only
  Eigen::Vector3d max_abs = Eigen::Vector3d::Zero();
  for (int k = 0; k < 100000; ++k) {
    const Eigen::Vector3d w = draw_bounded_kick(rng, bound);
    EXPECT_LT(std::abs(w.x()), 1.0 + 1e-15);
    EXPECT_LE(std::abs(w.y()), 0.5);
    EXPECT_EQ(w.z(), 0.0);
    max_abs = max_abs.cwiseMax(w.cwiseAbs());
  }
  EXPECT_GT(max_abs.x(), 0.999);
  EXPECT_GT(max_abs.y(), 0.4995);
}

TEST(Kick, SeededAndValidated) {
  std::mt19937_64 a(3), b(3);
  for (int k = 0; k < 100; ++k) {
    EXPECT_EQ(draw_bounded_kick(a, Eigen::Vector3d::Ones()),
              draw_bounded_kick(b, Eigen::Vector3d::Ones()));
  }
  try {
    draw_bounded_kick(a, Eigen::Vector3d(1.0, -0.5, 0.0));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bound_m(1) = -0.5"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace skein::sim
