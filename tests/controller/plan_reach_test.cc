// The relevance bound of the commit protocol (docs/robust_design.md §8.8, controller/plan_reach.h):
// how far a plan's nominal point can get after a grid instant, against plans flown by the step
// models themselves (the hold law, the lag state, the tube), and the error supports against an
// enumeration of W's vertices.
#include "controller/plan_reach.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "controller/terminal_ingredients.h"

namespace skein::controller {
namespace {

struct Kind {
  std::string name;
  AutopilotModel model;
};

std::vector<Kind> kinds() {
  std::vector<Kind> k;
  AutopilotModel hold;  // the paper's model, case 2's vehicles
  k.push_back({"hold law [p; v]", hold});
  AutopilotModel lag = hold;
  lag.lag_s = 0.045;
  k.push_back({"lag state [p; v; a]", lag});
  AutopilotModel tube = lag;
  tube.feedback_p = -0.8;
  tube.feedback_v = -0.3;
  tube.feedback_tick_s = 0.1;
  k.push_back({"lag state + tube", tube});
  return k;
}

VehicleLimits limits() {
  VehicleLimits l;
  l.v_max_mps = 5.0;
  l.a_max_mps2 = 6.0;
  return l;
}

// case 2's timing: 5-tick steps of 0.1 s, N = 3, kicks of 0.03 m
VehicleTerminalIngredients ingredients(const AutopilotModel& model) {
  VehicleTerminalProblem p;
  p.model = model;
  p.limits = limits();
  p.prediction_steps_s = {0.5};
  p.target_m = Eigen::VectorXd::Zero(2);
  p.disturbance = position_disturbance(2, 0.03, model.state_blocks());
  p.horizon = 3;
  p.tightening_feedback = TighteningFeedback::hold;
  return build_vehicle_terminal(p);
}

// The farthest |p_k − p_0| (axis 0) of admissible nominal plans from a grid state with |v| = v0,
// |a| = a0: at each grid instant the acceleration rows hold (both signs), at each later one the
// velocity rows. `greedy`: each step's α the largest that keeps the next velocity row; else α
// random in [−a_max, a_max] (re-drawn while the next velocity row fails).
double farthest(const AutopilotModel& model, const VehicleTerminalIngredients& ing, double v0,
                double a0, bool greedy, std::mt19937_64& rng, int runs) {
  const Eigen::Index d = model.dims;
  const int n = model.state_size();
  const LinearModel& L = ing.models.front();
  const StageConstraints& sc = ing.constraints;
  const VehicleLimits lim = limits();
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double best = 0.0;
  for (int run = 0; run < runs; ++run) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    x(d) = greedy ? v0 : v0 * U(rng);
    if (model.has_lag()) x(2 * d) = greedy ? a0 : a0 * U(rng);
    const double p0 = x(0);
    for (int k = 0; k < 3; ++k) {
      // the input that gives the commanded acceleration α on axis 0 (row velocity_rows: +α ≤ a_max)
      const int row = sc.velocity_rows;
      auto input_for = [&](double alpha) {
        // the row involves axis 0 only; the other axes hold their positions
        Eigen::VectorXd u = x.head(d);
        u(0) = (alpha - sc.Gx.row(row).dot(x)) / sc.Gu(row, 0);
        return u;
      };
      auto admissible = [&](const Eigen::VectorXd& u, Eigen::VectorXd* next) {
        for (int r = 0; r < sc.h.size(); ++r) {
          const bool acc = r >= sc.velocity_rows && r < sc.velocity_rows + sc.acceleration_rows;
          if (acc && sc.Gx.row(r).dot(x) + sc.Gu.row(r).dot(u) > sc.h(r) + 1e-9) return false;
        }
        *next = L.A * x + L.B * u;
        return std::abs((*next)(d)) <= lim.v_max_mps + 1e-9;
      };
      Eigen::VectorXd next;
      bool ok = false;
      if (greedy) {
        for (int s = 0; s <= 2000 && !ok; ++s)
          ok = admissible(input_for(lim.a_max_mps2 * (1.0 - s / 1000.0)), &next);
      } else {
        for (int tries = 0; tries < 200 && !ok; ++tries)
          ok = admissible(input_for(lim.a_max_mps2 * U(rng)), &next);
      }
      if (!ok) break;  // no admissible continuation from here (the plan could not exist)
      x = next;
      best = std::max(best, std::abs(x(0) - p0));
    }
  }
  return best;
}

TEST(PlanReach, TravelBoundHoldsForEveryAdmissiblePlanAndIsNearlyAttained) {
  std::mt19937_64 rng(11);
  for (const Kind& k : kinds()) {
    const VehicleTerminalIngredients ing = ingredients(k.model);
    const PlanReach r =
        plan_reach(k.model, ing.models, ing.constraints, ing.tightening, 0.4, limits(), 3);
    ASSERT_TRUE(r.valid) << k.name;
    int control_exceeded_no_alpha = 0, control_exceeded_no_v0 = 0;
    for (double v0 : {0.0, 0.3, 1.0, 3.0, 5.0}) {
      const double a0 = k.model.has_lag() ? 2.0 : 0.0;
      const double D = travel_bound(r, v0, a0);
      const double random_far = farthest(k.model, ing, v0, a0, false, rng, 3000);
      const double greedy_far = farthest(k.model, ing, v0, a0, true, rng, 1);
      std::printf(
          "[reach] %s: V0 %.1f m/s: D %.3f m, farthest admissible plan %.3f m (greedy) "
          "%.3f m (random); the speed bound v T_N %.3f m\n",
          k.name.c_str(), v0, D, greedy_far, random_far, (5.0 + 6.0 * 0.25) * 1.5);
      EXPECT_LE(random_far, D + 1e-9) << k.name << " V0 " << v0;
      EXPECT_LE(greedy_far, D + 1e-9) << k.name << " V0 " << v0;
      // nearly attained: the bound is not loose by more than a fifth
      EXPECT_GE(greedy_far, 0.8 * D) << k.name << " V0 " << v0;
      // negative controls: without the acceleration's term, or starting from rest whatever the
      // velocity, plans that exist get farther than the "bound"
      PlanReach no_alpha = r;
      no_alpha.chord[0] = 0.0;
      if (greedy_far > travel_bound(no_alpha, v0, a0) + 1e-6) ++control_exceeded_no_alpha;
      if (v0 > 0.0 && greedy_far > travel_bound(r, 0.0, 0.0) + 1e-6) ++control_exceeded_no_v0;
    }
    EXPECT_EQ(control_exceeded_no_alpha, 5) << k.name;
    EXPECT_EQ(control_exceeded_no_v0, 4) << k.name;
  }
}

// e_p, e_v (and e_a) are the supports of R_N: the largest error after N steps over every sequence
// of W's vertices (a box's support is attained at a vertex), enumerated here through the step
// model itself.
TEST(PlanReach, ErrorSupportsAreTheLargestErrorOverWsVertices) {
  for (const Kind& k : kinds()) {
    const VehicleTerminalIngredients ing = ingredients(k.model);
    const PlanReach r =
        plan_reach(k.model, ing.models, ing.constraints, ing.tightening, 0.4, limits(), 3);
    const BoxDisturbance& W = ing.disturbance;
    const int q = static_cast<int>(W.w_bar.size()), n = k.model.state_size();
    const Eigen::Index d = k.model.dims;
    const Eigen::MatrixXd& A = ing.models.front().A;
    double ep = 0.0, ev = 0.0, ea = 0.0;
    const long sequences = 1L << (3 * q);
    for (long code = 0; code < sequences; ++code) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
      for (int s = 0; s < 3; ++s) {
        Eigen::VectorXd w(q);
        for (int l = 0; l < q; ++l) w(l) = ((code >> (s * q + l)) & 1) ? W.w_bar(l) : -W.w_bar(l);
        e = A * e + W.D * w;
      }
      ep = std::max(ep, std::abs(e(0)));
      ev = std::max(ev, std::abs(e(d)));
      if (k.model.has_lag()) ea = std::max(ea, std::abs(e(2 * d)));
    }
    EXPECT_NEAR(r.error_p_m, ep, 1e-12) << k.name;
    EXPECT_NEAR(r.error_v_mps, ev, 1e-12) << k.name;
    EXPECT_NEAR(r.error_a_mps2, ea, 1e-12) << k.name;
    EXPECT_GT(ev, 0.0) << k.name;
    std::printf("[reach] %s: e_p %.4f m, e_v %.4f m/s, e_a %.4f m/s², m_N %.4f m\n", k.name.c_str(),
                r.error_p_m, r.error_v_mps, r.error_a_mps2, r.margin_m);
  }
}

