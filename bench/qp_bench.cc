// Node QP times: the dense Goldfarb–Idnani QP (controller/solver/qp_dense.h) against Clp, and the
// branch-and-bound with either backend (docs/benchmarks/solver.md).
//
//   nice -n 0 bench_qp --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Instances: the MPC-shaped MIQPs of tests/solver/miqp_support.h with 2 obstacles and 2
// neighbours, planar, N = 3 (n = 6 variables) and N = 10 (n = 20). For each of 20 instances two
// node QPs: the root (no alternative rows) and the optimal leaf (the optimum's alternatives
// switched on: the most rows a node has). Each iteration solves the next of the 40 from cold
// (dense: state discarded; Clp: it always starts from the slack basis), so the time per
// iteration is the mean node QP time over that mix. Setup (the dense QP's Cholesky and row copy,
// Clp's model load) is measured apart: it is paid once per MIQP. The MIQP benchmarks solve the
// 20 instances round-robin; their per-node time (time / nodes) includes the dense warm starts.
#include <benchmark/benchmark.h>

#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "controller/solver/miqp.h"
#include "controller/solver/qp_clp.h"
#include "controller/solver/qp_dense.h"
#include "tests/solver/miqp_support.h"

namespace {

using namespace skein::solver;

struct Case {
  MiqpProblem problem;
  std::vector<int> chosen;  // the MIQP optimum's alternatives
};

const std::vector<Case>& cases(int horizon) {
  static std::vector<Case> c3, c10;  // built once per process (benchmark data, not state)
  std::vector<Case>& c = horizon == 3 ? c3 : c10;
  if (!c.empty()) return c;
  std::mt19937_64 rng(horizon == 3 ? 1 : 3);
  auto bnb = make_branch_and_bound_solver();
  while (c.size() < 20) {
    testing::InstanceOptions o;
    o.dim = 2;
    o.horizon = horizon;
    o.obstacles = 2;
    o.neighbours = 2;
    Case k{testing::make_mpc_instance(rng, o), {}};
    const MiqpResult r = bnb->solve(k.problem);
    if (r.status != MiqpStatus::optimal) continue;
    k.chosen = r.chosen;
    c.push_back(std::move(k));
  }
  return c;
}

template <class Backend>
void switch_on(Backend& qp, const std::vector<int>& chosen) {
  for (size_t d = 0; d < chosen.size(); ++d)
    qp.set_alternative(static_cast<int>(d), chosen[d], true);
}

// Root and leaf of each instance, each its own prepared backend object.
template <class Backend>
void node_qp(benchmark::State& state, int horizon) {
  const std::vector<Case>& cs = cases(horizon);
  std::vector<std::unique_ptr<Backend>> qps;
  for (const Case& k : cs) {
    qps.push_back(std::make_unique<Backend>(k.problem, 1e-9));
    qps.push_back(std::make_unique<Backend>(k.problem, 1e-9));
    switch_on(*qps.back(), k.chosen);
  }
  Eigen::VectorXd z;
  double J = 0.0;
  size_t i = 0;
  int64_t failures = 0;
  for (auto _ : state) {
    Backend& qp = *qps[i];
    if constexpr (std::is_same_v<Backend, DenseNodeQp>) qp.discard_state();
    failures += qp.solve(z, J) != QpStatus::optimal;
    benchmark::DoNotOptimize(J);
    i = (i + 1) % qps.size();
  }
  state.counters["variables"] = static_cast<double>(cs.front().problem.f.size());
  state.counters["not_optimal"] = static_cast<double>(failures);
}

template <class Backend>
void setup(benchmark::State& state, int horizon) {
  const std::vector<Case>& cs = cases(horizon);
  size_t i = 0;
  for (auto _ : state) {
    Backend qp(cs[i].problem, 1e-9);
    benchmark::DoNotOptimize(&qp);
    i = (i + 1) % cs.size();
  }
}

void miqp(benchmark::State& state, int horizon, NodeQpBackend backend) {
  const std::vector<Case>& cs = cases(horizon);
  auto bnb = make_branch_and_bound_solver();
  MiqpSettings s;
  s.node_qp = backend;
  size_t i = 0;
  int64_t nodes = 0, fallbacks = 0, solves = 0;
  for (auto _ : state) {
    const MiqpResult r = bnb->solve(cs[i].problem, s);
    nodes += r.nodes;
    fallbacks += r.node_qp_fallbacks;
    ++solves;
    benchmark::DoNotOptimize(r.objective);
    i = (i + 1) % cs.size();
  }
  state.counters["nodes_per_solve"] = static_cast<double>(nodes) / static_cast<double>(solves);
  state.counters["time_per_node"] = benchmark::Counter(
      static_cast<double>(nodes), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["fallbacks"] = static_cast<double>(fallbacks);
}

// The N = 10 tail: the instance with the most nodes among bench_miqp's 100 planar N = 10 ones
// (same seed and options), solved repeatedly; counters say what the tree looks like.
void BM_MiqpDense_N10Worst(benchmark::State& state) {
  std::mt19937_64 rng(3);
  auto bnb = make_branch_and_bound_solver();
  MiqpSettings s;
  s.node_qp = NodeQpBackend::dense;
  MiqpProblem worst;
  MiqpResult worst_r;
  int worst_index = -1;
  for (int i = 0; i < 100; ++i) {
    testing::InstanceOptions o;
    o.dim = 2;
    o.horizon = 10;
    o.obstacles = 2;
    o.neighbours = 2;
    MiqpProblem p = testing::make_mpc_instance(rng, o);
    const MiqpResult r = bnb->solve(p, s);
    if (worst_index < 0 || r.nodes > worst_r.nodes) {
      worst = std::move(p);
      worst_r = r;
      worst_index = i;
    }
  }
  // the root relaxation, and how many disjunctions it violates
  DenseNodeQp root(worst, 1e-9);
  Eigen::VectorXd z;
  double J_root = 0.0;
  root.solve(z, J_root);
  int violated = 0;
  for (const Disjunction& d : worst.disjunctions) {
    double least = std::numeric_limits<double>::infinity();
    for (const LinearRows& a : d.alternatives) least = std::min(least, (a.A * z - a.b).maxCoeff());
    violated += least > 1e-7;
  }
  int fixed_at_optimum = 0;
  for (size_t d = 0; d < worst.disjunctions.size(); ++d) {
    const LinearRows& a = worst.disjunctions[d].alternatives[worst_r.chosen[d]];
    fixed_at_optimum += (a.A * worst_r.z - a.b).maxCoeff() > -1e-7;  // an alternative active at z
  }
  // warm-started with the optimum's own choices: what is left is the optimality proof
  const MiqpResult warm = bnb->solve(worst, s, worst_r.chosen);
  state.counters["nodes_warm_with_optimum"] = static_cast<double>(warm.nodes);
  int64_t nodes = 0;
  for (auto _ : state) {
    const MiqpResult r = bnb->solve(worst, s);
    nodes = r.nodes;
    benchmark::DoNotOptimize(r.objective);
  }
  state.counters["instance"] = worst_index;
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["J_root"] = J_root;
  state.counters["J_opt"] = worst_r.objective;
  state.counters["root_violated_disjunctions"] = violated;
  state.counters["active_alternatives_at_opt"] = fixed_at_optimum;
  state.counters["disjunctions"] = static_cast<double>(worst.disjunctions.size());
}

void BM_NodeQpDense_N3(benchmark::State& s) { node_qp<DenseNodeQp>(s, 3); }
void BM_NodeQpClp_N3(benchmark::State& s) { node_qp<ClpNodeQp>(s, 3); }
void BM_NodeQpDense_N10(benchmark::State& s) { node_qp<DenseNodeQp>(s, 10); }
void BM_NodeQpClp_N10(benchmark::State& s) { node_qp<ClpNodeQp>(s, 10); }
void BM_SetupDense_N3(benchmark::State& s) { setup<DenseNodeQp>(s, 3); }
void BM_SetupClp_N3(benchmark::State& s) { setup<ClpNodeQp>(s, 3); }
void BM_SetupDense_N10(benchmark::State& s) { setup<DenseNodeQp>(s, 10); }
void BM_SetupClp_N10(benchmark::State& s) { setup<ClpNodeQp>(s, 10); }
void BM_MiqpDense_N3(benchmark::State& s) { miqp(s, 3, NodeQpBackend::dense); }
void BM_MiqpClp_N3(benchmark::State& s) { miqp(s, 3, NodeQpBackend::clp); }
void BM_MiqpDense_N10(benchmark::State& s) { miqp(s, 10, NodeQpBackend::dense); }
void BM_MiqpClp_N10(benchmark::State& s) { miqp(s, 10, NodeQpBackend::clp); }

BENCHMARK(BM_NodeQpDense_N3);
BENCHMARK(BM_NodeQpClp_N3);
BENCHMARK(BM_NodeQpDense_N10);
BENCHMARK(BM_NodeQpClp_N10);
BENCHMARK(BM_SetupDense_N3);
BENCHMARK(BM_SetupClp_N3);
BENCHMARK(BM_SetupDense_N10);
BENCHMARK(BM_SetupClp_N10);
BENCHMARK(BM_MiqpDense_N3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MiqpClp_N3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MiqpDense_N10)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MiqpClp_N10)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MiqpDense_N10Worst)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
