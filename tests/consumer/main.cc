// Builds and solves one per-vehicle MPC problem (controller/mpc.h) with the branch-and-bound
// solver against an installed Skein. Exit 0 only if the solve is optimal, the first command is
// finite and the predicted positions keep clear of the obstacle; 1 otherwise.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "controller/mpc.h"
#include "controller/solver/miqp.h"
#include "controller/terminal_ingredients.h"
#include "cosim/scenario.h"
#include "skein_version.h"

namespace {

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

}  // namespace

int main() {
  using namespace skein;
  using namespace skein::controller;
  constexpr int horizon = 3;

  // a planar vehicle at the origin flying at 4 m/s along x towards (12, 0); the terminal
  // ingredients (models, stage constraints, terminal cost) as tests/controller/mpc_test.cc builds
  // them
  VehicleTerminalProblem p;
  p.model.dims = 2;
  p.limits.v_max_mps = 5.0;
  p.limits.a_max_mps2 = 10.0;
  p.limits.workspace_lo_m = vec({-20, -20});
  p.limits.workspace_hi_m = vec({40, 20});
  p.prediction_steps_s = {0.3};
  p.target_m = vec({0, 0});
  p.horizon = horizon;
  const VehicleTerminalIngredients ing = build_vehicle_terminal(p);

  const Eigen::VectorXd target = vec({12, 0});
  VehicleMpcInput in;
  in.model = p.model;
  in.steps.assign(horizon, ing.models[0]);
  in.stage = ing.constraints;
  in.x0 = vec({0, 0, 4, 0});
  in.Q = Eigen::MatrixXd::Identity(2, 2);
  in.R = 0.1 * Eigen::MatrixXd::Identity(2, 2);
  in.p_ref.assign(horizon, target);
  in.u_ref.assign(horizon, target);
  in.P = ing.cost.P[0];
  in.x_e = Eigen::VectorXd::Zero(4);
  in.x_e.head(2) = target;
  in.u_lb = Eigen::VectorXd::Constant(2 * horizon, -40);
  in.u_ub = Eigen::VectorXd::Constant(2 * horizon, 60);
  // a 1.6 m square obstacle on the path, centre (4, 0.2): {p : A p <= b}, unit rows. It makes
  // the problem a real MIQP (one disjunction per step), not a single QP.
  MpcObstacle box;
  box.id = 0;
  box.A = Eigen::MatrixXd(4, 2);
  box.A << 1, 0, -1, 0, 0, 1, 0, -1;
  box.b = vec({4.8, -3.2, 1.0, 0.6});
  in.obstacles = {box};
  in.radius_m = 0.2;

  auto bnb = solver::make_branch_and_bound_solver();
  const MpcSolution sol = solve_vehicle_mpc(in, *bnb, solver::MiqpSettings{});

  std::printf(
      "skein %s (scheme names from the controller config: %s), MPC: status %s, cost %.6g, %lld "
      "nodes, "
      "%d disjunctions\n",
      version_string, controller::to_string(controller::Scheme::multiplexed),
      solver::to_string(sol.status), sol.cost, static_cast<long long>(sol.nodes), sol.disjunctions);
  if (sol.status != solver::MiqpStatus::optimal) {
    std::fprintf(stderr, "skein_consumer: MPC status is not optimal: %s\n", sol.message.c_str());
    return 1;
  }
  if (sol.u.size() != static_cast<size_t>(horizon) || !sol.u[0].allFinite()) {
    std::fprintf(stderr, "skein_consumer: no finite first command (%zu commands)\n", sol.u.size());
    return 1;
  }
  // every predicted position keeps radius_m from the box: some face's slack is >= radius_m
  for (size_t t = 1; t < sol.x.size(); ++t) {
    const Eigen::VectorXd slack = box.A * sol.x[t].head(2) - box.b;
    if (slack.maxCoeff() < in.radius_m - 1e-6) {
      std::fprintf(stderr, "skein_consumer: predicted position %zu is %.3f m from the obstacle\n",
                   t, slack.maxCoeff());
      return 1;
    }
  }
  std::printf("first command u_0 = (%.4f, %.4f) m\n", sol.u[0](0), sol.u[0](1));
  return 0;
}
