// Running a sweep's runs: the local pool (`--jobs K` worker processes) or MPI ranks (rank 0 hands
// out runs one at a time and writes the records; the others run them). Either way each run is the
// `skein` executable's own `run` command in a child process, so its result does not depend on the
// engine, the worker count or the order (docs/sweep.md).
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sweep/spec.h"
#include "sweep/store.h"

namespace skein::sweep {

struct EngineOptions {
  std::filesystem::path skein_exe;          // the executable whose `run` the workers call
  const std::atomic<bool>* stop = nullptr;  // set by SIGINT/SIGTERM: no new runs, running ones end
  bool quiet = false;                       // no progress lines
  std::function<void(const std::string&)> progress;  // default: stderr
};

struct SweepOutcome {
  int total = 0;         // runs in the sweep
  int skipped = 0;       // already recorded by an earlier, interrupted invocation
  int ran = 0;           // finished in this invocation
  int not_finished = 0;  // error / crashed / timed out (recorded, counted in the report)
  bool interrupted = false;
  double wall_s = 0.0;
  int workers = 0;  // local jobs or MPI worker ranks
};

// The argv of one run: `skein run FILE [--variant V] --seed S --set ... --out DIR --overwrite
// --quiet --no-render --threads 1`.
std::vector<std::string> run_command(const SweepSpec& spec, const RunKey& key,
                                     const std::filesystem::path& skein_exe,
                                     const std::filesystem::path& run_dir);

// Executes one run in work/<id>/ and returns its record; keeps or removes the run folder per
// spec.keep_runs (kept ones move to kept/<id>/). An interrupted run returns nullopt-like status
// via `*interrupted` (nothing is recorded for it).
RunRecord execute_run(const SweepSpec& spec, const RunKey& key, const EngineOptions& options,
                      bool* interrupted);

// The local pool: spec.jobs threads, each running one child at a time.
SweepOutcome run_local(const SweepSpec& spec, const EngineOptions& options);

// Progress text: "[sweep] 120/2000 runs (3 not finished), 3.2 runs/s, ETA 9m47s".
std::string progress_line(int done, int total, int not_finished, double rate_per_s);

// What both engines do with a finished run and with their progress: the record written, the
// outcome counted, a progress line at most once a second (and for the last run).
class Progress {
 public:
  Progress(const EngineOptions& options, SweepOutcome* outcome);
  void say(const std::string& line) const;
  // "[sweep] K of N runs already recorded in DIR: skipped" when K > 0
  void announce_skipped(const SweepSpec& spec) const;
  void record(const SweepSpec& spec, const RunRecord& record);

 private:
  const EngineOptions& options_;
  SweepOutcome* out_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  double last_print_s_ = -1e9;
};

#ifdef SKEIN_HAVE_MPI
// True when this process was started by an MPI launcher (mpirun, srun: OMPI_*/PMI_*/PMIX_*).
bool launched_by_mpi();
// The MPI engine; call only when launched_by_mpi(). `resolve` runs on every rank (it fills the
// spec every rank needs: variants, paths); `prepare` on rank 0 only, before any run (validation,
// the folder). A std::invalid_argument from either is reported once, by rank 0, and every rank
// ends: rank 0 rethrows it, the others return total = -2. Rank 0 returns the outcome; the other
// ranks return total = -1.
SweepOutcome run_mpi(SweepSpec& spec, const EngineOptions& options,
                     const std::function<void(SweepSpec&)>& resolve,
                     const std::function<void(const SweepSpec&)>& prepare);
#endif

}  // namespace skein::sweep
