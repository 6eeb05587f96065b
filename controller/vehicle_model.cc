#include "controller/vehicle_model.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "controller/errors.h"

namespace skein::controller {
namespace {

void validate(const AutopilotModel& m) {
  if (!(m.kp_per_s2 > 0.0) || !std::isfinite(m.kp_per_s2))
    throw_invalid("AutopilotModel.kp_per_s2", m.kp_per_s2, "must be finite and > 0");
  if (!(m.kd_per_s >= 0.0) || !std::isfinite(m.kd_per_s))
    throw_invalid("AutopilotModel.kd_per_s", m.kd_per_s, "must be finite and >= 0");
  if (!(m.lag_s >= 0.0) || !std::isfinite(m.lag_s))
    throw_invalid("AutopilotModel.lag_s", m.lag_s, "must be finite and >= 0");
  if (m.dims < 1 || m.dims > 3) throw_invalid("AutopilotModel.dims", m.dims, "must be 1, 2 or 3");
  for (auto [name, k] : {std::pair<const char*, double>{"AutopilotModel.feedback_p", m.feedback_p},
                         {"AutopilotModel.feedback_v", m.feedback_v},
                         {"AutopilotModel.feedback_a", m.feedback_a}})
    if (!std::isfinite(k)) throw_invalid(name, k, "must be finite");
  if (m.feedback_a != 0.0 && !m.has_lag())
    throw_invalid(
        "AutopilotModel.feedback_a", m.feedback_a,
        "needs the lag state (lag_s > 0): without it there is no acceleration to feed back");
  if (m.has_feedback() && (!(m.feedback_tick_s > 0.0) || !std::isfinite(m.feedback_tick_s)))
    throw_invalid("AutopilotModel.feedback_tick_s", m.feedback_tick_s,
                  "must be > 0 with a feedback (the tick at which the setpoint is corrected)");
  if (m.has_feedback() && m.feedback_p == 1.0)
    throw_invalid("AutopilotModel.feedback_p", m.feedback_p,
                  "must not be 1: the reference would no longer move the vehicle");
}

// the open-loop ZOH of the continuous model over step_s
LinearModel open_loop(const AutopilotModel& model, double step_s) {
  const ContinuousModel c = continuous_model(model);
  const int n = static_cast<int>(c.Ac.rows());
  const int m = static_cast<int>(c.Bc.cols());
  // exact ZOH: the input is a constant extra state, so one exponential gives both A and B
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = c.Ac * step_s;
  M.topRightCorner(n, m) = c.Bc * step_s;
  const Eigen::MatrixXd E = M.exp();
  LinearModel out;
  out.A = E.topLeftCorner(n, n);
  out.B = E.topRightCorner(n, m);
  out.step_s = step_s;
  return out;
}

// step_s as a whole number of feedback ticks (the tube's steps are made of ticks)
long feedback_ticks(const AutopilotModel& model, double step_s) {
  const double g_real = step_s / model.feedback_tick_s;
  const long g = std::lround(g_real);
  if (std::abs(g_real - static_cast<double>(g)) > 1e-9 * std::max(1.0, g_real))
    throw_invalid("step_s", step_s,
                  "must be a whole number of feedback ticks (" +
                      std::to_string(model.feedback_tick_s) + " s) with the tube's feedback");
  return g;
}

// K (d × n): u − r = K (x − rest(r)) on every axis
Eigen::MatrixXd feedback_matrix(const AutopilotModel& m) {
  const int d = m.dims;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(d, m.state_size());
  for (int a = 0; a < d; ++a) {
    K(a, a) = m.feedback_p;
    K(a, d + a) = m.feedback_v;
    if (m.has_lag()) K(a, 2 * d + a) = m.feedback_a;
  }
  return K;
}

}  // namespace

Eigen::VectorXd setpoint_of(const AutopilotModel& model, const Eigen::VectorXd& r,
                            const Eigen::VectorXd& x) {
  if (!model.has_feedback()) return r;
  return r + feedback_matrix(model) * (x - rest_state(model, r));
}

TickLoop tick_loop(const AutopilotModel& model) {
  validate(model);
  if (!(model.feedback_tick_s > 0.0))
    throw_invalid("AutopilotModel.feedback_tick_s", model.feedback_tick_s, "must be > 0");
  const LinearModel t = open_loop(model, model.feedback_tick_s);
  const Eigen::MatrixXd K = feedback_matrix(model);
  TickLoop l;
  l.Phi = t.A + t.B * K;
  // u = K x + (I − K_p) r: K_p = K's position block = feedback_p I
  l.Gamma = t.B * (1.0 - model.feedback_p);
  return l;
}

Eigen::VectorXd rest_state(const AutopilotModel& model, const Eigen::VectorXd& p) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(model.state_size());
  x.head(model.dims) = p;
  return x;
}

