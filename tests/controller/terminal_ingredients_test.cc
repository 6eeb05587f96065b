// build_vehicle_terminal: the pieces agree with the individual functions.
#include "controller/terminal_ingredients.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/controller/controller_math_support.h"

namespace skein::controller {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

VehicleTerminalProblem case3_like() {
  VehicleTerminalProblem p;
  p.model = AutopilotModel{4, 3, 2};
  p.limits.a_max_mps2 = INFINITY;
  p.limits.workspace_lo_m = VectorXd::Constant(2, -10.0);
  p.limits.workspace_hi_m = VectorXd::Constant(2, 60.0);
  p.target_m = VectorXd::Constant(2, 20.0);
  p.disturbance = position_disturbance(2, 1.0);
  p.horizon = 3;
  return p;
}

TEST(TerminalIngredients, PiecesAgreeWithTheIndividualFunctions) {
  const VehicleTerminalProblem p = case3_like();
  const VehicleTerminalIngredients out = build_vehicle_terminal(p);
  ASSERT_EQ(out.models.size(), 1u);
  // default weights: Q = diag(I, 0), R = 0.1 I -> the mission.md reference margins
  EXPECT_NEAR(out.tightening.position_margin_inf_m[3], 1.92, 0.005);
  EXPECT_TRUE(out.terminal_set.converged);
  EXPECT_TRUE(contains(out.terminal_set.set, out.cost.x_e));
  EXPECT_NEAR(evaluate_terminal_cost(out.cost, out.cost.x_e), 0.0, 1e-12);
  const TighteningResult tr =
      tighten(out.models[0], out.cost.K[0], p.disturbance, out.constraints, 3);
  for (int t = 0; t <= 3; ++t)
    EXPECT_LT((tr.margins[t] - out.tightening.margins[t]).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(out.uncertainty.schur_nominal);
}

TEST(TerminalIngredients, AccelerationLimitMakesCase3RobustSetEmpty) {
  // docs/controller_math.md section 6: with a_max = 10 m/s^2 the LQ correction of a 1 m kick
  // already needs 9.6 m/s^2, so the robust terminal set is empty; at w_bar = 0.5 m it is not
  VehicleTerminalProblem p = case3_like();
  p.limits.a_max_mps2 = 10.0;
  EXPECT_EQ(build_vehicle_terminal(p).terminal_set.status, InvariantSetStatus::empty);
  p.disturbance = position_disturbance(2, 0.5);
  EXPECT_EQ(build_vehicle_terminal(p).terminal_set.status, InvariantSetStatus::converged);
}

TEST(TerminalIngredients, ModelUncertaintyIsFoldedAndChecked) {
  VehicleTerminalProblem p = case3_like();
  p.disturbance = position_disturbance(2, 0.2);
  p.model_uncertainty = 0.01;
  const VehicleTerminalIngredients out = build_vehicle_terminal(p);
  EXPECT_EQ(out.disturbance.D.cols(), 2 + 4);
  EXPECT_EQ(out.uncertainty.vertices_checked, 256);
  EXPECT_TRUE(out.uncertainty.schur_all_vertices);
  EXPECT_GT(out.tightening.position_margin_inf_m[1], 0.2);  // the folded term adds to w_bar
}

TEST(TerminalIngredients, BadInputIsRejected) {
  VehicleTerminalProblem p = case3_like();
  p.target_m = VectorXd::Zero(3);
  testing::expect_invalid([&] { build_vehicle_terminal(p); }, "target_m.size()", "3");
  p = case3_like();
  p.horizon = 0;
  testing::expect_invalid([&] { build_vehicle_terminal(p); }, "horizon N", "0");
  p = case3_like();
  p.prediction_steps_s = {0.3, -0.1};
  testing::expect_invalid([&] { build_vehicle_terminal(p); }, "steps_s[1]", "-0.1");
}

}  // namespace
}  // namespace skein::controller
