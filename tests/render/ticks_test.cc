// Axis ticks (render/ticks.h), the one copy behind the video grid and the figure axes: 1-2-5
// steps checked against a brute-force reference, ticks that cover (or stay inside) the range at
// exact multiples of the step, labels that read back as their values.
#include "render/ticks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace skein::render::detail {
namespace {

// Independent reference: every 1-2-5 step from 1e-6 to 1e6, the smallest with span/step <= n.
double reference_step(double span, double n) {
  std::vector<double> steps;
  for (int e = -6; e <= 6; ++e) {
    for (double m : {1.0, 2.0, 5.0}) steps.push_back(m * std::pow(10.0, e));
  }
  std::sort(steps.begin(), steps.end());
  for (double s : steps) {
    if (span / s <= n * (1.0 + 1e-9)) return s;
  }
  return steps.back();
}

// The label with a real minus sign read back as a number.
double parse_label(std::string s) {
  const std::string minus = "\u2212";
  if (s.rfind(minus, 0) == 0) s.replace(0, minus.size(), "-");
  return std::stod(s);
}

bool is_125(double step) {
  const double p = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  const double m = step / p;
  return std::abs(m - 1.0) < 1e-9 || std::abs(m - 2.0) < 1e-9 || std::abs(m - 5.0) < 1e-9;
}

TEST(Ticks, NiceStepIsTheSmallest125StepThatFits) {
  // by hand: 0.3 m over at most 11 ticks -> 0.05 (0.02 would give 15); 7 m / 7 -> 1 exactly;
  // 63 m / 11 -> 10 (5 would give 12.6); 7 m / 14 -> 0.5
  EXPECT_DOUBLE_EQ(nice_tick_step(0.3, 11.0), 0.05);
  EXPECT_DOUBLE_EQ(nice_tick_step(7.0, 7.0), 1.0);
  EXPECT_DOUBLE_EQ(nice_tick_step(63.0, 11.0), 10.0);
  EXPECT_DOUBLE_EQ(nice_tick_step(7.0, 14.0), 0.5);
  EXPECT_DOUBLE_EQ(nice_tick_step(0.6, 3.0), 0.2);  // 0.6 / 3 rounds to just below 0.2
  EXPECT_DOUBLE_EQ(nice_tick_step(1.4, 7.0), 0.2);
  // and against the brute-force reference over many spans and tick counts (seeded, local RNG)
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> log_span(-2.5, 3.5), count(3.0, 20.0);
  for (int i = 0; i < 2000; ++i) {
    const double span = std::pow(10.0, log_span(rng)), n = count(rng);
    const double got = nice_tick_step(span, n);
    EXPECT_DOUBLE_EQ(got, reference_step(span, n)) << "span " << span << " n " << n;
    EXPECT_TRUE(is_125(got)) << got;
    EXPECT_LE(span / got, n * (1.0 + 1e-9));
  }
  EXPECT_EQ(nice_tick_step(0.0, 10.0), 1.0);
  EXPECT_EQ(nice_tick_step(-3.0, 10.0), 1.0);
  EXPECT_EQ(nice_tick_step(NAN, 10.0), 1.0);
  EXPECT_EQ(nice_tick_step(5.0, 0.0), 1.0);
}

TEST(Ticks, FinerStepGoesDownOne125Notch) {
  EXPECT_DOUBLE_EQ(finer_tick_step(5.0), 2.0);
  EXPECT_DOUBLE_EQ(finer_tick_step(2.0), 1.0);
  EXPECT_DOUBLE_EQ(finer_tick_step(1.0), 0.5);
  EXPECT_DOUBLE_EQ(finer_tick_step(0.1), 0.05);
  EXPECT_DOUBLE_EQ(finer_tick_step(50.0), 20.0);
}

TEST(Ticks, InsideTicksAreEveryMultipleWithinTheRange) {
  struct Case {
    double lo, hi, n;
  };
  // spans 0.3 m, 7 m, 63 m, negative ranges, ranges across zero, limits on a multiple
  for (const Case c :
       {Case{0.0, 0.3, 11}, Case{1.1, 1.4, 11}, Case{-3.5, 3.5, 7}, Case{0, 63, 11},
        Case{-63, -7, 10}, Case{-0.3, 0.0, 6}, Case{-1234.5, -1000.25, 8}, Case{12.0, 19.0, 14}}) {
    const double step = nice_tick_step(c.hi - c.lo, c.n);
    const AxisTicks t = axis_ticks(c.lo, c.hi, step);
    ASSERT_GE(t.values.size(), 2u) << c.lo << ".." << c.hi;
    ASSERT_EQ(t.values.size(), t.labels.size());
    EXPECT_EQ(t.step, step);
    // within the range, and no multiple of the step left out at either end
    EXPECT_GE(t.values.front(), c.lo - 1e-9 * step);
    EXPECT_LT(t.values.front() - step, c.lo - 1e-9 * step);
    EXPECT_LE(t.values.back(), c.hi + 1e-9 * step);
    EXPECT_GT(t.values.back() + step, c.hi + 1e-9 * step);
    EXPECT_LE(static_cast<double>(t.values.size()), c.n + 1.0);
    std::set<std::string> distinct;
    for (size_t i = 0; i < t.values.size(); ++i) {
      // exact multiples of the step (k * step, no accumulated sum)
      const double k = t.values[i] / step;
      EXPECT_NEAR(k, std::round(k), 1e-9) << t.values[i];
      if (i > 0) {
        EXPECT_NEAR(t.values[i] - t.values[i - 1], step,
                    1e-9 * std::max(1.0, std::abs(t.values[i])));
      }
      EXPECT_NEAR(parse_label(t.labels[i]), t.values[i],
                  1e-9 * std::max(1.0, std::abs(t.values[i])))
          << t.labels[i];
      distinct.insert(t.labels[i]);
    }
    EXPECT_EQ(distinct.size(), t.values.size()) << "labels repeat at step " << step;
  }
  // 3 * 0.1 is 0.30000000000000004 > 0.3: the tick at the limit is still there
  const AxisTicks t = axis_ticks(0.0, 0.3, 0.1);
  ASSERT_EQ(t.values.size(), 4u);
  EXPECT_EQ(t.labels.back(), "0.3");
  // lo > hi is the same range
  EXPECT_EQ(axis_ticks(7.0, -7.0, 2.0).values, axis_ticks(-7.0, 7.0, 2.0).values);
}

TEST(Ticks, CoveringTicksEncloseTheRange) {
  for (const auto& [lo, hi] : {std::pair{0.07, 0.37}, std::pair{-6.8, 0.2}, std::pair{-70.0, -7.0},
                               std::pair{3.0, 66.0}}) {
    const double step = nice_tick_step(hi - lo, 10.0);
    const AxisTicks t = axis_ticks(lo, hi, step, TickRange::covering);
    ASSERT_GE(t.values.size(), 2u);
    EXPECT_LE(t.values.front(), lo);
    EXPECT_GT(t.values.front(), lo - step);
    EXPECT_GE(t.values.back(), hi);
    EXPECT_LT(t.values.back(), hi + step);
  }
  // a limit on a multiple is not pushed one step further out
  const AxisTicks t = axis_ticks(-10.0, 10.0, 5.0, TickRange::covering);
  EXPECT_EQ(t.values, (std::vector<double>{-10, -5, 0, 5, 10}));
}

TEST(Ticks, LabelsUseTheDecimalsTheStepNeedsAndARealMinus) {
  EXPECT_EQ(tick_label(-10.0, 5.0), "\u221210");
  EXPECT_EQ(tick_label(25.0, 5.0), "25");
  EXPECT_EQ(tick_label(0.25, 0.05), "0.25");
  EXPECT_EQ(tick_label(-0.3, 0.05), "\u22120.30");
  EXPECT_EQ(tick_label(1.5, 0.5), "1.5");
  EXPECT_EQ(tick_label(0.75, 0.25), "0.75");  // a forced 0.25 m grid keeps two decimals
  EXPECT_EQ(tick_label(0.002, 0.001), "0.002");
  // zero never gets a sign, also when it arrives as -0 or a rounding residue
  EXPECT_EQ(tick_label(-0.0, 1.0), "0");
  EXPECT_EQ(tick_label(-1e-13, 0.1), "0.0");
  EXPECT_EQ(axis_ticks(-1.0, 1.0, 1.0).labels, (std::vector<std::string>{"\u22121", "0", "1"}));
}

TEST(Ticks, UnusableInputGivesNoTicks) {
  EXPECT_TRUE(axis_ticks(0, 10, 0.0).values.empty());
  EXPECT_TRUE(axis_ticks(0, 10, -1.0).values.empty());
  EXPECT_TRUE(axis_ticks(0, NAN, 1.0).values.empty());
  EXPECT_TRUE(axis_ticks(0, 10, INFINITY).values.empty());
  // a tiny forced spacing on a large extent is refused, not millions of gridlines
  EXPECT_TRUE(axis_ticks(0, 1e6, 1e-3).values.empty());
}

}  // namespace
}  // namespace skein::render::detail