Eigen::VectorXd make_state(const AutopilotModel& model, const Eigen::VectorXd& p,
                           const Eigen::VectorXd& v, const Eigen::VectorXd& a) {
  const int d = model.dims;
  Eigen::VectorXd x(model.state_size());
  x.head(d) = p.head(d);
  x.segment(d, d) = v.head(d);
  if (model.has_lag()) x.tail(d) = a.head(d);
  return x;
}

Eigen::RowVectorXd position_row(const AutopilotModel& model, int axis) {
  Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(model.state_size());
  r(axis) = 1.0;
  return r;
}

Eigen::RowVectorXd velocity_row(const AutopilotModel& model, int axis) {
  Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(model.state_size());
  r(model.dims + axis) = 1.0;
  return r;
}

ContinuousModel continuous_model(const AutopilotModel& model) {
  validate(model);
  const int d = model.dims, n = model.state_size();
  ContinuousModel c;
  c.Ac = Eigen::MatrixXd::Zero(n, n);
  c.Bc = Eigen::MatrixXd::Zero(n, d);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(d, d);
  c.Ac.block(0, d, d, d) = I;  // p' = v
  // the commanded acceleration kp (u - p) - kd v is v' itself, or with a lag the input of
  // a' = (kp (u - p) - kd v - a) / lag_s
  const double g = model.has_lag() ? 1.0 / model.lag_s : 1.0;
  const int acc = model.has_lag() ? 2 * d : d;  // the block the commanded acceleration drives
  c.Ac.block(acc, 0, d, d) = -g * model.kp_per_s2 * I;
  c.Ac.block(acc, d, d, d) = -g * model.kd_per_s * I;
  if (model.has_lag()) {
    const Eigen::Index a0 = static_cast<Eigen::Index>(2) * d;  // the a block
    c.Ac.block(d, a0, d, d) = I;                               // v' = a
    c.Ac.block(a0, a0, d, d) = -g * I;                         // a' = (... - a) / lag_s
  }
  c.Bc.block(acc, 0, d, d) = g * model.kp_per_s2 * I;
  return c;
}

LinearModel discretize(const AutopilotModel& model, double step_s) {
  if (!(step_s >= 0.0) || !std::isfinite(step_s))
    throw_invalid("step_s", step_s, "must be finite and >= 0");
  if (!model.has_feedback()) return open_loop(model, step_s);
  validate(model);
  const long g = feedback_ticks(model, step_s);
  const TickLoop l = tick_loop(model);
  const int n = model.state_size();
  LinearModel out;
  out.A = Eigen::MatrixXd::Identity(n, n);
  out.B = Eigen::MatrixXd::Zero(n, model.dims);
  for (long i = 0; i < g; ++i) {  // x_{i+1} = Φ x_i + Γ r
    out.B = l.Phi * out.B + l.Gamma;
    out.A = l.Phi * out.A;
  }
  out.step_s = step_s;
  return out;
}

std::vector<LinearModel> discretize_steps(const AutopilotModel& model,
                                          const std::vector<double>& steps_s) {
  if (steps_s.empty()) throw_invalid("steps_s.size()", 0, "need at least one step");
  std::vector<LinearModel> out;
  out.reserve(steps_s.size());
  for (size_t i = 0; i < steps_s.size(); ++i) {
    if (!(steps_s[i] > 0.0) || !std::isfinite(steps_s[i]))
      throw_invalid("steps_s[" + std::to_string(i) + "]", steps_s[i], "must be finite and > 0");
    out.push_back(discretize(model, steps_s[i]));
  }
  return out;
}

