// docs/robust_design.md §8.8: the travel of a plan's nominal point after a grid instant, by the
// plan's own step model and rows, and the radius of its region around the measured position.
#include "controller/plan_reach.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skein::controller {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double dot3(const std::array<double, 3>& c, double x0, double x1, double x2) {
  return c[0] * x0 + c[1] * x1 + c[2] * x2;
}

}  // namespace

PlanReach plan_reach(const AutopilotModel& model, const std::vector<LinearModel>& steps,
                     const StageConstraints& rows, const TighteningResult& tightening, double box_m,
                     const VehicleLimits& limits, int horizon) {
  PlanReach r;
  r.steps = horizon;
  r.v_max_mps = limits.v_max_mps;
  r.a_max_mps2 = limits.a_max_mps2;
  r.box_m = std::max(box_m, 0.0);
  const Eigen::Index d = model.dims;
  const int blocks = model.state_blocks();
  // the acceleration row (6) of axis 0, sign +: after the 2d velocity rows
  if (rows.acceleration_rows == 0 || !std::isfinite(limits.a_max_mps2) || steps.empty() ||
      horizon < 1)
    return r;
  const int row = rows.velocity_rows;
  double g[3] = {rows.Gx(row, 0), rows.Gx(row, d), blocks == 3 ? rows.Gx(row, 2 * d) : 0.0};
  // translation invariance of the row: it acts on p − r only
  if (!(std::abs(g[0]) > 1e-12) || std::abs(rows.Gu(row, 0) + g[0]) > 1e-9 * std::abs(g[0]))
    return r;
  // (α, v, a) ↦ x̃ = (p − r, v, a)
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(blocks, blocks);
  M(0, 0) = 1.0 / g[0];
  for (int b = 1; b < blocks; ++b) M(0, b) = -g[b] / g[0];
  for (const LinearModel& lm : steps) {
    Eigen::MatrixXd A1(blocks, blocks);
    Eigen::VectorXd B1(blocks);
    for (int i = 0; i < blocks; ++i) {
      B1(i) = lm.B(i * d, 0);
      for (int j = 0; j < blocks; ++j) A1(i, j) = lm.A(i * d, j * d);
    }
    // at rest at r the loop holds r: A e_p + B = e_p (else the chord depends on r itself)
    Eigen::VectorXd rest = A1.col(0) + B1;
    rest(0) -= 1.0;
    if (rest.cwiseAbs().maxCoeff() > 1e-9) return r;
    Eigen::MatrixXd step = A1;
    step(0, 0) -= 1.0;
    const Eigen::RowVectorXd chord = step.row(0) * M;
    const Eigen::RowVectorXd next_v = A1.row(1) * M;
    const Eigen::RowVectorXd next_a =
        blocks == 3 ? Eigen::RowVectorXd(A1.row(2) * M) : Eigen::RowVectorXd::Zero(blocks);
    for (int b = 0; b < blocks; ++b) {
      const size_t k = static_cast<size_t>(b);
      r.chord[k] = std::max(r.chord[k], std::abs(chord(b)));
      r.dv[k] = std::max(r.dv[k], std::abs(next_v(b)));
      r.da[k] = std::max(r.da[k], std::abs(next_a(b)));
    }
  }
  // R_N's supports (the error sets grow with the step: 0 ∈ W), largest over the axes
  const int N = std::min(horizon, static_cast<int>(tightening.error_maps.size()) - 1);
  if (N >= 0 && tightening.state_size == model.state_size()) {
    for (Eigen::Index a = 0; a < d; ++a) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(model.state_size());
      for (int b = 0; b < blocks; ++b) {
        e.setZero();
        e(b * d + a) = 1.0;
        const double s = support_margin(tightening, e, N);
        double& out = b == 0 ? r.error_p_m : b == 1 ? r.error_v_mps : r.error_a_mps2;
        out = std::max(out, s);
      }
    }
    for (int t = 0; t <= N && t < static_cast<int>(tightening.position_margin_inf_m.size()); ++t)
      r.margin_m = std::max(r.margin_m, tightening.position_margin_inf_m[static_cast<size_t>(t)]);
  }
  r.valid = true;
  return r;
}

PlanReach widest(const PlanReach& a, const PlanReach& b) {
  if (a.steps == 0 && !a.valid) return b;
  if (b.steps == 0 && !b.valid) return a;
  PlanReach r;
  r.valid = a.valid && b.valid;
  r.steps = std::max(a.steps, b.steps);
  r.v_max_mps = std::max(a.v_max_mps, b.v_max_mps);
  r.a_max_mps2 = std::max(a.a_max_mps2, b.a_max_mps2);
  for (size_t k = 0; k < 3; ++k) {
    r.chord[k] = std::max(a.chord[k], b.chord[k]);
    r.dv[k] = std::max(a.dv[k], b.dv[k]);
    r.da[k] = std::max(a.da[k], b.da[k]);
  }
  r.error_p_m = std::max(a.error_p_m, b.error_p_m);
  r.error_v_mps = std::max(a.error_v_mps, b.error_v_mps);
  r.error_a_mps2 = std::max(a.error_a_mps2, b.error_a_mps2);
  r.margin_m = std::max(a.margin_m, b.margin_m);
  r.box_m = std::max(a.box_m, b.box_m);
  return r;
}

double travel_bound(const PlanReach& r, double v0_mps, double a0_mps2) {
  if (!r.valid || !std::isfinite(v0_mps) || !std::isfinite(a0_mps2)) return kInf;
  double V = std::max(v0_mps, 0.0), A = std::max(a0_mps2, 0.0), D = 0.0;
  const double al = r.a_max_mps2;
  for (int k = 0; k < r.steps; ++k) {
    D += dot3(r.chord, al, V, A);
    // the velocity row holds at every grid instant inside the horizon
    const double V1 = std::min(r.v_max_mps, dot3(r.dv, al, V, A));
    A = dot3(r.da, al, V, A);
    V = V1;
  }
  return D;
}

double reach_radius(const PlanReach& r, double v_mps, double a_mps2, bool from_measurement) {
  if (!r.valid || std::isnan(v_mps) || std::isnan(a_mps2)) return kInf;
  double V0 = 0.0, A0 = 0.0;
  if (v_mps < 0.0) {
    V0 = r.v_max_mps + r.error_v_mps;  // the speed bound alone (§8.8, for comparison)
    A0 = r.a_max_mps2 + r.error_a_mps2;
  } else if (from_measurement) {
    V0 = v_mps;
    A0 = a_mps2;
  } else {
    // the committed plan's nominal at a later grid instant obeys the velocity row too
    V0 = std::max(v_mps, std::min(r.v_max_mps, v_mps + r.error_v_mps));
    A0 = a_mps2 + r.error_a_mps2;
  }
  return (from_measurement ? 0.0 : r.error_p_m) + travel_bound(r, V0, A0) +
         std::max(r.margin_m, 2.0 * r.box_m);
}

}  // namespace skein::controller
