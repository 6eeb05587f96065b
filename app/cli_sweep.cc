// `skein sweep`: a Monte Carlo campaign on local workers or MPI ranks, resumable, with tables and
// figures (docs/sweep.md).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "app/cli.h"
#include "core/input_error.h"
#include "skein_version.h"
#include "sweep/engine.h"
#include "sweep/report.h"
#include "sweep/spec.h"
#include "sweep/validate.h"

namespace skein::cli {

void add_sweep(CLI::App& app, SweepCommand& c) {
  auto* swp = app.add_subcommand(
      "sweep",
      "Run a Monte Carlo campaign: every variant x grid point x seed, on local workers or MPI "
      "ranks (mpirun -np K skein sweep ...), resumable, with tables and figures (docs/sweep.md)");
  c.cmd = swp;
  swp->add_option("SCENARIO", c.file, "Scenario file (YAML)")->required();
  swp->add_option("--variants", c.variants,
                  "all (default), or a comma-separated list of the file's variants ('base' = the "
                  "file as written)");
  swp->add_option("--seeds", c.seeds,
                  "Seeds: ranges and single seeds, e.g. 1..1000 or 1..10,20,30..35")
      ->required();
  swp->add_option("--grid", c.grid,
                  "A grid axis key.path=v1,v2,... (YAML values, --set semantics; repeatable: the "
                  "cartesian product is swept)");
  swp->add_option("--set", c.sets, "Override a field in every run: key.path=value (repeatable)");
  swp->add_option("--out", c.out, "Sweep folder (default out/sweep-<scenario>)");
  swp->add_option("--jobs", c.jobs,
                  "Local worker processes (default: all cores); not with mpirun, where the ranks "
                  "are the workers");
  swp->add_option("--run-timeout", c.timeout_s,
                  "Seconds after which a run is killed and recorded as timed out (default 0: no "
                  "limit)");
  swp->add_option("--keep-runs", c.keep,
                  "Which run folders to keep in kept/: none, failing (default: any run that did "
                  "not succeed), all");
  swp->add_flag("--no-plots", c.no_plots, "Tables only (no PNG figures)");
  swp->add_flag("--quiet", c.quiet, "No progress lines on stderr");
  swp->add_flag("--keep-going", c.keep_going,
                "A (variant, grid point) the scenario loader refuses does not stop the sweep: its "
                "refusal is printed and its runs are recorded as errors with the loader's message "
                "(default: refuse the whole sweep before any run)");
}

int sweep_main(const SweepCommand& c) {
  namespace sw = skein::sweep;
  sw::SweepSpec spec;
  spec.scenario = c.file;
  spec.seeds = sw::parse_seeds(c.seeds);
  for (const auto& g : c.grid) spec.grid.push_back(sw::parse_grid_axis(g));
  spec.sets = c.sets;
  spec.keep_runs = sw::parse_keep_runs(c.keep);
  spec.run_timeout_s = c.timeout_s;
  spec.plots = !c.no_plots;
  bool mpi = false;
#ifdef SKEIN_HAVE_MPI
  mpi = sw::launched_by_mpi();
#endif
  if (mpi && c.jobs != 0) {
    // said once, by rank 0 (every rank parses the same command line)
    const char* r = std::getenv("OMPI_COMM_WORLD_RANK");
    if (r == nullptr) r = std::getenv("PMI_RANK");
    if (r != nullptr && std::string(r) != "0") return 2;
    throw skein::InputError(
        "--jobs " + std::to_string(c.jobs) +
        ": under mpirun the ranks are the workers (one run each at a time); leave --jobs out");
  }
  if (c.jobs < 0 || c.jobs > 4096)
    throw skein::InputError("--jobs " + std::to_string(c.jobs) + ": must be from 1 to 4096");
  spec.jobs =
      c.jobs == 0 ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : c.jobs;
  std::vector<std::string> asked = split_commas(c.variants);
  sw::EngineOptions eo;
  eo.skein_exe = std::filesystem::read_symlink("/proc/self/exe");
  eo.stop = &g_stop_requested;
  eo.quiet = c.quiet;
  stop_on_signals();
  // refused before any run: the definition, every (variant, grid point), the folder
  auto resolve = [&](sw::SweepSpec& sp) {
    sw::resolve_spec(sp, asked);
    sp.out_dir = c.out.empty() ? "out/sweep-" + path_element(sp.scenario.stem().string()) : c.out;
    sp.out_dir = std::filesystem::absolute(sp.out_dir).lexically_normal();
  };
  auto prepare = [&](const sw::SweepSpec& sp) {
    for (const std::string& m : sw::validate_runs(sp, c.keep_going))
      std::fprintf(stderr, "[sweep] refused (--keep-going: its runs are recorded as errors): %s\n",
                   m.c_str());
    sw::prepare_sweep_dir(sp.out_dir, sw::definition_json(sp, SKEIN_VERSION_STRING));
  };
  sw::SweepOutcome o;
  std::string engine;
#ifdef SKEIN_HAVE_MPI
  if (mpi) {
    o = sw::run_mpi(spec, eo, resolve, prepare);
    if (o.total == -2) return 2;  // refused; rank 0 printed why
    if (o.total == -1) return 0;  // a worker rank: rank 0 writes the report
    engine = "MPI, " + std::to_string(o.workers) + " worker ranks";
  }
#endif
  if (!mpi) {
    resolve(spec);
    prepare(spec);
    if (!c.quiet)
      std::fprintf(stderr,
                   "[sweep] %zu runs (%zu variant(s) x %zu grid point(s) x %zu seeds), "
                   "%d local workers, folder %s\n",
                   sw::enumerate_runs(spec).size(), spec.variants.size(),
                   sw::grid_points(spec).size(), spec.seeds.size(), spec.jobs,
                   spec.out_dir.c_str());
    // no --variants and a file with variants: it flies those, not the file as written (a
    // command written before the file had variants changes meaning; say so)
    if (!c.quiet && sw::asks_all_variants(asked) && !spec.variants.empty() &&
        !spec.variants.front().empty()) {
      std::string names;
      for (const auto& v : spec.variants) names += (names.empty() ? "" : ", ") + v;
      std::fprintf(stderr,
                   "[sweep] variants: %s (all of the file's; --variants base flies the file as "
                   "written)\n",
                   names.c_str());
    }
    o = sw::run_local(spec, eo);
    engine = "local, " + std::to_string(spec.jobs) + " worker(s)";
  }
  sw::ReportInfo info;
  info.total_runs = o.total;
  info.wall_s = o.wall_s;
  info.partial = o.interrupted;
  info.engine = engine;
  const std::string md = sw::write_report(spec, sw::records_in_order(spec), info);
  std::printf("%s\n", md.c_str());
  std::printf(
      "sweep: %d runs (%d skipped as already recorded, %d run now, %d not finished) in "
      "%.1f s; tables: %s/sweep.csv, %s/sweep.md\n",
      o.total, o.skipped, o.ran, o.not_finished, o.wall_s, spec.out_dir.c_str(),
      spec.out_dir.c_str());
  return o.interrupted ? 130 : 0;
}

}  // namespace skein::cli