Condensed condense(const std::vector<LinearModel>& steps) {
  const int N = static_cast<int>(steps.size());
  if (N < 1) throw_invalid("horizon N", N, "must be >= 1");
  const int n = static_cast<int>(steps[0].A.rows());
  const int m = static_cast<int>(steps[0].B.cols());
  for (int t = 0; t < N; ++t) {
    const LinearModel& s = steps[t];
    if (!(s.step_s > 0.0) || !std::isfinite(s.step_s))
      throw_invalid("steps[" + std::to_string(t) + "].step_s", s.step_s, "must be finite and > 0");
    if (s.A.rows() != n || s.A.cols() != n || s.B.rows() != n || s.B.cols() != m)
      throw_invalid("steps[" + std::to_string(t) + "].A/B rows", static_cast<double>(s.A.rows()),
                    "dimensions differ from steps[0]");
  }
  Condensed c;
  c.Phi = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(N) * n, n);
  c.Gamma =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(N) * n, static_cast<Eigen::Index>(N) * m);
  // row block t holds x_{t+1} = A_t x_t + B_t u_t, expanded recursively
  Eigen::MatrixXd prev_phi = Eigen::MatrixXd::Identity(n, n);
  for (int t = 0; t < N; ++t) {
    const Eigen::MatrixXd& A = steps[t].A;
    c.Phi.middleRows(static_cast<Eigen::Index>(t) * n, n) = A * prev_phi;
    if (t > 0)
      c.Gamma.block(static_cast<Eigen::Index>(t) * n, 0, n, t * m) =
          A * c.Gamma.block(static_cast<Eigen::Index>(t - 1) * n, 0, n, t * m);
    c.Gamma.block(static_cast<Eigen::Index>(t) * n, static_cast<Eigen::Index>(t) * m, n, m) =
        steps[t].B;
    prev_phi = c.Phi.middleRows(static_cast<Eigen::Index>(t) * n, n);
  }
  return c;
}

