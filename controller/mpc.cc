// Per-vehicle MPC as a condensed MIQP (controller.md §3, §5, §6): the input checks, the condensed
// prediction, the margins of the tightening, the cost (15), and build_vehicle_mpc, which adds the
// constraint families in a fixed order. Each family is one function in the file of its kind
// (mpc_internal.h lists them); the solve is mpc_solve.cc, the centralized MIQP mpc_centralized.cc.
#include "controller/mpc.h"

#include <algorithm>
#include <string>
#include <vector>

#include "controller/errors.h"
#include "controller/mpc_internal.h"

namespace skein::controller::mpc_detail {
namespace {

// Inconsistent sizes in a VehicleMpcInput are the caller's programming error (mpc.h), reported in
// the one message shape of errors.h: "build_vehicle_mpc: <field> = <value>: <why>".
[[noreturn]] void bad(const std::string& field, const std::string& value, const std::string& why) {
  throw_invalid("build_vehicle_mpc: " + field, value, why);
}

}  // namespace

Prediction make_prediction(const VehicleMpcInput& in, int n, int offset) {
  Prediction pr;
  pr.d = in.model.dims;
  pr.nx = in.model.state_size();
  pr.N = static_cast<int>(in.steps.size());
  pr.n = n;
  pr.offset = offset;
  Condensed c = condense(in.steps);
  pr.Phi = c.Phi;
  pr.Gamma = c.Gamma;
  pr.x0 = in.x0;
  return pr;
}

double stage_margin(const VehicleMpcInput& in, int t, int row) {
  if (in.tightening == nullptr || t <= 0) return 0.0;
  const auto& m = in.tightening->margins;
  if (t >= static_cast<int>(m.size()) || row >= m[static_cast<size_t>(t)].size()) return 0.0;
  return m[static_cast<size_t>(t)](row);
}

double position_margin(const VehicleMpcInput& in, const Eigen::VectorXd& a_p, int t) {
  if (in.tightening == nullptr || t <= 0) return 0.0;
  const int tmax = static_cast<int>(in.tightening->margins.size()) - 1;
  return position_row_margin(*in.tightening, a_p, std::min(t, tmax));
}

double own_inf_margin(const VehicleMpcInput& in, int t) {
  if (in.tightening == nullptr || t <= 0) return 0.0;
  const auto& m = in.tightening->position_margin_inf_m;
  if (m.empty()) return 0.0;
  return m[static_cast<size_t>(std::min<int>(t, static_cast<int>(m.size()) - 1))];
}

double at_or_zero(const std::vector<double>& v, int t) {
  if (v.empty()) return 0.0;
  return v[static_cast<size_t>(std::clamp<int>(t, 0, static_cast<int>(v.size()) - 1))];
}

void check_input(const VehicleMpcInput& in) {
  const int d = in.model.dims;
  if (d < 1 || d > 3) bad("model.dims", std::to_string(d), "must be 1..3");
  const int nx = in.model.state_size();
  const int N = static_cast<int>(in.steps.size());
  if (N < 1) bad("steps", "[]", "needs one model per prediction step (horizon ≥ 1)");
  if (in.x0.size() != nx || !in.x0.allFinite())
    bad("x0", std::to_string(in.x0.size()) + " entries", "must have state_size() finite entries");
  if (in.Q.rows() != d || in.Q.cols() != d)
    bad("Q", std::to_string(in.Q.rows()) + "×" + std::to_string(in.Q.cols()), "must be d×d");
  if (in.R.rows() != d || in.R.cols() != d)
    bad("R", std::to_string(in.R.rows()) + "×" + std::to_string(in.R.cols()), "must be d×d");
  if (static_cast<int>(in.p_ref.size()) != N || static_cast<int>(in.u_ref.size()) != N)
    bad("p_ref/u_ref",
        std::to_string(in.p_ref.size()) + ", " + std::to_string(in.u_ref.size()) + " entries",
        "must have N = " + std::to_string(N) + " entries");
  for (int t = 0; t < N; ++t)
    if (in.p_ref[static_cast<size_t>(t)].size() != d ||
        in.u_ref[static_cast<size_t>(t)].size() != d ||
        !in.p_ref[static_cast<size_t>(t)].allFinite() ||
        !in.u_ref[static_cast<size_t>(t)].allFinite())
      bad("p_ref/u_ref[" + std::to_string(t) + "]", "", "wrong size or not finite");
  if (in.P.rows() != nx || in.P.cols() != nx)
    bad("P", std::to_string(in.P.rows()) + "×" + std::to_string(in.P.cols()),
        "must be state_size()×state_size()");
  if (in.x_e.size() != nx || !in.x_e.allFinite())
    bad("x_e", std::to_string(in.x_e.size()) + " entries", "must have state_size() finite entries");
  if (in.u_lb.size() != static_cast<Eigen::Index>(d) * N ||
      in.u_ub.size() != static_cast<Eigen::Index>(d) * N)
    bad("u_lb/u_ub",
        std::to_string(in.u_lb.size()) + ", " + std::to_string(in.u_ub.size()) + " entries",
        "must have dN entries");
  for (const auto& nb : in.neighbours) {
    if (static_cast<int>(nb.p_m.size()) != N + 1)
      bad("neighbours[" + std::to_string(nb.vehicle) + "].p_m",
          std::to_string(nb.p_m.size()) + " entries", "must have N+1 entries");
    for (const auto& p : nb.p_m)
      if (p.size() != d || !p.allFinite())
        bad("neighbours[" + std::to_string(nb.vehicle) + "].p_m", "",
            "a position of the wrong size or not finite");
  }
  for (const auto& o : in.obstacles)
    if (o.A.cols() != d || o.A.rows() != o.b.size() || o.A.rows() == 0)
      bad("obstacles[" + std::to_string(o.id) + "].A",
          std::to_string(o.A.rows()) + "×" + std::to_string(o.A.cols()),
          "must be faces×d with faces ≥ 1");
  // the cost-to-go's node choices name obstacles by their index in `obstacles`
  for (size_t c = 0; c < in.cost_to_go.choices.size(); ++c)
    for (const auto& [k, f] : in.cost_to_go.choices[c].faces)
      if (k < 0 || k >= static_cast<int>(in.obstacles.size()) || f < 0 ||
          f >= in.obstacles[static_cast<size_t>(k)].A.rows()) {
        // appended, not "(" + ...: GCC 12 warns -Wrestrict (a false positive) on that once
        // inlined
        std::string pair = "(";
        pair += std::to_string(k);
        pair += ", ";
        pair += std::to_string(f);
        pair += ")";
        bad("cost_to_go.choices[" + std::to_string(c) + "].faces", pair,
            "names an obstacle or face not in obstacles (" + std::to_string(in.obstacles.size()) +
                " obstacles)");
      }
  if (in.polygon_sides < 3) bad("polygon_sides", std::to_string(in.polygon_sides), "need ≥ 3");
}

void add_own_cost(const VehicleMpcInput& in, const Prediction& pr, bool with_state_ref, Cost& J) {
  for (int t = 0; t < pr.N; ++t) {
    if (with_state_ref) {
      Affine p = pr.position(t);
      p.g -= in.p_ref[static_cast<size_t>(t)];
      J.add(p, in.Q);
    }
    Affine u = pr.input(t);
    u.g -= in.u_ref[static_cast<size_t>(t)];
    J.add(u, in.R);
  }
  if (with_state_ref) {
    Affine x = pr.state(pr.N);
    x.g -= in.x_e;
    J.add(x, in.P);
  }
}

solver::MiqpProblem finish(Builder& B, const Cost& J, const Eigen::VectorXd& lb,
                           const Eigen::VectorXd& ub) {
  solver::MiqpProblem p;
  p.H = 2.0 * J.Hq;
  p.H = 0.5 * (p.H + p.H.transpose());
  p.f = 2.0 * J.fq;
  p.constant = J.c;
  p.inequalities = B.rows.to_rows(B.n);
  p.equalities.A.resize(0, B.n);
  p.equalities.b.resize(0);
  p.lb = lb;
  p.ub = ub;
  p.disjunctions = std::move(B.disjunctions);
  B.disjunctions.clear();
  return p;
}

}  // namespace skein::controller::mpc_detail