TEST(PlanReach, RadiusCountsTheErrorTheTravelAndTheBoxAndRefusesWhatItCannotBound) {
  const Kind k = kinds().front();
  const VehicleTerminalIngredients ing = ingredients(k.model);
  const PlanReach r =
      plan_reach(k.model, ing.models, ing.constraints, ing.tightening, 0.4, limits(), 3);
  const double v = 0.5;
  EXPECT_DOUBLE_EQ(reach_radius(r, v, 0.0, true), travel_bound(r, v, 0.0) + 0.8);
  EXPECT_DOUBLE_EQ(reach_radius(r, v, 0.0, false),
                   r.error_p_m + travel_bound(r, std::min(5.0, v + r.error_v_mps), 0.0) + 0.8);
  // the speed bound alone (v unknown) is the largest
  EXPECT_GT(reach_radius(r, -1.0, 0.0, false), reach_radius(r, 4.9, 0.0, false));
  EXPECT_TRUE(std::isinf(reach_radius(r, std::nan(""), 0.0, false)));
  // no acceleration rows: nothing bounds a step's travel
  VehicleLimits free = limits();
  free.a_max_mps2 = std::numeric_limits<double>::infinity();
  const StageConstraints rows = stage_constraints(k.model, free, 0.5);
  const PlanReach none = plan_reach(k.model, ing.models, rows, ing.tightening, 0.4, free, 3);
  EXPECT_FALSE(none.valid);
  EXPECT_TRUE(std::isinf(reach_radius(none, 0.0, 0.0, true)));
  // widest: an invalid one makes the result invalid; an empty one is the identity
  EXPECT_FALSE(widest(r, none).valid);
  EXPECT_TRUE(widest(PlanReach{}, r).valid);
  EXPECT_DOUBLE_EQ(travel_bound(widest(PlanReach{}, r), 1.0, 0.0), travel_bound(r, 1.0, 0.0));
}

}  // namespace
}  // namespace skein::controller