StageConstraints stage_constraints(const AutopilotModel& model, const VehicleLimits& limits,
                                   double step_s) {
  validate(model);
  const int d = model.dims;
  if (!(limits.v_max_mps > 0.0) || !std::isfinite(limits.v_max_mps))
    throw_invalid("VehicleLimits.v_max_mps", limits.v_max_mps, "must be finite and > 0");
  // +infinity drops the acceleration rows (the paper's Sec. 6 lists no acceleration limit)
  if (!(limits.a_max_mps2 > 0.0) || std::isnan(limits.a_max_mps2))
    throw_invalid("VehicleLimits.a_max_mps2", limits.a_max_mps2, "must be > 0 (+inf = no rows)");
  const bool has_acc = std::isfinite(limits.a_max_mps2);
  const bool has_ws = limits.workspace_lo_m.size() > 0 || limits.workspace_hi_m.size() > 0;
  if (has_ws) {
    if (limits.workspace_lo_m.size() != d)
      throw_invalid("VehicleLimits.workspace_lo_m.size()", limits.workspace_lo_m.size(),
                    "must equal dims");
    if (limits.workspace_hi_m.size() != d)
      throw_invalid("VehicleLimits.workspace_hi_m.size()", limits.workspace_hi_m.size(),
                    "must equal dims");
    for (int a = 0; a < d; ++a)
      if (!(limits.workspace_lo_m[a] < limits.workspace_hi_m[a]))
        throw_invalid(
            "VehicleLimits.workspace_lo_m[" + std::to_string(a) + "]", limits.workspace_lo_m[a],
            "must be < workspace_hi_m (" + std::to_string(limits.workspace_hi_m[a]) + ")");
  }
  const int rows = 2 * d + (has_acc ? 2 * d : 0) + (has_ws ? 2 * d : 0);
  StageConstraints c;
  c.Gx = Eigen::MatrixXd::Zero(rows, model.state_size());
  c.Gu = Eigen::MatrixXd::Zero(rows, d);
  c.h = Eigen::VectorXd::Zero(rows);
  int r = 0;
  for (int a = 0; a < d; ++a)
    for (double sgn : {1.0, -1.0}) {
      c.Gx(r, d + a) = sgn;
      c.h(r++) = limits.v_max_mps;
    }
  // acceleration at the sample instant: kp (u - p) - kd v, per axis (6); with the tube's
  // feedback u = r + K (x − [r; 0; 0]), so the row is on (x, r):
  //   kp (1 − k_p) r + kp (k_p − 1) p + (kp k_v − kd) v + kp k_a a
  const int acc_first = r;
  for (int a = 0; a < d && has_acc; ++a)
    for (double sgn : {1.0, -1.0}) {
      if (model.has_feedback()) {
        c.Gx(r, a) = sgn * model.kp_per_s2 * (model.feedback_p - 1.0);
        c.Gx(r, d + a) = sgn * (model.kp_per_s2 * model.feedback_v - model.kd_per_s);
        if (model.has_lag()) c.Gx(r, 2 * d + a) = sgn * model.kp_per_s2 * model.feedback_a;
        c.Gu(r, a) = sgn * model.kp_per_s2 * (1.0 - model.feedback_p);
      } else {
        c.Gx(r, a) = -sgn * model.kp_per_s2;
        c.Gx(r, d + a) = -sgn * model.kd_per_s;
        c.Gu(r, a) = sgn * model.kp_per_s2;
      }
      c.h(r++) = limits.a_max_mps2;
    }
  if (has_ws)
    for (int a = 0; a < d; ++a) {
      c.Gx(r, a) = 1.0;
      c.h(r++) = limits.workspace_hi_m[a];
      c.Gx(r, a) = -1.0;
      c.h(r++) = -limits.workspace_lo_m[a];
    }
  c.velocity_rows = 2 * d;
  c.acceleration_rows = has_acc ? 2 * d : 0;
  c.workspace_rows = has_ws ? 2 * d : 0;
  // the setpoint jumps at every tick by K e: the acceleration rows at the step's inner ticks,
  // expressed on the step's start (x_i = Φ^i x + Σ_{l<i} Φ^l Γ r)
  const long g = model.has_feedback() && step_s > 0.0 ? feedback_ticks(model, step_s) : 1;
  if (!has_acc || g <= 1) return c;
  const TickLoop l = tick_loop(model);
  const int n = model.state_size();
  const int inner = static_cast<int>(g - 1) * 2 * d;
  const Eigen::MatrixXd ax = c.Gx.middleRows(acc_first, 2 * d);
  const Eigen::MatrixXd au = c.Gu.middleRows(acc_first, 2 * d);
  c.Gx.conservativeResize(rows + inner, Eigen::NoChange);
  c.Gu.conservativeResize(rows + inner, Eigen::NoChange);
  c.h.conservativeResize(rows + inner);
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n), Nr = Eigen::MatrixXd::Zero(n, d);
  for (long i = 1; i < g; ++i) {
    Nr = l.Phi * Nr + l.Gamma;
    M = l.Phi * M;
    const int o = rows + static_cast<int>(i - 1) * 2 * d;
    c.Gx.middleRows(o, 2 * d) = ax * M;
    c.Gu.middleRows(o, 2 * d) = ax * Nr + au;
    c.h.segment(o, 2 * d).setConstant(limits.a_max_mps2);
  }
  c.inner_acceleration_rows = inner;
  return c;
}

StateRows state_only_rows(const StageConstraints& c) {
  std::vector<int> keep;
  for (int r = 0; r < c.Gu.rows(); ++r)
    if (c.Gu.row(r).cwiseAbs().maxCoeff() == 0.0) keep.push_back(r);
  StateRows s;
  s.G.resize(static_cast<int>(keep.size()), c.Gx.cols());
  s.h.resize(static_cast<int>(keep.size()));
  for (size_t i = 0; i < keep.size(); ++i) {
    s.G.row(i) = c.Gx.row(keep[i]);
    s.h(i) = c.h(keep[i]);
  }
  return s;
}

}  // namespace skein::controller
