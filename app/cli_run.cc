// `skein run` (one scenario or variant, its outputs in a folder) and `skein check` (validate a
// scenario file and all its variants); docs/cosim.md.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "app/cli.h"
#include "cosim/cosim.h"
#include "cosim/run.h"
#include "cosim/scenario.h"

namespace skein::cli {

using namespace skein::cosim;

namespace {

void print_run_result(const Scenario& sc, const RunResult& r) {
  const auto& m = r.metrics;
  std::string label = sc.name;
  if (!sc.variant.empty()) label += " [" + sc.variant + "]";
  std::printf("%s: %s\n", label.c_str(), m.success ? "success" : "criteria NOT met");
  for (const auto& f : m.failures) std::printf("  - %s\n", f.c_str());
  auto clearance = [](double v, bool exact) {
    char b[48];
    if (!std::isfinite(v)) return std::string("none");
    std::snprintf(b, sizeof(b), "%s%.3f m", exact ? "" : "> ", v);
    return std::string(b);
  };
  std::printf(
      "  collisions (FCL): %lld   min clearance vehicle-vehicle %s, vehicle-obstacle %s\n",
      static_cast<long long>(m.collisions),
      clearance(m.min_clearance_vehicle_vehicle_m, m.min_clearance_vehicle_vehicle_exact).c_str(),
      clearance(m.min_clearance_vehicle_obstacle_m, m.min_clearance_vehicle_obstacle_exact)
          .c_str());
  for (const auto& c : m.crashes) {
    const std::string with =
        c.with_kind == CollisionWith::obstacle ? sc.obstacles[static_cast<std::size_t>(c.with)].name
        : c.with_kind == CollisionWith::vehicle ? sc.vehicles[static_cast<std::size_t>(c.with)].name
                                                : std::string("the ground");
    std::printf("  crash: %s into %s at %.2f s, %.2f m/s (FCL depth %.4f m)\n",
                sc.vehicles[static_cast<std::size_t>(c.vehicle)].name.c_str(), with.c_str(),
                c.time_s, c.relative_speed_mps, std::max(0.0, -c.fcl_clearance_m));
  }
  for (const auto& t : m.targets) {
    if (t.reached_s)
      std::printf("  target of %s reached at %.2f s (deadline %.2f s)\n", t.vehicle.c_str(),
                  *t.reached_s, t.deadline_s);
    else
      std::printf("  target of %s not reached (closest %.3f m)\n", t.vehicle.c_str(),
                  t.min_distance_m);
  }
  std::printf("  solves %lld (infeasible %lld), solve time median %.3f ms, p99 %.3f ms\n",
              static_cast<long long>(m.solves), static_cast<long long>(m.infeasible_solves),
              1e3 * m.solve_time_median_s, 1e3 * m.solve_time_p99_s);
  std::printf("  formation error mean %.3f m, max %.3f m\n", m.formation_error_mean_m,
              m.formation_error_max_m);
  std::printf("  %.1f s simulated in %.2f s wall (%.1fx real time), trajectory hash %s\n",
              m.sim_time_s, m.wall_time_s, m.real_time_factor, m.trajectory_hash.c_str());
  for (const auto& n : r.notes) std::printf("  note: %s\n", n.c_str());
  std::printf("  outputs in %s\n", r.out_dir.string().c_str());
}

}  // namespace

void add_run(CLI::App& app, RunCommand& c) {
  auto* run = app.add_subcommand(
      "run", "Run one scenario (or one of its variants) and write its outputs to a folder");
  c.cmd = run;
  run->add_option("SCENARIO", c.file, "Scenario file (YAML)")->required();
  run->add_option("--variant", c.variant, "Named variant of the scenario file");
  auto* v_opt = run->add_flag("--video", c.video, "Record video.mp4 (overrides outputs.video)");
  auto* nr_opt = run->add_flag("--no-render", c.no_render, "Headless: no video, no figure");
  v_opt->excludes(nr_opt);
  run->add_option("--seed", c.seed, "Disturbance seed, 0 .. 2^64-1 (overrides disturbances.seed)");
  run->add_flag("--allow-long", c.allow_long,
                "Lift the practical bounds (duration > 1 h, > 200 vehicles); prints the estimated "
                "cost first");
  run->add_option("--set", c.sets, "Override a field: key.path=value (YAML value; repeatable)");
  run->add_option("--out", c.out, "Output folder (default out/<scenario>[-<variant>])");
  run->add_flag("--overwrite", c.overwrite,
                "Allow a non-empty output folder (replaces a previous run's files)");
  run->add_flag("--quiet", c.quiet, "No progress lines on stderr");
  run->add_option(
         "--threads", c.threads,
         "Workers for the MPC solves of one tick (default 1, at most the machine's cores); the "
         "trajectory does not depend on it")
      ->check(threads_validator());
  run->add_flag("--strict", c.strict,
                "Exit with status 1 if a success criterion of the scenario fails");
  run->add_option("--max-wall-s", c.max_wall_s,
                  "Stop the run after this many seconds of wall time, wherever it is (mesh "
                  "loading, a solve, the physics): outputs and summary written, marked "
                  "interrupted, exit 130")
      ->check(CLI::Validator(
          [](std::string& text) {
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            if (end == text.c_str() || *end != '\0' || !(v > 0) || !std::isfinite(v))
              return "must be a number of seconds > 0, got '" + text + "'";
            return std::string();
          },
          "SECONDS > 0"));
}

int run_main(const RunCommand& c) {
  LoadOptions lo;
  lo.variant = c.variant;
  lo.overrides = c.sets;
  lo.seed = parse_seed(c.seed);
  lo.allow_long = c.allow_long;
  // a stop (signal or --max-wall-s) is honoured from the start: a large mesh loads for seconds
  stop_on_signals();
  const WallClockLimit wall(c.max_wall_s);
  auto stop_reason = [&wall, &c] {
    char b[96];
    std::snprintf(b, sizeof b, "stopped by --max-wall-s %g", c.max_wall_s);
    return wall.fired() ? std::string(b) : std::string("stopped by SIGINT/SIGTERM");
  };
  lo.stop = StopToken{&g_stop_requested};
  Scenario sc;
  try {
    sc = load_scenario(c.file, lo);
  } catch (const skein::Interrupted& e) {
    // the summary still says what was run and why it stopped: the file without its meshes
    LoadOptions light = lo;
    light.check_meshes = false;
    light.stop = {};
    const Scenario id = load_scenario(c.file, light);
    const std::filesystem::path out = c.out.empty() ? default_out(id) : c.out;
    write_interrupted_summary(id, out, c.overwrite,
                              {std::string(e.what()) + ": nothing was simulated", stop_reason()});
    std::fprintf(stderr, "[skein] %s (%s); summary in %s\n", e.what(), stop_reason().c_str(),
                 (out / "summary.json").string().c_str());
    return 130;
  }
  sc.controller.threads = c.threads;
  if (c.allow_long)
    std::fprintf(
        stderr,
        "[skein] --allow-long: %lld physics steps for %zu vehicles (%.0f s simulated); at the "
        "measured ~2 M vehicle-steps/s of the physics alone this is at least %.0f s of wall "
        "time\n",
        static_cast<long long>(sc.total_steps), sc.vehicles.size(), sc.duration_s,
        static_cast<double>(sc.total_steps) * static_cast<double>(sc.vehicles.size()) / 2e6);
  RunOptions ro;
  ro.out_dir = c.out.empty() ? default_out(sc) : c.out;
  ro.overwrite = c.overwrite;
  if (c.video) ro.video = true;
  ro.render = !c.no_render;
  ro.quiet = c.quiet;
  ro.stop_requested = &g_stop_requested;
  ro.stop_reason = stop_reason;
  RunResult r = run_scenario(sc, ro);
  if (r.metrics.interrupted) {
    print_run_result(sc, r);
    return 130;
  }
  print_run_result(sc, r);
  return (c.strict && !r.metrics.success) ? 1 : 0;
}

void add_check(CLI::App& app, CheckCommand& c) {
  auto* chk = app.add_subcommand(
      "check", "Validate a scenario file and all its variants; print a one-screen description");
  c.cmd = chk;
  chk->add_option("SCENARIO", c.file, "Scenario file (YAML)")->required();
  chk->add_option("--variant", c.variant, "Describe this variant (all are validated)");
  chk->add_option("--set", c.sets, "Override a field: key.path=value (repeatable)");
  chk->add_flag("--allow-long", c.allow_long,
                "Accept what `run --allow-long` accepts (duration > 1 h, > 200 vehicles)");
}

int check_main(const CheckCommand& c) {
  LoadOptions lo;
  lo.variant = c.variant;
  lo.overrides = c.sets;
  lo.allow_long = c.allow_long;
  std::printf("%s", check_scenario(c.file, lo).c_str());
  return 0;
}

}  // namespace skein::cli
