// Seed sweeps for the slow tests (case3_sweep_slow_test.cc, cases_sweep_slow_test.cc): run
// seeds [1, n] of one scenario file and variant on up to 2 threads, Bullet physics and FCL as in
// `skein run`, and keep per seed what the population claims are about (collisions, crashes,
// infeasible solves, targets and their reach times). `skein sweep` (docs/sweep.md) is the
// command-line equivalent.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/scenario.h"

namespace skein::cosim::testing {

struct SeedResult {
  int seed = 0;
  long long infeasible = 0, collisions = 0;
  long long crashes = 0;          // vehicles that hit something in the solid world
  bool targets = false;           // every success target reached
  std::vector<double> reached_s;  // per target, -1 = not reached
};

// Seeds [1, n] of `file` (a path under the repository's scenarios/) and `variant` ("" = the file
// as it is), with `overrides` (--set semantics) on every run. The simulations are independent: the
// result of each does not depend on the threads.
inline std::vector<SeedResult> sweep_seeds(const std::filesystem::path& file,
                                           const std::string& variant, int n,
                                           const std::vector<std::string>& overrides = {}) {
  std::vector<SeedResult> out(static_cast<size_t>(n));
  std::atomic<int> next{1};
  auto work = [&] {
    for (int seed = next++; seed <= n; seed = next++) {
      LoadOptions lo;
      lo.variant = variant;
      lo.seed = static_cast<uint64_t>(seed);
      lo.overrides = overrides;
      Scenario s = load_scenario(file, lo);
      CoSimulation sim(s);
      RunMetrics m = sim.run();
      SeedResult r;
      r.seed = seed;
      r.infeasible = m.infeasible_solves;
      r.collisions = m.collisions;
      r.crashes = static_cast<long long>(m.crashes.size());
      r.targets = m.all_targets_reached;
      for (const auto& t : m.targets) r.reached_s.push_back(t.reached_s.value_or(-1.0));
      out[static_cast<size_t>(seed - 1)] = r;
    }
  };
  const unsigned threads = std::max(1u, std::min(2u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned k = 0; k < threads; ++k) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  return out;
}

// Latest reach time of target k over the runs that reached it (0 if none did).
inline double latest_reach_s(const std::vector<SeedResult>& runs, size_t k) {
  double t = 0.0;
  for (const auto& r : runs)
    if (k < r.reached_s.size()) t = std::max(t, r.reached_s[k]);
  return t;
}

}  // namespace skein::cosim::testing
