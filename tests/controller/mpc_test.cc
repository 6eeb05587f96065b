// The per-vehicle and centralized MPC builders (controller/mpc.h): constraints checked
// independently of the H-rep, Bonmin cross-check, spatial horizon (27), warm start, centralized.
#include "controller/mpc.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

#include "controller/solver/bonmin/bonmin_solver.h"
#include "controller/terminal_ingredients.h"
#include "tests/controller/scripted_harness.h"

namespace skein::controller {
namespace {

using testing::polygon_signed_distance;
using testing::square;
using testing::state2;
using testing::vec2;

struct VehSetup {
  VehicleTerminalIngredients ing;
  AutopilotModel model;
};

VehSetup ingredients(double step_s, double a_max = 10.0, double v_max = 5.0) {
  VehicleTerminalProblem p;
  p.model.dims = 2;
  p.limits.v_max_mps = v_max;
  p.limits.a_max_mps2 = a_max;
  p.limits.workspace_lo_m = vec2(-20, -20);
  p.limits.workspace_hi_m = vec2(40, 20);
  p.prediction_steps_s = {step_s};
  p.target_m = vec2(0, 0);
  p.horizon = 3;
  return {build_vehicle_terminal(p), p.model};
}

VehicleMpcInput leader_input(const VehSetup& s, const Eigen::VectorXd& x0,
                             const Eigen::VectorXd& target) {
  VehicleMpcInput in;
  in.model = s.model;
  in.steps = {s.ing.models[0], s.ing.models[0], s.ing.models[0]};
  in.stage = s.ing.constraints;
  in.x0 = x0;
  in.Q = Eigen::MatrixXd::Identity(2, 2);
  in.R = 0.1 * Eigen::MatrixXd::Identity(2, 2);
  for (int t = 0; t < 3; ++t) {
    in.p_ref.push_back(target);
    in.u_ref.push_back(target);
  }
  in.P = s.ing.cost.P[0];
  in.x_e = Eigen::VectorXd::Zero(4);
  in.x_e.head(2) = target;
  in.u_lb = Eigen::VectorXd::Constant(6, -40);
  in.u_ub = Eigen::VectorXd::Constant(6, 60);
  return in;
}

MpcObstacle as_obstacle(int id, const std::vector<Eigen::Vector2d>& poly) {
  ObstacleSpec o = testing::polygon_obstacle("o", poly);
  return {id, o.A, o.b};
}

TEST(Mpc, ObstacleAndNeighbourConstraintsHoldAndMatchBonmin) {
  VehSetup s = ingredients(0.3);
  VehicleMpcInput in = leader_input(s, state2(0, 0, 4, 0), vec2(12, 0));
  const auto box = square({4.0, 0.2}, 1.6);
  const std::vector<Eigen::Vector2d> tri = {{7, -2}, {9, -2}, {8, 1}};
  in.obstacles = {as_obstacle(0, box), as_obstacle(1, tri)};
  in.radius_m = 0.2;
  MpcNeighbour nb;
  nb.vehicle = 1;
  for (int t = 0; t <= 3; ++t) nb.p_m.push_back(vec2(1.2 * t, -0.9));
  in.neighbours = {nb};
  auto bnb = solver::make_branch_and_bound_solver();
  solver::MiqpSettings st;
  MpcSolution sol = solve_vehicle_mpc(in, *bnb, st);
  ASSERT_EQ(sol.status, solver::MiqpStatus::optimal) << sol.message;
  ASSERT_EQ(sol.x.size(), 4u);
  for (int t = 1; t <= 3; ++t) {
    const Eigen::Vector2d p = sol.x[static_cast<size_t>(t)].head<2>();
    EXPECT_GE(polygon_signed_distance(box, p), in.radius_m - 1e-6) << "t=" << t;
    EXPECT_GE(polygon_signed_distance(tri, p), in.radius_m - 1e-6) << "t=" << t;
    EXPECT_GE((p - nb.p_m[static_cast<size_t>(t)].head<2>()).cwiseAbs().maxCoeff(),
              in.d_safe_m - 1e-6);
    EXPECT_LE(sol.x[static_cast<size_t>(t)].tail(2).cwiseAbs().maxCoeff(), 5.0 + 1e-6);
  }
  // the predicted states are the model's: x_{t+1} = A x_t + B u_t
  for (int t = 0; t < 3; ++t)
    EXPECT_TRUE(sol.x[static_cast<size_t>(t) + 1].isApprox(
        s.ing.models[0].A * sol.x[static_cast<size_t>(t)] +
            s.ing.models[0].B * sol.u[static_cast<size_t>(t)],
        1e-9));
  // the same MIQP through Bonmin (big-M): same optimum
  MpcBuild b = build_vehicle_mpc(in);
  auto bon = solver::make_bonmin_solver();
  if (bon->available()) {
    solver::MiqpResult rb = bon->solve(b.problem, st);
    ASSERT_TRUE(solver::has_solution(rb.status)) << rb.message;
    EXPECT_NEAR(rb.objective, sol.cost, 1e-4 * std::max(1.0, std::abs(sol.cost)));
  }
  // warm start from the solution's own choices (shift 0): same optimum, no more nodes
  MpcSolution warm = solve_vehicle_mpc(in, *bnb, st, sol.choices, 0);
  EXPECT_NEAR(warm.cost, sol.cost, 1e-7 * std::max(1.0, std::abs(sol.cost)));
  EXPECT_LE(warm.nodes, sol.nodes);
  std::printf("mpc instance: %d disjunctions, %ld nodes cold, %ld warm\n", sol.disjunctions,
              (long)sol.nodes, (long)warm.nodes);
}

TEST(Mpc, TighteningShrinksTheFeasibleSet) {
  VehSetup s = ingredients(0.3);
  VehicleMpcInput in = leader_input(s, state2(0, 0), vec2(40, 0));  // target on the workspace edge
  auto bnb = solver::make_branch_and_bound_solver();
  BoxDisturbance W = position_disturbance(2, 0.5);
  TighteningResult tr = tighten(s.ing.models[0], s.ing.cost.K[0], W, s.ing.constraints, 3);
  in.x0 = state2(34, 0, 2, 0);
  MpcSolution nominal = solve_vehicle_mpc(in, *bnb, {});
  in.tightening = &tr;
  MpcSolution robust = solve_vehicle_mpc(in, *bnb, {});
  ASSERT_TRUE(solver::has_solution(nominal.status));
  ASSERT_TRUE(solver::has_solution(robust.status));
  for (int t = 1; t <= 3; ++t) {
    EXPECT_LE(nominal.x[static_cast<size_t>(t)](0), 40.0 + 1e-6);
    EXPECT_LE(robust.x[static_cast<size_t>(t)](0),
              40.0 - tr.position_margin_inf_m[static_cast<size_t>(t)] + 1e-6);
  }
  EXPECT_GE(robust.cost, nominal.cost - 1e-9);
}

// (27): a small obstacle between p_0 and p_1. Without the spatial horizon the first step jumps
// over it; with ‖p_1 − p_0‖₂ ≤ H* (inscribed octagon) it stops short.
TEST(Mpc, SpatialHorizonStopsShortOfASmallObstacle) {
  VehSetup s = ingredients(0.3, 60.0, 6.0);
  VehicleMpcInput in = leader_input(s, state2(0, 0, 5, 0), vec2(20, 0));
  const auto small = square({1.0, 0.0}, 0.8);  // diagonal 1.13 m, as in Case 4
  in.obstacles = {as_obstacle(0, small)};
  in.radius_m = 0.1;
  auto bnb = solver::make_branch_and_bound_solver();
  auto crosses = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    for (int k = 0; k <= 200; ++k)
      if (polygon_signed_distance(small, a + (b - a) * (k / 200.0)) < 0.0) return true;
    return false;
  };
  MpcSolution without = solve_vehicle_mpc(in, *bnb, {});
  ASSERT_TRUE(solver::has_solution(without.status)) << without.message;
  const Eigen::Vector2d p0 = in.x0.head<2>();
  const Eigen::Vector2d p1_without = without.x[1].head<2>();
  EXPECT_TRUE(crosses(p0, p1_without)) << "p1 = " << p1_without.transpose();
  const double H = face_distance(in.obstacles[0].A, in.obstacles[0].b, in.x0.head(2)) - in.radius_m;
  in.spatial_horizon_m = H;
  MpcSolution with = solve_vehicle_mpc(in, *bnb, {});
  ASSERT_TRUE(solver::has_solution(with.status)) << with.message;
  const Eigen::Vector2d p1_with = with.x[1].head<2>();
  EXPECT_LE((p1_with - p0).norm(), H + 1e-6);
  EXPECT_FALSE(crosses(p0, p1_with)) << "p1 = " << p1_with.transpose();
  std::printf("spatial horizon H* = %.3f m: first step %.3f m without, %.3f m with\n", H,
              (p1_without - p0).norm(), (p1_with - p0).norm());
}

// The centralized MIQP optimum is no worse than the decentralized plans evaluated jointly.
TEST(Mpc, CentralizedObjectiveNotAboveDecentralized) {
  VehSetup s = ingredients(0.3);
  const std::vector<Eigen::VectorXd> x0 = {state2(0, 0), state2(-0.5, -1.4), state2(0.3, -1.7)};
  const Eigen::VectorXd target = vec2(4, 0);
  const std::vector<Eigen::VectorXd> L = {vec2(0, 0), vec2(0, -1), vec2(0, -1)};
  const std::vector<int> parent = {-1, 0, 1};
  auto bnb = solver::make_branch_and_bound_solver();
  // decentralized, from the same states, each with the others' hold plans (Scheme 1's first cycle)
  std::vector<VehicleMpcInput> dec;
  CentralizedInput ci;
  double sum_dec = 0.0;
  Eigen::VectorXd stacked(18);
  for (int i = 0; i < 3; ++i) {
    VehicleMpcInput in = leader_input(s, x0[static_cast<size_t>(i)], target);
    in.vehicle = i;
    if (parent[static_cast<size_t>(i)] >= 0) {
      const Eigen::VectorXd r = x0[static_cast<size_t>(parent[static_cast<size_t>(i)])].head(2) +
                                L[static_cast<size_t>(i)];
      for (int t = 0; t < 3; ++t)
        in.p_ref[static_cast<size_t>(t)] = in.u_ref[static_cast<size_t>(t)] = r;
      in.x_e.head(2) = r;
    }
    for (int j = 0; j < 3; ++j) {
      if (j == i) continue;
      MpcNeighbour nb;
      nb.vehicle = j;
      for (int t = 0; t <= 3; ++t) nb.p_m.push_back(x0[static_cast<size_t>(j)].head(2));
      nb.connect = j == parent[static_cast<size_t>(i)];
      in.neighbours.push_back(nb);
    }
    MpcSolution sol = solve_vehicle_mpc(in, *bnb, {});
    ASSERT_TRUE(solver::has_solution(sol.status)) << i;
    sum_dec += sol.cost;
    stacked.segment(6 * i, 6) = sol.U;
    CentralizedVehicle cv;
    cv.mpc = in;
    cv.parent = parent[static_cast<size_t>(i)];
    cv.separation_m = L[static_cast<size_t>(i)];
    ci.vehicles.push_back(cv);
  }
  ci.avoid_pairs = {{0, 1}, {0, 2}, {1, 2}};
  ci.connect_pairs = {{1, 0}, {2, 1}};
  CentralizedSolution cen = solve_centralized_mpc(ci, *bnb, {});
  ASSERT_EQ(cen.status, solver::MiqpStatus::optimal) << cen.message;
  solver::MiqpProblem cp = build_centralized_mpc(ci);
  const double joint_dec = solver::objective_value(cp, stacked);
  const solver::SolutionCheck chk = solver::check_solution(cp, stacked, 1e-6);
  std::printf(
      "centralized %.4f (%ld nodes, %d disjunctions); decentralized: sum of own objectives %.4f, "
      "their plans in the joint objective %.4f (jointly feasible: %s)\n",
      cen.cost, (long)cen.nodes, cen.disjunctions, sum_dec, joint_dec,
      chk.feasible ? "yes" : chk.worst_constraint.c_str());
  // a wingman's own objective measures it against the leader's *old* plan, so the sum of the
  // own objectives is not an upper bound in a formation; the decentralized plans' joint cost is
  ASSERT_TRUE(chk.feasible) << chk.worst_constraint;
  EXPECT_LE(cen.cost, joint_dec + 1e-7);
}

// Independent vehicles coupled only by avoidance (three leaders side by side, 0.8 m apart, each to
// its own target, the middle one drifting slightly towards a neighbour):
// there the sum of the decentralized objectives is the joint cost of their plans, and when those
// plans are jointly feasible the centralized optimum is below it. (When they are not — vehicles
// crossing, each avoiding the others' stale plans — the centralized optimum can be higher: it
// pays for a joint avoidance the decentralized plans only pretend to have.)
TEST(Mpc, CentralizedNotAboveSumOfDecentralizedForIndependentVehicles) {
  VehSetup s = ingredients(0.3);
  const std::vector<Eigen::VectorXd> x0 = {state2(0, 0, 2, 0), state2(0, -0.8, 2, 0),
                                           state2(0, 0.8, 2, 0)};
  const std::vector<Eigen::VectorXd> goal = {vec2(6, -0.2), vec2(6, -0.8), vec2(6, 0.8)};
  auto bnb = solver::make_branch_and_bound_solver();
  CentralizedInput ci;
  double sum_dec = 0.0;
  Eigen::VectorXd stacked(18);
  for (int i = 0; i < 3; ++i) {
    VehicleMpcInput in = leader_input(s, x0[static_cast<size_t>(i)], goal[static_cast<size_t>(i)]);
    in.vehicle = i;
    for (int j = 0; j < 3; ++j) {
      if (j == i) continue;
      MpcNeighbour nb;
      nb.vehicle = j;
      // the neighbours' broadcast plans: constant velocity from their states
      for (int t = 0; t <= 3; ++t)
        nb.p_m.push_back(x0[static_cast<size_t>(j)].head(2) +
                         0.3 * t * x0[static_cast<size_t>(j)].tail(2));
      in.neighbours.push_back(nb);
    }
    MpcSolution sol = solve_vehicle_mpc(in, *bnb, {});
    ASSERT_TRUE(solver::has_solution(sol.status)) << i;
    sum_dec += sol.cost;
    stacked.segment(6 * i, 6) = sol.U;
    CentralizedVehicle cv;
    cv.mpc = in;
    ci.vehicles.push_back(cv);
  }
  ci.avoid_pairs = {{0, 1}, {0, 2}, {1, 2}};
  CentralizedSolution cen = solve_centralized_mpc(ci, *bnb, {});
  ASSERT_EQ(cen.status, solver::MiqpStatus::optimal) << cen.message;
  solver::MiqpProblem cp = build_centralized_mpc(ci);
  EXPECT_NEAR(solver::objective_value(cp, stacked), sum_dec, 1e-6 * std::max(1.0, sum_dec));
  const solver::SolutionCheck chk = solver::check_solution(cp, stacked, 1e-6);
  ASSERT_TRUE(chk.feasible) << chk.worst_constraint;
  std::printf(
      "side by side: centralized %.4f (%ld nodes, %d disjunctions), sum of decentralized %.4f "
      "(jointly feasible: %s)\n",
      cen.cost, (long)cen.nodes, cen.disjunctions, sum_dec,
      chk.feasible ? "yes" : chk.worst_constraint.c_str());
  EXPECT_LE(cen.cost, sum_dec + 1e-7);
}

// A solver that finds nothing (a node limit before the first incumbent, say): the A9 safety net
// of solve_vehicle_mpc returns the shifted candidate when check_solution accepts it, and nothing
// when it does not (robust_design.md A9).
class NothingFound : public solver::MiqpSolver {
 public:
  std::string name() const override { return "nothing"; }
  bool available() const override { return true; }
  solver::MiqpResult solve(const solver::MiqpProblem& problem, const solver::MiqpSettings&,
                           const std::vector<int>&) override {
    solver::MiqpResult r;
    r.status = solver::MiqpStatus::node_limit_no_feasible;
    r.z = Eigen::VectorXd::Zero(problem.H.rows());
    r.objective = std::numeric_limits<double>::infinity();
    return r;
  }
};

TEST(Mpc, ShiftedCandidateIsFlownWhenTheSearchFindsNothing) {
  VehSetup s = ingredients(0.3);
  VehicleMpcInput in = leader_input(s, state2(0, 0), vec2(10, 0));
  auto bnb = solver::make_branch_and_bound_solver();
  const MpcSolution first = solve_vehicle_mpc(in, *bnb, {});
  ASSERT_TRUE(solver::has_solution(first.status));
  // the next update: the state the plan predicted, the candidate = its inputs shifted
  in.x0 = first.x[1];
  const Eigen::VectorXd cand = shifted_candidate(first.u);
  ASSERT_EQ(cand.size(), 6);
  EXPECT_TRUE(cand.segment(0, 2).isApprox(first.u[1]));
  EXPECT_TRUE(cand.segment(4, 2).isApprox(first.u[2]));  // the last one held
  NothingFound none;
  const MpcSolution flown = solve_vehicle_mpc(in, none, {}, {}, 1, &cand);
  EXPECT_TRUE(flown.from_candidate);
  EXPECT_TRUE(solver::has_solution(flown.status));
  ASSERT_EQ(flown.u.size(), 3u);
  EXPECT_TRUE(flown.u[0].isApprox(first.u[1]));
  EXPECT_NE(flown.message.find("shifted candidate"), std::string::npos) << flown.message;
  // without a candidate, or with one that violates a row, the solve reports no solution
  const MpcSolution bare = solve_vehicle_mpc(in, none, {}, {}, 1, nullptr);
  EXPECT_FALSE(solver::has_solution(bare.status));
  EXPECT_FALSE(bare.from_candidate);
  Eigen::VectorXd bad = cand;
  bad.setConstant(1e3);  // far outside u_ub
  const MpcSolution refused = solve_vehicle_mpc(in, none, {}, {}, 1, &bad);
  EXPECT_FALSE(solver::has_solution(refused.status));
  EXPECT_FALSE(refused.from_candidate);
}

TEST(Mpc, BadInputIsRefusedNamingTheField) {
  VehSetup s = ingredients(0.3);
  VehicleMpcInput in = leader_input(s, state2(0, 0), vec2(1, 0));
  in.x0(1) = std::nan("");
  try {
    build_vehicle_mpc(in);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("x0"), std::string::npos);
  }
  // a cost-to-go node choice naming an obstacle the input does not have (diagnose_infeasible once
  // cleared the obstacles and kept the choices: a read of freed memory, found by ASan)
  VehicleMpcInput ctg = leader_input(s, state2(0, 0), vec2(1, 0));
  ctg.cost_to_go.weight = 1.0;
  CostToGoChoice ch;
  ch.node = 0;
  ch.p_m = vec2(5, 0);
  ch.faces = {{0, 0}};
  ctg.cost_to_go.choices = {ch};
  ctg.obstacles.clear();
  try {
    build_vehicle_mpc(ctg);
    FAIL() << "a choice naming obstacle 0 of none was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cost_to_go.choices[0].faces"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace skein::controller
