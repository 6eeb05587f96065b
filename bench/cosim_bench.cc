// End-to-end real-time factor of the co-simulation, headless (no video, no figure): Bullet at the
// scenario's physics rate, FCL ground truth every physics step, the MPC on its ticks, logging.
// Not a Google Benchmark loop (one run is seconds long): each scenario is run `repeats` times and
// the median wall time is reported (docs/benchmarks/cosim.md).
//
//   build/bench/bench_cosim [--repeats N] [SCENARIO[:VARIANT] ...]
// Default scenarios: scenarios/case2.yaml (5 vehicles, 400 Hz) and scenarios/fleet10.yaml
// (10 vehicles). Targets: >= 20x real time for case 2, >= 10x for 10 vehicles, on one core.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/scenario.h"

using namespace skein::cosim;

int main(int argc, char** argv) {
  int repeats = 3;
  std::vector<std::string> specs;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else {
      specs.push_back(argv[i]);
    }
  }
  const std::string root = SKEIN_SOURCE_DIR;
  if (specs.empty()) specs = {root + "/scenarios/case2.yaml", root + "/scenarios/fleet10.yaml"};

  std::printf("%-22s %8s %8s %7s %10s %10s %9s %9s %9s %7s %6s\n", "scenario", "vehicles", "rate_Hz", "sim_s",
              "wall_med_s", "rtf_median", "rtf_min", "rtf_cpu", "solve_med", "solves", "coll");
  for (const auto& spec : specs) {
    auto colon = spec.rfind(':');
    LoadOptions lo;
    std::string file = spec;
    if (colon != std::string::npos && colon > 1) {
      file = spec.substr(0, colon);
      lo.variant = spec.substr(colon + 1);
    }
    Scenario sc;
    try {
      sc = load_scenario(file, lo);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_cosim: %s\n", e.what());
      return 2;
    }
    std::vector<double> walls, rtfs, cpu_rtfs;
    RunMetrics last;
    for (int r = 0; r < repeats; ++r) {
      CoSimulation sim(sc);
      last = sim.run();
      walls.push_back(last.wall_time_s);
      rtfs.push_back(last.real_time_factor);
      cpu_rtfs.push_back(last.real_time_factor_cpu);
    }
    std::sort(walls.begin(), walls.end());
    std::sort(rtfs.begin(), rtfs.end());
    std::sort(cpu_rtfs.begin(), cpu_rtfs.end());
    const double wall_med = walls[walls.size() / 2];
    std::printf("%-22s %8zu %8.0f %7.1f %10.3f %10.1f %9.1f %9.1f %7.3fms %7lld %6lld\n",
                (sc.name + (sc.variant.empty() ? "" : ":" + sc.variant)).c_str(), sc.vehicles.size(),
                1.0 / sc.physics_step_s, sc.duration_s, wall_med, sc.duration_s / wall_med, rtfs.front(),
                cpu_rtfs[cpu_rtfs.size() / 2],
                1e3 * last.solve_time_median_s, static_cast<long long>(last.solves),
                static_cast<long long>(last.collisions));
  }
  return 0;
}