namespace skein::controller {

using namespace mpc_detail;  // this folder's MPC internals (mpc_internal.h)

double face_distance(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& p) {
  return (A * p - b).maxCoeff();
}

MpcBuild build_vehicle_mpc(const VehicleMpcInput& in) {
  check_input(in);
  const int d = in.model.dims;
  const int N = static_cast<int>(in.steps.size());
  const bool ctg = cost_to_go_active(in);
  const int n = d * N + (ctg ? 1 : 0);  // [U; τ]
  Prediction pr = make_prediction(in, n, 0);
  Builder B(n);
  Cost J(n);
  add_own_cost(in, pr, true, J);
  if (ctg) add_cost_to_go(in, pr, B, J);
  add_stage_rows(in, pr, B);
  add_obstacle_rows(in, pr, B);
  add_terminal_obstacle_rows(in, pr, B);
  add_spatial_horizon(in, pr, B);
  for (const auto& nb : in.neighbours) add_neighbour_rows(in, pr, nb, B);
  MpcBuild out;
  Eigen::VectorXd lb = in.u_lb, ub = in.u_ub;
  if (ctg) {
    lb.conservativeResize(n);
    ub.conservativeResize(n);
    lb(n - 1) = 0.0;
    ub(n - 1) = kTauMax;
  }
  out.problem = finish(B, J, lb, ub);
  out.inequality_tags = B.rows.tags;
  out.Phi = pr.Phi;
  out.Gamma = pr.Gamma;
  out.keys = B.keys;
  out.alternative_ids = B.alt_ids;
  return out;
}

}  // namespace skein::controller
