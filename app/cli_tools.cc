// `skein compare` (several variants or files, one table and one figure; docs/cosim.md),
// `skein monodromy` (the spectrum (B.6)-(B.7) and the robustness lines) and `skein identify`
// (the one-step prediction residual and a suggested W box; docs/identify.md).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli.h"
#include "core/input_error.h"
#include "cosim/compare.h"
#include "cosim/cosim.h"
#include "cosim/identify.h"
#include "cosim/monodromy.h"
#include "cosim/scenario.h"

namespace skein::cli {

using namespace skein::cosim;

void add_compare(CLI::App& app, CompareCommand& c) {
  auto* cmp = app.add_subcommand("compare",
                                 "Run several variants of one scenario (or several scenario files) "
                                 "and write one table and one figure");
  c.cmd = cmp;
  cmp->add_option(
         "SCENARIOS", c.files,
         "One scenario file (its variants are compared), or several files (FILE or FILE:VARIANT)")
      ->required();
  cmp->add_option("--variants", c.variants,
                  "Comma-separated variants of the single file (default: all)");
  cmp->add_option("--seed", c.seed, "Disturbance seed for every run, 0 .. 2^64-1");
  cmp->add_option("--set", c.sets, "Override a field in every run: key.path=value (repeatable)");
  cmp->add_option("--out", c.out, "Output folder (default out/compare-<scenario>)");
  cmp->add_flag("--overwrite", c.overwrite, "Allow a non-empty output folder");
  cmp->add_flag("--quiet", c.quiet, "No progress lines on stderr");
  cmp->add_flag("--no-render", c.no_render, "No figures (tables only)");
  cmp->add_option("--threads", c.threads,
                  "Workers for the MPC solves of one tick in every run (default 1, at most the "
                  "machine's cores); the trajectories do not depend on it")
      ->check(threads_validator());
}

int compare_main(const CompareCommand& c) {
  std::vector<CompareEntry> entries;
  if (c.files.size() == 1 && c.files[0].find(':') == std::string::npos) {
    std::vector<std::string> vars =
        c.variants.empty() ? list_variants(c.files[0]) : split_commas(c.variants);
    if (vars.empty()) vars.push_back("");
    for (const auto& v : vars) entries.push_back({c.files[0], v, v.empty() ? "base" : v});
  } else {
    if (!c.variants.empty())
      throw skein::InputError(
          "compare: --variants applies to a single scenario file; use FILE:VARIANT");
    for (const auto& f : c.files) {
      auto colon = f.rfind(':');
      std::string file = colon == std::string::npos ? f : f.substr(0, colon);
      std::string var = colon == std::string::npos ? "" : f.substr(colon + 1);
      std::string label =
          std::filesystem::path(file).stem().string() + (var.empty() ? "" : "-" + var);
      entries.push_back({file, var, label});
    }
  }
  CompareOptions co;
  co.overwrite = c.overwrite;
  co.quiet = c.quiet;
  co.render = !c.no_render;
  co.load.overrides = c.sets;
  co.load.seed = parse_seed(c.seed);
  co.threads = c.threads;
  co.out_dir = c.out.empty()
                   ? "out/compare-" + std::filesystem::path(entries[0].file).stem().string()
                   : c.out;
  CompareResult r = run_compare(entries, co);
  std::printf("%s\n", r.table_markdown.c_str());
  std::printf("table: %s/compare.csv, %s/compare.md; figure: %s/compare.png\n", co.out_dir.c_str(),
              co.out_dir.c_str(), co.out_dir.c_str());
  return 0;
}

void add_monodromy(CLI::App& app, MonodromyCommand& c) {
  auto* mono = app.add_subcommand(
      "monodromy", "Print the monodromy spectrum (B.6)-(B.7) of the scenario's update sequence(s)");
  c.cmd = mono;
  mono->add_option("SCENARIO", c.file, "Scenario file (YAML)")->required();
  mono->add_option("--variant", c.variant, "Variant of the scenario file");
  mono->add_option("--set", c.sets, "Override a field: key.path=value (repeatable)");
}

int monodromy_main(const MonodromyCommand& c) {
  LoadOptions lo;
  lo.variant = c.variant;
  lo.overrides = c.sets;
  lo.check_meshes = false;
  Scenario sc = load_scenario(c.file, lo);
  MonodromySummary m = monodromy_report(sc);
  std::printf("%s", m.text.c_str());
  if (sc.controller.scheme != skein::controller::Scheme::direct) {
    // the tightening (22) and the Schur check need the controller; meshes for its obstacles
    lo.check_meshes = true;
    Scenario full = load_scenario(c.file, lo);
    CoSimulation sim(full);
    std::printf("\nrobustness (%s, w = %g m, eps %g; controller.md §6):\n",
                full.controller.robust ? "robust" : "nominal: W = {0}",
                full.controller.disturbance.w_bar.size()
                    ? full.controller.disturbance.w_bar.maxCoeff()
                    : 0.0,
                full.controller.model_uncertainty_eps);
    for (const auto& line : sim.robustness_lines()) std::printf("  %s\n", line.c_str());
  }
  return 0;
}

void add_identify(CLI::App& app, IdentifyCommand& c) {
  auto* idf =
      app.add_subcommand("identify",
                         "Fly the scenario (without position kicks, or with --keep-kicks) and "
                         "report the one-step prediction residual of the controller's "
                         "model against the physics, with a suggested W box (docs/identify.md)");
  c.cmd = idf;
  idf->add_option("SCENARIO", c.file, "Scenario file (YAML)")->required();
  idf->add_option("--variant", c.variant, "Named variant of the scenario file");
  idf->add_option("--set", c.sets, "Override a field: key.path=value (YAML value; repeatable)");
  idf->add_option("--seed", c.seed,
                  "Disturbance seed, 0 .. 2^64-1 (overrides disturbances.seed; drives the wind)");
  idf->add_option("--out", c.out,
                  "Output folder for identify.json and identify.csv (default "
                  "out/identify-<scenario>[-<variant>]; "
                  "other files in it are left alone)");
  idf->add_option("--safety-factor", c.safety_factor,
                  "Suggested W box = max |e| per component times this (default 1.2)");
  idf->add_flag("--keep-kicks", c.keep_kicks,
                "Fly the scenario's kicks and remove each from the residual exactly (W's residual "
                "must hold on kicked runs too; default: kicks off)");
  idf->add_flag("--quiet", c.quiet, "No progress lines on stderr");
}

int identify_main(const IdentifyCommand& c) {
  LoadOptions lo;
  lo.variant = c.variant;
  lo.overrides = c.sets;
  lo.seed = parse_seed(c.seed);
  Scenario sc = load_scenario(c.file, lo);
  if (!std::isfinite(c.safety_factor) || c.safety_factor < 1.0)
    throw skein::InputError("--safety-factor " + std::to_string(c.safety_factor) +
                            ": must be a number >= 1");
  const std::filesystem::path out = c.out.empty() ? default_out(sc, "identify-") : c.out;
  prepare_identify_dir(out);
  IdentifyOptions io;
  io.safety_factor = c.safety_factor;
  io.keep_kicks = c.keep_kicks;
  if (!c.quiet)
    io.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  IdentifyReport rep = identify(sc, io);
  write_identify(rep, out);
  std::printf("%s", identify_table(rep).c_str());
  std::printf("\nresiduals: %s/identify.csv; report: %s/identify.json\n", out.c_str(), out.c_str());
  return 0;
}

}  // namespace skein::cli
