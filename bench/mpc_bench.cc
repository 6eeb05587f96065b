// MPC update costs (docs/benchmarks/mpc.md): one per-vehicle MPC update (build + solve) at N = 3
// with 2 neighbours and 2 obstacles; the centralized MIQP for 3 and 5 vehicles; and the whole
// FormationController tick (multiplexed, one vehicle per tick; centralized every L ticks).
//
// The *Controller benchmarks (docs/benchmarks.md, 2026-12-16) use the controller's own solver
// settings (default_mpc_solver_settings(): dense node QPs, node limit 2000) instead of the
// MiqpSettings defaults (Clp node QPs) the older rows used: the per-vehicle update against the
// horizon N, the centralized MIQP against the fleet size, and whole ticks against the fleet size.
// Per call they time every update themselves and report p50 / p99 / max (µs) as counters.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>

#include "controller/formation_controller.h"
#include "controller/mpc.h"
#include "controller/terminal_ingredients.h"
#include "tests/controller/scripted_harness.h"

namespace sc = skein::controller;
namespace st = skein::controller::testing;

namespace {

sc::VehicleTerminalIngredients ingredients(int horizon = 3) {
  sc::VehicleTerminalProblem p;
  p.horizon = horizon;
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
                                     const Eigen::VectorXd& x0, const Eigen::VectorXd& ref,
                                     int horizon = 3) {
  sc::VehicleMpcInput in;
  in.vehicle = vehicle;
  in.model.dims = 2;
  in.steps.assign(static_cast<size_t>(horizon), ing.models[0]);
  in.stage = ing.constraints;
  in.tightening = &ing.tightening;
  in.x0 = x0;
  in.Q = Eigen::MatrixXd::Identity(2, 2);
  in.R = 0.1 * Eigen::MatrixXd::Identity(2, 2);
  for (int t = 0; t < horizon; ++t) {
    in.p_ref.push_back(ref + st::vec2(1.2 * t, 0));
    in.u_ref.push_back(ref + st::vec2(1.2 * t, 0));
  }
  in.P = ing.cost.P[0];
  in.x_e = Eigen::VectorXd::Zero(4);
  in.x_e.head(2) = ref + st::vec2(1.2 * horizon, 0);
  // both within reach of the horizon, beside the straight path (active disjunctions, not blocking)
  in.obstacles = {
      obstacle(0, {{x0(0) + 3, x0(1) - 4}, {x0(0) + 5, x0(1) - 4}, {x0(0) + 4, x0(1) - 1.3}}),
      obstacle(1, st::square({x0(0) + 2.5, x0(1) + 1.6}, 1.0))};
  in.radius_m = 0.2;
  in.u_lb = Eigen::VectorXd::Constant(2 * horizon, -40);
  in.u_ub = Eigen::VectorXd::Constant(2 * horizon, 60);
  return in;
}

// The two neighbours of BM_VehicleMpcUpdate (the parent 1.5 m to the left, connected; another
// wingman 3.5 m to the right), over t = 0..N.
void add_neighbours(sc::VehicleMpcInput& in, int horizon) {
  for (int j : {0, 2}) {
    sc::MpcNeighbour nb;
    nb.vehicle = j;
    nb.connect = j == 0;
    const std::vector<double> margin = {0, 0.3, 0.55, 0.7};
    for (int t = 0; t <= horizon; ++t) {
      nb.margin_m.push_back(margin[static_cast<size_t>(std::min(t, 3))]);
      nb.p_m.push_back(st::vec2(1.0 * t, j == 0 ? 1.5 : -3.5));
    }
    in.neighbours.push_back(nb);
  }
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

void per_call_counters(benchmark::State& state, const std::vector<double>& us) {
  state.counters["p50_us"] = quantile(us, 0.5);
  state.counters["p99_us"] = quantile(us, 0.99);
  state.counters["max_us"] = quantile(us, 1.0);
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// One per-vehicle MPC update (build + solve, warm start from the previous solve's choices as the
// controller does) with the controller's solver settings, N = range(0): 2 neighbours (avoidance
// at every step, one connected), 2 obstacles beside the path, robust margins (0.3 m position
// disturbance, LQ tightening), the leader-less wingman of BM_VehicleMpcUpdate. The same problem
// every call: the spread of the per-call times is the machine, not the instance.
void BM_VehicleMpcUpdateController(benchmark::State& state) {
  const int horizon = static_cast<int>(state.range(0));
  auto ing = ingredients(horizon);
  sc::VehicleMpcInput in =
      vehicle_instance(ing, 1, st::state2(0, -1, 3, 0), st::vec2(0, -1), horizon);
  add_neighbours(in, horizon);
  const skein::solver::MiqpSettings settings = sc::default_mpc_solver_settings();
  auto solver = skein::solver::make_branch_and_bound_solver();
  std::vector<sc::DisjunctionChoice> warm;
  std::vector<double> us, build_us;
  int64_t nodes = 0, n = 0, max_nodes = 0;
  for (auto _ : state) {
    const double t0 = now_s();
    sc::MpcSolution s = sc::solve_vehicle_mpc(in, *solver, settings, warm, 0);
    // the first call of a run (cold caches, no warm start yet) is not in the per-call figures
    if (n > 0) {
      us.push_back(1e6 * (now_s() - t0));
      build_us.push_back(1e6 * s.build_time_s);
    }
    if (!skein::solver::has_solution(s.status)) state.SkipWithError("vehicle MPC not solved");
    nodes += s.nodes;
    max_nodes = std::max(max_nodes, s.nodes);
    ++n;
    benchmark::DoNotOptimize(s.U);
    state.counters["disjunctions"] = s.disjunctions;
    warm = s.choices;
  }
  state.counters["nodes"] =
      static_cast<double>(nodes) / static_cast<double>(std::max<int64_t>(n, 1));
  state.counters["max_nodes"] = static_cast<double>(max_nodes);
  state.counters["build_p50_us"] = quantile(build_us, 0.5);
  per_call_counters(state, us);
}
BENCHMARK(BM_VehicleMpcUpdateController)
    ->ArgName("N")
    ->Arg(3)
    ->Arg(5)
    ->Arg(10)
    ->Arg(15)
    ->Arg(20)
    ->Unit(benchmark::kMicrosecond);

void BM_VehicleMpcUpdate(benchmark::State& state) {
  auto ing = ingredients();
  sc::VehicleMpcInput in = vehicle_instance(ing, 1, st::state2(0, -1, 3, 0), st::vec2(0, -1));
  add_neighbours(in, 3);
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

// The centralized MIQP of BM_CentralizedMiqp with the controller's solver settings (dense node
// QPs, node limit range(1)): m = range(0) vehicles, N = 3, every pair avoiding, the chain
// connected. Label: the status; counter optimal = 1 if proven optimal. Stops at 20 vehicles: the
// column spans y = 0 … −(m − 1) and the workspace is y ≥ −20 (beyond, the instance is infeasible
// at the root), and from 10 vehicles no point is found within the node limit anyway.
void BM_CentralizedMiqpController(benchmark::State& state) {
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
  skein::solver::MiqpSettings settings = sc::default_mpc_solver_settings();
  if (state.range(1) > 0) settings.node_limit = state.range(1);
  auto solver = skein::solver::make_branch_and_bound_solver();
  std::vector<double> us;
  int64_t nodes = 0, n = 0, optimal = 1;
  for (auto _ : state) {
    const double t0 = now_s();
    sc::CentralizedSolution s = sc::solve_centralized_mpc(ci, *solver, settings);
    us.push_back(1e6 * (now_s() - t0));
    // no SkipWithError: where it stops (node limit without a point) is the figure
    state.SetLabel(skein::solver::to_string(s.status));
    if (s.status != skein::solver::MiqpStatus::optimal) optimal = 0;
    nodes += s.nodes;
    ++n;
    state.counters["disjunctions"] = s.disjunctions;
    state.counters["variables"] = 6.0 * m;
  }
  state.counters["nodes"] =
      static_cast<double>(nodes) / static_cast<double>(std::max<int64_t>(n, 1));
  state.counters["optimal"] = static_cast<double>(optimal);
  per_call_counters(state, us);
}
BENCHMARK(BM_CentralizedMiqpController)
    ->ArgNames({"vehicles", "node_limit"})
    ->Args({3, 2000})
    ->Args({5, 2000})
    ->Args({7, 2000})
    ->Args({10, 2000})
    ->Args({20, 2000})
    ->Args({7, 20000})
    ->Args({10, 20000})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Whole decentralized ticks against the fleet size: m = range(0) vehicles in lines of at most 10
// (groups in lanes 20 m apart, each flying 25 m past its own triangle, like fleet100), the update
// sequence "vehicle k of every group" (min(m, 10) entries, so m / 10 solves per tick from m = 10),
// paper settings (N = 3, nominal), the controller's solver. One period of warm-up (the terminal
// ingredients of every vehicle) is not timed; then 40 ticks are. Counters: the per-vehicle update
// (build + solve, from the solve records) and the whole tick (on_tick, wall), p50 / p99 / max.
void BM_FleetTick(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  const int per_group = std::min(m, 10);
  const int groups = (m + per_group - 1) / per_group;
  sc::ControllerConfig cfg = st::paper_config(m);
  cfg.solver = sc::default_mpc_solver_settings();
  std::vector<std::vector<int>> entries(static_cast<size_t>(per_group));
  std::vector<Eigen::VectorXd> x0(static_cast<size_t>(m));
  std::vector<sc::ObstacleSpec> obstacles;
  for (int g = 0; g < groups; ++g) {
    std::vector<int> members;
    const double y = 20.0 * g;
    for (int k = 0; k < per_group && g * per_group + k < m; ++k) {
      const int i = g * per_group + k;
      members.push_back(i);
      entries[static_cast<size_t>(k)].push_back(i);
      x0[static_cast<size_t>(i)] = st::state2(0, y - 1.0 * k);
    }
    const int size = static_cast<int>(members.size());
    cfg.groups.push_back(st::line_group("g" + std::to_string(g), members, st::vec2(25, y), 1.0));
    obstacles.push_back(
        st::polygon_obstacle("triangle" + std::to_string(g),
                             {{10, y - 3.0 - size}, {14, y - 3.0 - size}, {12, y + 1.5}}));
  }
  cfg.update_sequence = sc::UpdateSequence(entries, m);
  cfg.limits.workspace_lo_m = st::vec2(-20, -30);
  cfg.limits.workspace_hi_m = st::vec2(40, 20.0 * groups + 10);
  auto veh = st::paper_vehicles(m);
  std::vector<double> update_us, tick_us;
  int64_t solves = 0, ticks = 0, not_optimal = 0;
  while (state.KeepRunningBatch(1)) {
    state.PauseTiming();
    sc::FormationController c(cfg, veh, obstacles, nullptr);
    st::LinearFleet fleet(veh[0].model, cfg.tick_s, x0);
    int64_t k = 0;
    for (; k < per_group; ++k) fleet.step(c, k, {});  // warm-up: every vehicle solves once
    state.ResumeTiming();
    for (int64_t j = 0; j < 40; ++j, ++k) {
      const double t0 = now_s();
      sc::TickOutput out = fleet.step(c, k, {});
      tick_us.push_back(1e6 * (now_s() - t0));
      for (const auto& s : out.solves) {
        update_us.push_back(1e6 * (s.solve_time_s + s.build_time_s));
        not_optimal += s.status != skein::solver::MiqpStatus::optimal;
      }
      solves += static_cast<int64_t>(out.solves.size());
      ++ticks;
    }
  }
  state.counters["solves_per_tick"] =
      static_cast<double>(solves) / static_cast<double>(std::max<int64_t>(ticks, 1));
  state.counters["update_p50_us"] = quantile(update_us, 0.5);
  state.counters["update_p99_us"] = quantile(update_us, 0.99);
  state.counters["update_max_us"] = quantile(update_us, 1.0);
  state.counters["tick_p50_us"] = quantile(tick_us, 0.5);
  state.counters["tick_p99_us"] = quantile(tick_us, 0.99);
  state.counters["tick_max_us"] = quantile(tick_us, 1.0);
  state.counters["not_optimal"] = static_cast<double>(not_optimal);
}
BENCHMARK(BM_FleetTick)
    ->ArgName("vehicles")
    ->Arg(3)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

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
