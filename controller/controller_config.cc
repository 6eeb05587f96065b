// Validation of the controller's configuration: the one place where a ControllerConfig and its
// vehicles are checked (controller_config.h). Messages are "field = value: why" (errors.h).
#include "controller/controller_config.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "controller/errors.h"

namespace skein::controller {

namespace {

std::string vec_text(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os << "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v(i);
  os << ")";
  return os.str();
}

void check_weight(const Eigen::MatrixXd& M, int d, const char* name) {
  if (M.size() == 0) return;  // the default
  if (M.rows() != d || M.cols() != d || !M.allFinite())
    throw_invalid(std::string("config.") + name,
                  std::to_string(M.rows()) + "×" + std::to_string(M.cols()),
                  "must be a finite " + std::to_string(d) + "×" + std::to_string(d) + " matrix");
}

void check_target(const Eigen::VectorXd& t, const VehicleLimits& L, int d,
                  const std::string& field) {
  if (t.size() != d) return;  // the task manager names the size error
  for (int a = 0; a < d; ++a)
    if (!(t(a) >= L.workspace_lo_m(a) && t(a) <= L.workspace_hi_m(a)))
      throw_invalid(field, vec_text(t),
                    "outside the workspace " + vec_text(L.workspace_lo_m) + " .. " +
                        vec_text(L.workspace_hi_m));
}

Eigen::MatrixXd weight_or(const Eigen::MatrixXd& M, double dflt, int d) {
  return M.size() == 0 ? Eigen::MatrixXd(dflt * Eigen::MatrixXd::Identity(d, d)) : M;
}

// validate()'s pass over the settings table: each number within its bound
struct CheckBounds {
  template <class T>
  void operator()(const char* path, const T& x, const Bound& b) const {
    if constexpr (!std::is_same_v<T, bool>) {
      const std::string why = b.why_not(static_cast<double>(x));
      if (!why.empty()) throw_invalid(std::string("config.") + path, static_cast<double>(x), why);
    }
  }
};

}  // namespace

std::string Bound::why_not(double x) const {
  const bool above = lo_open ? x > lo : x >= lo;
  const bool below = hi_open ? x < hi : x <= hi;
  if (std::isfinite(x) && above && below) return "";
  if (hi == std::numeric_limits<double>::infinity())
    return std::string("must be ") + (lo_open ? "> " : "≥ ") + num_text(lo);
  return "must be in " + std::string(lo_open ? "(" : "[") + num_text(lo) + ", " + num_text(hi) +
         (hi_open ? ")" : "]");
}

Eigen::MatrixXd target_weight(const ControllerConfig& c) {
  return weight_or(c.Q_target, 1.0, c.dims);
}
Eigen::MatrixXd formation_weight(const ControllerConfig& c) {
  return weight_or(c.Q_formation, 1.0, c.dims);
}
Eigen::MatrixXd input_weight(const ControllerConfig& c) { return weight_or(c.R, 0.1, c.dims); }

void validate(const ControllerConfig& cfg, const std::vector<VehicleSpec>& vehicles) {
  const int d = cfg.dims;
  const int m = static_cast<int>(vehicles.size());
  if (d != 2 && d != 3) throw_invalid("config.dims", d, "must be 2 or 3");
  visit_settings(cfg, CheckBounds{});
  if (m == 0) throw_invalid("vehicles", "[]", "at least one vehicle");
  for (int i = 0; i < m; ++i) {
    const auto& v = vehicles[static_cast<size_t>(i)];
    const std::string w = "vehicles[" + std::to_string(i) + "] ('" + v.name + "')";
    if (v.model.dims != d)
      throw_invalid(w + ".model.dims", v.model.dims,
                    "must equal config.dims = " + std::to_string(d));
    if (!(v.model.kp_per_s2 > 0.0) || !std::isfinite(v.model.kp_per_s2))
      throw_invalid(w + ".model.kp_per_s2", v.model.kp_per_s2, "must be > 0");
    if (!(v.model.kd_per_s >= 0.0) || !std::isfinite(v.model.kd_per_s))
      throw_invalid(w + ".model.kd_per_s", v.model.kd_per_s, "must be ≥ 0");
    if (!(v.model.lag_s >= 0.0) || !std::isfinite(v.model.lag_s))
      throw_invalid(w + ".model.lag_s", v.model.lag_s, "must be finite and ≥ 0");
    // one W and one state layout for the fleet (the disturbance D has state_size() rows)
    if (v.model.lag_s != vehicles.front().model.lag_s)
      throw_invalid(w + ".model.lag_s", v.model.lag_s,
                    "must equal vehicles[0]'s (" + num_text(vehicles.front().model.lag_s) +
                        "): the fleet shares one state layout");
    if (!(v.radius_m >= 0.0) || !std::isfinite(v.radius_m))
      throw_invalid(w + ".radius_m", v.radius_m, "must be ≥ 0");
    if (!(v.detection_range_m > 0.0) || !std::isfinite(v.detection_range_m))
      throw_invalid(w + ".detection_range_m", v.detection_range_m, "must be > 0");
  }
  const auto& L = cfg.limits;
  if (L.workspace_lo_m.size() != d || L.workspace_hi_m.size() != d)
    throw_invalid("config.limits.workspace_lo_m/hi_m", std::to_string(L.workspace_lo_m.size()),
                  "must have " + std::to_string(d) + " entries (a workspace is required)");
  for (int a = 0; a < d; ++a)
    if (!(L.workspace_lo_m(a) < L.workspace_hi_m(a)))
      throw_invalid("config.limits.workspace_lo_m[" + std::to_string(a) + "]", L.workspace_lo_m(a),
                    "must be below workspace_hi_m = " + num_text(L.workspace_hi_m(a)));
  if (!(cfg.d_com_m > cfg.d_safe_m))
    throw_invalid("config.d_com_m", cfg.d_com_m,
                  "must be > d_safe_m (" + num_text(cfg.d_safe_m) + ")");
  try {
    solver::validate(cfg.solver);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("config.solver: ") + e.what());
  }
  check_weight(cfg.Q_target, d, "Q_target");
  check_weight(cfg.Q_formation, d, "Q_formation");
  check_weight(cfg.R, d, "R");
  if (cfg.robust) {
    const BoxDisturbance& W = cfg.disturbance;
    const int nx = vehicles.front().model.state_size();
    if (W.D.size() != 0 && W.D.rows() != nx)
      throw_invalid(
          "config.disturbance.D.rows()", static_cast<double>(W.D.rows()),
          "must be the state size " + std::to_string(nx) + " (2·dims, 3·dims with a lag)");
    if (W.w_bar.size() != W.D.cols())
      throw_invalid("config.disturbance.w_bar", vec_text(W.w_bar),
                    "must have " + std::to_string(W.D.cols()) + " entries (D's columns)");
    for (Eigen::Index l = 0; l < W.w_bar.size(); ++l)
      if (!(W.w_bar(l) >= 0.0) || !std::isfinite(W.w_bar(l)))
        throw_invalid("config.disturbance.w_bar[" + std::to_string(l) + "]", W.w_bar(l),
                      "must be finite and ≥ 0");
  }
  if (cfg.update_sequence.empty()) throw_invalid("config.update_sequence", "()", "is required");
  if (cfg.update_sequence.vehicle_count() != m)
    throw_invalid("config.update_sequence", cfg.update_sequence.text(),
                  "was made for " + std::to_string(cfg.update_sequence.vehicle_count()) +
                      " vehicles, the fleet has " + std::to_string(m));
  for (size_t g = 0; g < cfg.groups.size(); ++g)
    check_target(cfg.groups[g].target_m, L, d,
                 "groups[" + std::to_string(g) + "] ('" + cfg.groups[g].name + "').target_m");
  for (size_t e = 0; e < cfg.timeline.size(); ++e) {
    const auto& ev = cfg.timeline[e];
    if (ev.kind == TaskKind::set_target)
      check_target(ev.target_m, L, d, "timeline[" + std::to_string(e) + "].target_m");
    for (size_t g = 0; g < ev.new_groups.size(); ++g)
      check_target(
          ev.new_groups[g].target_m, L, d,
          "timeline[" + std::to_string(e) + "].new_groups[" + std::to_string(g) + "].target_m");
  }
  // groups, formation trees and the whole timeline, dry-run by the task manager
  TaskManager(cfg.groups, cfg.timeline, d, m);
}

}  // namespace skein::controller
