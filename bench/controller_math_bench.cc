// Time to build one vehicle's terminal ingredients: periodic-LQ terminal cost, robust terminal
// set (Gilbert-Tan + Clp) and the tightened constraints over the horizon.
//   build-ctrl/bench/bench_controller_math --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "controller/terminal_ingredients.h"

namespace {

using namespace skein::controller;

VehicleTerminalProblem problem(int dims, int horizon, double w_bar_m, double a_max) {
  VehicleTerminalProblem p;
  p.model = AutopilotModel{4.0, 3.0, dims};
  p.limits.v_max_mps = 5.0;
  p.limits.a_max_mps2 = a_max;
  p.limits.workspace_lo_m = Eigen::VectorXd::Constant(dims, -10.0);
  p.limits.workspace_hi_m = Eigen::VectorXd::Constant(dims, 60.0);
  p.prediction_steps_s = {0.3};
  p.Q = Eigen::MatrixXd::Identity(2 * dims, 2 * dims);
  p.R = 0.1 * Eigen::MatrixXd::Identity(dims, dims);
  p.target_m = Eigen::VectorXd::Constant(dims, 25.0);
  p.disturbance = position_disturbance(dims, w_bar_m);
  p.horizon = horizon;
  return p;
}

// args: dims, horizon, w_bar in cm
void BM_BuildVehicleTerminal(benchmark::State& state) {
  const int dims = static_cast<int>(state.range(0));
  const int N = static_cast<int>(state.range(1));
  const double w = state.range(2) / 100.0;
  const VehicleTerminalProblem p = problem(dims, N, w, 10.0);
  int facets = 0, index = 0, lps = 0;
  for (auto _ : state) {
    VehicleTerminalIngredients out = build_vehicle_terminal(p);
    facets = static_cast<int>(out.terminal_set.set.A.rows());
    index = out.terminal_set.determinedness_index;
    lps = out.terminal_set.lp_solves;
    benchmark::DoNotOptimize(out);
  }
  state.counters["facets"] = facets;
  state.counters["index"] = index;
  state.counters["lps"] = lps;
}
BENCHMARK(BM_BuildVehicleTerminal)
    ->Args({2, 3, 30})
    ->Args({2, 10, 30})
    ->Args({3, 3, 30})
    ->Args({3, 10, 30})
    ->Args({2, 3, 0})
    ->Args({2, 10, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
