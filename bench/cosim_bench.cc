// End-to-end real-time factor of the co-simulation, headless (no video, no figure): Bullet at the
// scenario's physics rate, FCL ground truth every physics step, the MPC on its ticks, logging.
// Not a Google Benchmark loop (one run is seconds long): each scenario is run `repeats` times and
// the median wall time is reported (docs/benchmarks/cosim.md, docs/benchmarks/scale.md).
//
//   build/bench/bench_cosim [--repeats N] [--threads 1,2] [--split] [SCENARIO[:VARIANT] ...]
// Default scenarios: scenarios/case2.yaml (5 vehicles, 400 Hz) and scenarios/fleet10.yaml
// (10 vehicles). Targets: >= 20x real time for case 2, >= 10x for 10 vehicles, on one core;
// scenarios/fleet100.yaml: >= 5x on one thread, >= 9x with 2 threads on 2 cores.
//
// --threads: one row per solve-thread count (ControllerConfig::threads; the trajectory is the
// same for every count, the hash column shows it).
// --split: one extra, instrumented run per scenario (one thread) that splits the wall time:
//   mpc      the ticks' extra time: steps that start a tick (controller + logging of its output)
//            minus the median of the other steps;
//   ground   the FCL ground truth, measured by a replica geometry::GroundTruth with the run's own
//            options fed the same poses every step (the run's own instance is inside cosim.cc);
//   physics  the rest of the non-tick steps: Bullet, autopilots, wind, logging, metrics.
// The instrumentation (per-step clocks, the replica, a snapshot per step for the poses) makes that
// run slower; its fractions, not its RTF, are reported.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/scenario.h"
#include "geometry/ground_truth.h"

using namespace skein::cosim;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Split {
  double total_s = 0.0, mpc_s = 0.0, ground_s = 0.0, physics_s = 0.0;
};

Split split_run(const Scenario& sc) {
  // the replica ground truth: the options cosim.cc gives its own (cosim/cosim.cc, Impl::Impl)
  std::vector<skein::geometry::ConvexPolytope> obstacles;
  for (const auto& o : sc.obstacles) obstacles.push_back(*o.polytope_W);
  std::vector<skein::geometry::VehicleShape> shapes;
  for (const auto& v : sc.vehicles) {
    skein::geometry::VehicleShape s;
    s.radius_m = v.radius_m;
    shapes.push_back(s);
  }
  skein::geometry::GroundTruthOptions go;
  go.clearance_cutoff_m = std::max(1.0, 2 * sc.controller.d_safe_m);
  skein::geometry::GroundTruth gt(obstacles, shapes, go);

  CoSimulation sim(sc);
  std::vector<double> tick_steps, other_steps;
  double ground = 0.0;
  int64_t k = 0;
  const auto t_all = std::chrono::steady_clock::now();
  double stepping = 0.0;
  for (;;) {
    const bool tick = k % sc.steps_per_tick == 0;
    const auto t0 = std::chrono::steady_clock::now();
    const bool more = sim.step();
    const double dt = seconds_since(t0);
    stepping += dt;
    (tick ? tick_steps : other_steps).push_back(dt);
    ++k;
    // the same poses through the replica (outside the step's clock)
    skein::geometry::VehiclePoses poses;
    for (const auto& v : sim.snapshot().vehicles) poses.positions_W_m.push_back(v.pose.p_WB_m);
    const auto t1 = std::chrono::steady_clock::now();
    gt.step(k, sim.time_s(), poses, sc.physics_step_s);
    ground += seconds_since(t1);
    if (!more) break;
  }
  (void)t_all;
  Split s;
  s.total_s = stepping;
  const double base = median(other_steps);
  double tick_total = 0.0;
  for (double t : tick_steps) tick_total += t;
  s.mpc_s = std::max(0.0, tick_total - base * static_cast<double>(tick_steps.size()));
  s.ground_s = ground;
  s.physics_s = std::max(0.0, stepping - s.mpc_s - s.ground_s);
  return s;
}

std::vector<int> parse_list(const char* s) {
  std::vector<int> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, ',');) out.push_back(std::max(1, std::atoi(x.c_str())));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  bool split = false;
  std::vector<int> threads{1};
  std::vector<std::string> specs;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
      threads = parse_list(argv[++i]);
    } else if (std::strcmp(argv[i], "--split") == 0) {
      split = true;
    } else {
      specs.push_back(argv[i]);
    }
  }
  const std::string root = SKEIN_SOURCE_DIR;
  if (specs.empty()) specs = {root + "/scenarios/case2.yaml", root + "/scenarios/fleet10.yaml"};

  std::printf("%-22s %8s %7s %8s %7s %10s %10s %9s %9s %9s %7s %6s %s\n", "scenario", "vehicles",
              "threads", "rate_Hz", "sim_s", "wall_med_s", "rtf_median", "rtf_min", "rtf_cpu",
              "solve_med", "solves", "coll", "hash");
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
    for (int th : threads) {
      sc.controller.threads = th;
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
      const double wall_med = walls[walls.size() / 2];
      std::printf("%-22s %8zu %7d %8.0f %7.1f %10.3f %10.1f %9.1f %9.1f %7.3fms %7lld %6lld %s\n",
                  (sc.name + (sc.variant.empty() ? "" : ":" + sc.variant)).c_str(),
                  sc.vehicles.size(), th, 1.0 / sc.physics_step_s, sc.duration_s, wall_med,
                  sc.duration_s / wall_med, rtfs.front(), median(cpu_rtfs),
                  1e3 * last.solve_time_median_s, static_cast<long long>(last.solves),
                  static_cast<long long>(last.collisions), last.trajectory_hash.c_str());
      std::fflush(stdout);
    }
    if (split) {
      sc.controller.threads = 1;
      const Split s = split_run(sc);
      const double tot = s.mpc_s + s.ground_s + s.physics_s;
      std::printf(
          "  split (instrumented run, 1 thread, %.2f s stepping): mpc %.2f s (%.0f%%), ground "
          "truth %.2f s "
          "(%.0f%%), physics+rest %.2f s (%.0f%%)\n",
          s.total_s, s.mpc_s, 100 * s.mpc_s / tot, s.ground_s, 100 * s.ground_s / tot, s.physics_s,
          100 * s.physics_s / tot);
      std::fflush(stdout);
    }
  }
  return 0;
}
