// One vehicle's MPC solve (mpc.h solve_vehicle_mpc): build, warm start, solve; the shifted
// candidate when the search ends without a point (robust_design.md A9) and, when it is refused,
// the row that breaks it (describe_inequality); the solution's states, inputs and choices.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "controller/mpc_internal.h"

namespace skein::controller {

using namespace mpc_detail;  // this folder's MPC internals (mpc_internal.h)

namespace {

// Per disjunction the first alternative that holds at z (within tol); −1 if none.
std::vector<int> satisfied_alternatives(const solver::MiqpProblem& p, const Eigen::VectorXd& z,
                                        double tol) {
  std::vector<int> out;
  for (const auto& dj : p.disjunctions) {
    int found = -1;
    for (size_t a = 0; a < dj.alternatives.size() && found < 0; ++a) {
      const auto& alt = dj.alternatives[a];
      if (alt.A.rows() == 0 || ((alt.A * z - alt.b).array() <= tol).all())
        found = static_cast<int>(a);
    }
    out.push_back(found);
  }
  return out;
}

}  // namespace

std::string describe_inequality(const VehicleMpcInput& in, const InequalityTag& tag) {
  using Kind = InequalityTag::Kind;
  static const char* const kAxis[] = {"x", "y", "z"};
  auto axis_sign = [](int r) {
    return std::string(r % 2 == 0 ? "+" : "-") + kAxis[std::min(2, std::max(0, r / 2))];
  };
  const std::string at = " at t=" + std::to_string(tag.t);
  switch (tag.kind) {
    case Kind::stage: {
      const auto& sc = in.stage;
      int r = tag.r;
      if (r < sc.velocity_rows) return "velocity " + axis_sign(r) + at;
      r -= sc.velocity_rows;
      if (r < sc.acceleration_rows) return "acceleration " + axis_sign(r) + at;
      r -= sc.acceleration_rows;
      if (r < sc.workspace_rows) return "workspace " + axis_sign(r) + at;
      r -= sc.workspace_rows;
      if (r < sc.inner_acceleration_rows && sc.acceleration_rows > 0)
        return "acceleration " + axis_sign(r % sc.acceleration_rows) + " at inner tick " +
               std::to_string(r / sc.acceleration_rows + 1) + " of step " + std::to_string(tag.t);
      return "stage row " + std::to_string(tag.r) + at;
    }
    case Kind::hold_set:
      return "hover set row " + std::to_string(tag.r) + at;
    case Kind::hold_box:
      return "hover point inside the workspace " + axis_sign(tag.r) + at;
    case Kind::terminal_set:
      return "terminal set row " + std::to_string(tag.r) + at;
    case Kind::spatial_horizon:
      return "spatial horizon (27) face " + std::to_string(tag.r) + at;
    case Kind::connectivity:
      return "connectivity to vehicle " + std::to_string(tag.other) + " " + axis_sign(tag.r) + at;
    case Kind::unknown:
      break;
  }
  return "inequality" + at;
}

MpcSolution solve_vehicle_mpc(const VehicleMpcInput& in, solver::MiqpSolver& solver,
                              const solver::MiqpSettings& settings,
                              const std::vector<DisjunctionChoice>& previous, int shift,
                              const Eigen::VectorXd* candidate) {
  const auto t0 = Clock::now();
  MpcBuild build = build_vehicle_mpc(in);
  std::vector<int> ws = warm_start_choices(build, previous, shift);
  MpcSolution sol;
  sol.build_time_s = seconds_since(t0);
  sol.disjunctions = static_cast<int>(build.problem.disjunctions.size());
  solver::MiqpResult r = solver.solve(build.problem, settings, ws);
  sol.status = r.status;
  sol.nodes = r.nodes;
  sol.solve_time_s = r.solve_time_s;
  sol.message = r.message;
  Eigen::VectorXd cand;
  if (candidate != nullptr) {
    cand = *candidate;
    if (cost_to_go_active(in) && cand.size() + 1 == build.problem.H.rows()) {
      cand.conservativeResize(cand.size() + 1);
      cand(cand.size() - 1) = candidate_tau(in, *candidate, settings.feasibility_tol);
    }
  }
  solver::SolutionCheck cand_check;
  if (!solver::has_solution(r.status) && cand.size() == build.problem.H.rows()) {
    cand_check = solver::check_solution(build.problem, cand, settings.feasibility_tol);
    if (!cand_check.feasible) {
      char b[64];
      std::snprintf(b, sizeof(b), " by %.3g", cand_check.worst_violation);
      const int row = cand_check.worst_inequality;
      sol.candidate_violation =
          "shifted candidate violates " +
          (row >= 0 && row < static_cast<int>(build.inequality_tags.size())
               ? describe_inequality(in, build.inequality_tags[static_cast<size_t>(row)])
               : cand_check.worst_constraint) +
          b;
    }
  }
  if (cand_check.feasible) {
    // A9: the search ended without a point although the shifted candidate is one (a node limit
    // before the first incumbent): fly the candidate, say so
    sol.message = std::string("solver: ") + solver::to_string(r.status) +
                  (r.message.empty() ? "" : " (" + r.message + ")") +
                  "; flying the shifted candidate";
    sol.status = solver::MiqpStatus::node_limit;
    sol.from_candidate = true;
    r.z = cand;
    r.objective = solver::objective_value(build.problem, r.z);
    r.chosen = satisfied_alternatives(build.problem, r.z, settings.feasibility_tol);
    r.status = sol.status;
  }
  if (!solver::has_solution(r.status) || !r.z.allFinite()) {
    if (solver::has_solution(r.status)) sol.status = solver::MiqpStatus::error;
    sol.cost = kInf;
    return sol;
  }
  sol.cost = r.objective;
  const int d = in.model.dims, nx = in.model.state_size(), N = static_cast<int>(in.steps.size());
  sol.U = r.z.head(d * N);  // (without τ, the cost-to-go's extra variable)
  Eigen::VectorXd X = build.Phi * in.x0 + build.Gamma * sol.U;
  sol.x.push_back(in.x0);
  for (int t = 1; t <= N; ++t)
    sol.x.push_back(X.segment(static_cast<Eigen::Index>(t - 1) * nx, nx));
  for (int t = 0; t < N; ++t) sol.u.push_back(r.z.segment(static_cast<Eigen::Index>(t) * d, d));
  for (size_t k = 0; k < build.keys.size(); ++k) {
    DisjunctionChoice c = build.keys[k];
    const int ch = k < r.chosen.size() ? r.chosen[k] : -1;
    if (ch >= 0 && ch < static_cast<int>(build.alternative_ids[k].size()))
      c.alternative_id = build.alternative_ids[k][static_cast<size_t>(ch)];
    sol.choices.push_back(c);
  }
  return sol;
}

}  // namespace skein::controller
