// MPC update costs (docs/benchmarks/mpc.md): one per-vehicle MPC update (build + solve) at N = 3
// with 2 neighbours and 2 obstacles; the centralized MIQP for 3 and 5 vehicles; and the whole
// FormationController tick (multiplexed, one vehicle per tick; centralized every L ticks).
#include <benchmark/benchmark.h>

#include "controller/formation_controller.h"
#include "controller/mpc.h"
#include "controller/terminal_ingredients.h"
#include "tests/controller/scripted_harness.h"

namespace sc = skein::controller;
namespace st = skein::controller::testing;

namespace {

sc::VehicleTerminalIngredients ingredients() {
  sc::VehicleTerminalProblem p;
  p.model.dims = 2;
  p.limits.v_max_mps = 5;
  p.limits.a_max_mps2 = 10;
  p.limits.workspace_lo_m = st::vec2(-20, -20);
  p.limits.workspace_hi_m = st::vec2(40, 20);
  p.prediction_steps_s = {0.3};
  p.target_m = st::vec2(0, 0);
  p.disturbance = sc::position_disturbance(2, 0.3);
  return sc::build_vehicle_terminal(p);
}

sc::MpcObstacle obstacle(int id, const std::vector<Eigen::Vector2d>& poly) {
  sc::ObstacleSpec o = st::polygon_obstacle("o", poly);
  return {id, o.A, o.b};
}

// A wingman of a line formation next to a triangle and a box, two neighbours, robust margins.
sc::VehicleMpcInput vehicle_instance(const sc::VehicleTerminalIngredients& ing, int vehicle,
                                     const Eigen::VectorXd& x0, const Eigen::VectorXd& ref) {
  sc::VehicleMpcInput in;
  in.vehicle = vehicle;
  in.model.dims = 2;
  in.steps = {ing.models[0], ing.models[0], ing.models[0]};
  in.stage = ing.constraints;
  in.tightening = &ing.tightening;
  in.x0 = x0;
  in.Q = Eigen::MatrixXd::Identity(2, 2);
  in.R = 0.1 * Eigen::MatrixXd::Identity(2, 2);
  for (int t = 0; t < 3; ++t) {
    in.p_ref.push_back(ref + st::vec2(1.2 * t, 0));
    in.u_ref.push_back(ref + st::vec2(1.2 * t, 0));
  }
  in.P = ing.cost.P[0];
  in.x_e = Eigen::VectorXd::Zero(4);
  in.x_e.head(2) = ref + st::vec2(3.6, 0);
  // both within reach of the horizon, beside the straight path (active disjunctions, not blocking)
  in.obstacles = {
      obstacle(0, {{x0(0) + 3, x0(1) - 4}, {x0(0) + 5, x0(1) - 4}, {x0(0) + 4, x0(1) - 1.3}}),
      obstacle(1, st::square({x0(0) + 2.5, x0(1) + 1.6}, 1.0))};
  in.radius_m = 0.2;
  in.u_lb = Eigen::VectorXd::Constant(6, -40);
  in.u_ub = Eigen::VectorXd::Constant(6, 60);
  return in;
}

void BM_VehicleMpcUpdate(benchmark::State& state) {
  auto ing = ingredients();
  sc::VehicleMpcInput in = vehicle_instance(ing, 1, st::state2(0, -1, 3, 0), st::vec2(0, -1));
  for (int j : {0, 2}) {
    sc::MpcNeighbour nb;
    nb.vehicle = j;
    nb.connect = j == 0;
    nb.margin_m = {0, 0.3, 0.55, 0.7};
    for (int t = 0; t <= 3; ++t) nb.p_m.push_back(st::vec2(1.0 * t, j == 0 ? 1.5 : -3.5));
    in.neighbours.push_back(nb);
  }
  auto solver = skein::solver::make_branch_and_bound_solver();
  std::vector<sc::DisjunctionChoice> warm;
  int64_t nodes = 0, n = 0;
  for (auto _ : state) {
    sc::MpcSolution s = sc::solve_vehicle_mpc(in, *solver, {}, warm, 0);
    if (!skein::solver::has_solution(s.status)) state.SkipWithError("vehicle MPC not solved");
    nodes += s.nodes;
    ++n;
    benchmark::DoNotOptimize(s.U);
    state.counters["disjunctions"] = s.disjunctions;
    if (state.range(0) == 1) warm = s.choices;  // warm start from the previous solve's choices
  }
  state.counters["nodes"] =
      static_cast<double>(nodes) / static_cast<double>(std::max<int64_t>(n, 1));
}
BENCHMARK(BM_VehicleMpcUpdate)->Arg(0)->Arg(1)->ArgName("warm")->Unit(benchmark::kMicrosecond);

void BM_CentralizedMiqp(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  auto ing = ingredients();
  sc::CentralizedInput ci;
  for (int i = 0; i < m; ++i) {
    sc::CentralizedVehicle cv;
    cv.mpc = vehicle_instance(ing, i, st::state2(0, -1.0 * i, 3, 0), st::vec2(0, -1.0 * i));
    cv.mpc.obstacles = {obstacle(0, {{3, -2.5 - m}, {5, -2.5 - m}, {4, 0.6}}),
                        obstacle(1, st::square({2.5, 2.2}, 1.2))};
    for (int t = 0; t < 3; ++t)
      cv.mpc.p_ref[static_cast<size_t>(t)] = cv.mpc.u_ref[static_cast<size_t>(t)] = st::vec2(12, 0);
    cv.mpc.x_e.head(2) = st::vec2(12, 0);
    cv.parent = i == 0 ? -1 : i - 1;
    cv.separation_m = st::vec2(0, -1);
    cv.margin_m = {0, 0.3, 0.55, 0.7};
    ci.vehicles.push_back(cv);
    if (i > 0) ci.connect_pairs.emplace_back(i, i - 1);
    for (int j = 0; j < i; ++j) ci.avoid_pairs.emplace_back(j, i);
  }
  auto solver = skein::solver::make_branch_and_bound_solver();
  int64_t nodes = 0, n = 0;
  for (auto _ : state) {
    sc::CentralizedSolution s = sc::solve_centralized_mpc(ci, *solver, {});
    if (!skein::solver::has_solution(s.status)) state.SkipWithError("centralized MIQP not solved");
    nodes += s.nodes;
    ++n;
    state.counters["disjunctions"] = s.disjunctions;
  }
  state.counters["nodes"] =
      static_cast<double>(nodes) / static_cast<double>(std::max<int64_t>(n, 1));
}
BENCHMARK(BM_CentralizedMiqp)->Arg(3)->Arg(5)->ArgName("vehicles")->Unit(benchmark::kMillisecond);

// Whole controller ticks on the linear model: a line formation flying past a triangle.
void BM_ControllerTick(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  const bool central = state.range(1) == 1;
  sc::ControllerConfig cfg = st::paper_config(m);
  cfg.scheme = central ? sc::Scheme::centralized : sc::Scheme::multiplexed;
  cfg.limits.workspace_lo_m = st::vec2(-20, -30);
  sc::GroupSpec g;
  g.name = "g";
  for (int i = 0; i < m; ++i) g.members.push_back(i);
  g.target_m = st::vec2(25, 0);
  g.formation.spacing_m = 1.0;
  cfg.groups = {g};
  auto veh = st::paper_vehicles(m);
  std::vector<Eigen::VectorXd> x0;
  for (int i = 0; i < m; ++i) x0.push_back(st::state2(0, -1.0 * i));
  const std::vector<Eigen::Vector2d> tri = {{10, -3.0 - m}, {14, -3.0 - m}, {12, 1.5}};
  int64_t ticks = 0, solves = 0;
  double solve_s = 0.0;
  while (state.KeepRunningBatch(1)) {
    state.PauseTiming();
    sc::FormationController c(cfg, veh, {st::polygon_obstacle("triangle", tri)}, nullptr);
    st::LinearFleet fleet(veh[0].model, cfg.tick_s, x0);
    state.ResumeTiming();
    for (int64_t k = 0; k < 60; ++k) {
      sc::TickOutput out = fleet.step(c, k, {});
      for (const auto& s : out.solves) solve_s += s.solve_time_s + s.build_time_s;
      solves += static_cast<int64_t>(out.solves.size());
      ++ticks;
    }
  }
  state.counters["ticks_per_run"] =
      static_cast<double>(ticks) / static_cast<double>(state.iterations());
  state.counters["solves_per_run"] =
      static_cast<double>(solves) / static_cast<double>(state.iterations());
  state.counters["ms_per_solve"] =
      1e3 * solve_s / static_cast<double>(std::max<int64_t>(solves, 1));
}
BENCHMARK(BM_ControllerTick)
    ->Args({3, 0})
    ->Args({5, 0})
    ->Args({3, 1})
    ->Args({5, 1})
    ->ArgNames({"vehicles", "centralized"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
