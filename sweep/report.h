// A sweep's report (docs/sweep.md), written from the records alone (so it can be rebuilt at any
// time and is the same whatever engine or worker count produced them):
//   sweep.csv          one row per run: id, variant, grid values, seed, status, then every field of
//                      the run's summary.json that the run determines (flattened, dotted names):
//                      two sweeps of the same definition give byte-identical files
//   sweep_timing.csv   the fields that measure the machine, not the run (wall/CPU time, real-time
//                      factor, solve times), kept apart so sweep.csv stays comparable
//   sweep.md           per variant and grid point: runs; runs with a collision, an infeasible
//                      solve, a missed target (count, rate, 95 % Wilson interval); clearance
//                      min / p1 / median; time to each target; real-time factor
//   clearance_cdf.png, target_time_cdf.png, rates_<grid key>.png (numeric grid axes)
//   sweep_report.json  sweep.md's groups, counts and Wilson intervals, and the per-run values of
//                      the distributions, as numbers: what `skein view SWEEP` draws (view/)
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "sweep/spec.h"
#include "sweep/store.h"

namespace skein::sweep {

// The Wilson score interval of k successes in n trials at z (95 %: 1.959963984540054); {0, 1}
// for n = 0.
std::pair<double, double> wilson_interval(long k, long n, double z = 1.959963984540054);

struct ReportInfo {
  int total_runs = 0;    // in the definition
  double wall_s = 0.0;   // of this invocation (0 = not stated)
  bool partial = false;  // interrupted: the tables hold the finished runs only
  std::string engine;    // e.g. "local, 2 jobs" or "MPI, 3 ranks"
};

// Writes the files above into spec.out_dir; records in run-index order. Returns sweep.md's text.
// Plots are skipped (and said so in sweep.md) when spec.plots is false or the renderer fails.
std::string write_report(const SweepSpec& spec, const std::vector<RunRecord>& records,
                         const ReportInfo& info);

// The records of the sweep's runs that are in the folder, in run-index order.
std::vector<RunRecord> records_in_order(const SweepSpec& spec);

}  // namespace skein::sweep
