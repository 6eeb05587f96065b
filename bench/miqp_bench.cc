// MIQP solve times on MPC-like instances (docs/benchmarks/miqp.md).
//
//   bench_miqp [--instances K] [--repeat R] [--no-bonmin] [--node-qp clp|dense]
//              [--horizons N1,N2,... [--dim 2|3]]
//
// --horizons replaces the four default scenes by one scene per horizon (same family: 2 obstacles,
// 2 neighbours; planar unless --dim 3), K instances each for N ≤ 5 (median of R repeats) and K/2
// from N = 10 (one solve each), seeds as the default scenes for N = 3 and 10, else 100 + N.
//
// Scenes (tests/controller/miqp_support.h): 2 obstacles and 2 neighbours in range, N = 3 and
// N = 10, planar (the paper's cases) and 3D; each instance solved cold R times, the per-instance
// time is the median of the R (so a preemption by another process does not count), then
// median / p90 / p99 / max over the instances. Both thread CPU time (what one core spends) and
// wall time are reported. Then the branch-and-bound against Bonmin on the 200-instance test
// campaign: identical objectives (1e-6 relative) and the ratio of median times. --node-qp picks
// the branch-and-bound's node QP backend (MiqpSettings::node_qp, default clp; see
// docs/benchmarks/solver.md for the dense one).
//
// The benchmark binary is built from this one file, so the instance generator is compiled in
// from the test support file rather than linked.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "controller/solver/bonmin/bonmin_solver.h"
#include "controller/solver/miqp.h"
#include "tests/solver/miqp_support.h"

namespace {

using namespace skein;

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Timed {
  solver::MiqpResult result;
  double cpu_s = 0.0, wall_s = 0.0;
};

Timed timed_solve(solver::MiqpSolver& solver, const solver::MiqpProblem& p, int repeat,
                  const solver::MiqpSettings& settings, const std::vector<int>& warm = {}) {
  std::vector<double> cpu, wall;
  Timed t;
  for (int r = 0; r < repeat; ++r) {
    const double c0 = thread_cpu_s(), w0 = wall_s();
    t.result = solver.solve(p, settings, warm);
    cpu.push_back(thread_cpu_s() - c0);
    wall.push_back(wall_s() - w0);
  }
  std::sort(cpu.begin(), cpu.end());
  std::sort(wall.begin(), wall.end());
  t.cpu_s = cpu[cpu.size() / 2];
  t.wall_s = wall[wall.size() / 2];
  return t;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

void print_row(const char* name, const std::vector<double>& cpu, const std::vector<double>& wall,
               const std::vector<double>& nodes, int non_optimal) {
  std::printf("%-28s %5zu %8.3f %8.3f %8.3f %8.3f | %8.3f %8.3f | %5.0f %5.0f %6.0f | %d\n", name,
              cpu.size(), 1e3 * quantile(cpu, 0.5), 1e3 * quantile(cpu, 0.9),
              1e3 * quantile(cpu, 0.99), 1e3 * quantile(cpu, 1.0), 1e3 * quantile(wall, 0.5),
              1e3 * quantile(wall, 0.99), quantile(nodes, 0.5), quantile(nodes, 0.99),
              quantile(nodes, 1.0), non_optimal);
}

void scene(const char* name, int dim, int horizon, int instances, int repeat, uint64_t seed,
           const solver::MiqpSettings& settings) {
  std::mt19937_64 rng(seed);
  auto bnb = solver::make_branch_and_bound_solver();
  std::vector<double> cpu, wall, nodes, warm_cpu, warm_wall, warm_nodes;
  int non_optimal = 0;
  for (int i = 0; i < instances; ++i) {
    skein::solver::testing::InstanceOptions o;
    o.dim = dim;
    o.horizon = horizon;
    o.obstacles = 2;
    o.neighbours = 2;
    const solver::MiqpProblem p = skein::solver::testing::make_mpc_instance(rng, o);
    const Timed t = timed_solve(*bnb, p, repeat, settings);
    cpu.push_back(t.cpu_s);
    wall.push_back(t.wall_s);
    nodes.push_back(static_cast<double>(t.result.nodes));
    if (t.result.status != solver::MiqpStatus::optimal) {
      ++non_optimal;
      continue;
    }
    const Timed w = timed_solve(*bnb, p, repeat, settings, t.result.chosen);
    warm_cpu.push_back(w.cpu_s);
    warm_wall.push_back(w.wall_s);
    warm_nodes.push_back(static_cast<double>(w.result.nodes));
  }
  print_row(name, cpu, wall, nodes, non_optimal);
  const std::string warm_name = std::string(name) + " +warm(opt)";
  print_row(warm_name.c_str(), warm_cpu, warm_wall, warm_nodes, 0);
}

}  // namespace

int main(int argc, char** argv) {
  int instances = 200, repeat = 3;
  bool bonmin = true;
  solver::MiqpSettings settings;
  std::vector<int> horizons;
  int dim = 2;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--instances") && i + 1 < argc)
      instances = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc)
      repeat = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-bonmin"))
      bonmin = false;
    else if (!std::strcmp(argv[i], "--dim") && i + 1 < argc)
      dim = std::atoi(argv[++i]) == 3 ? 3 : 2;
    else if (!std::strcmp(argv[i], "--horizons") && i + 1 < argc) {
      const std::string list = argv[++i];
      size_t pos = 0;
      while (pos < list.size()) {
        const size_t comma = list.find(',', pos);
        const int n = std::atoi(list.substr(pos, comma - pos).c_str());
        if (n >= 1) horizons.push_back(n);
        if (comma == std::string::npos) break;
        pos = comma + 1;
      }
    } else if (!std::strcmp(argv[i], "--node-qp") && i + 1 < argc &&
               !std::strcmp(argv[i + 1], "dense")) {
      settings.node_qp = solver::NodeQpBackend::dense;
      ++i;
    } else if (!std::strcmp(argv[i], "--node-qp") && i + 1 < argc &&
               !std::strcmp(argv[i + 1], "clp")) {
      settings.node_qp = solver::NodeQpBackend::clp;
      ++i;
    } else {
      std::fprintf(stderr,
                   "usage: %s [--instances K] [--repeat R] [--no-bonmin] [--node-qp clp|dense] "
                   "[--horizons N1,N2,... [--dim 2|3]]\n",
                   argv[0]);
      return 2;
    }
  }
  std::printf(
      "branch-and-bound (%s node QPs), cold solves (per instance: median of %d repeats), "
      "times in ms\n",
      settings.node_qp == solver::NodeQpBackend::dense ? "dense" : "clp", repeat);
  std::printf("%-28s %5s %8s %8s %8s %8s | %8s %8s | %5s %5s %6s | %s\n", "scene", "inst",
              "cpu p50", "cpu p90", "cpu p99", "cpu max", "wall p50", "wall p99", "nodes", "p99",
              "max", "non-optimal");
  if (!horizons.empty()) {
    for (int n : horizons) {
      const uint64_t seed = n == 3 ? (dim == 2 ? 1 : 2) : n == 10 ? (dim == 2 ? 3 : 4) : 100 + n;
      const std::string name = std::to_string(dim) + "D N=" + std::to_string(n) + " 2 obst 2 nbrs";
      scene(name.c_str(), dim, n, n <= 5 ? instances : instances / 2, n <= 5 ? repeat : 1, seed,
            settings);
      std::fflush(stdout);
    }
    return 0;
  }
  scene("2D N=3 2 obst 2 nbrs", 2, 3, instances, repeat, 1, settings);
  scene("3D N=3 2 obst 2 nbrs", 3, 3, instances, repeat, 2, settings);
  scene("2D N=10 2 obst 2 nbrs", 2, 10, instances / 2, 1, 3, settings);
  scene("3D N=10 2 obst 2 nbrs", 3, 10, instances / 2, 1, 4, settings);
  if (!bonmin || !solver::bonmin_available()) return 0;

  // the test campaign (same seed as tests/controller/miqp_test.cc)
  std::mt19937_64 rng(20110101);
  auto bnb = solver::make_branch_and_bound_solver();
  auto bon = solver::make_bonmin_solver();
  std::vector<double> tb, tm;
  int same = 0, both_infeasible = 0, differ = 0;
  for (int i = 0; i < 200; ++i) {
    const solver::MiqpProblem p = skein::solver::testing::campaign_instance(rng);
    const Timed a = timed_solve(*bnb, p, repeat, settings);
    const Timed b = timed_solve(*bon, p, 1, settings);
    tb.push_back(a.cpu_s);
    tm.push_back(b.cpu_s);
    if (a.result.status == solver::MiqpStatus::infeasible &&
        b.result.status == solver::MiqpStatus::infeasible) {
      ++both_infeasible;
    } else if (a.result.status == solver::MiqpStatus::optimal &&
               b.result.status == solver::MiqpStatus::optimal &&
               std::abs(a.result.objective - b.result.objective) <=
                   1e-6 * std::max(1.0, std::abs(b.result.objective))) {
      ++same;
    } else {
      ++differ;
    }
  }
  std::printf("\nagainst Bonmin (B-OA) on the 200-instance test campaign (cpu ms):\n");
  std::printf(
      "  branch-and-bound median %.3f p99 %.3f | bonmin median %.3f p99 %.3f | "
      "ratio of medians %.0fx\n",
      1e3 * quantile(tb, 0.5), 1e3 * quantile(tb, 0.99), 1e3 * quantile(tm, 0.5),
      1e3 * quantile(tm, 0.99), quantile(tm, 0.5) / quantile(tb, 0.5));
  std::printf("  identical objective (1e-6 rel) %d, both infeasible %d, different %d\n", same,
              both_infeasible, differ);
  return 0;
}
