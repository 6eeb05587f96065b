// `skein generate fleet|city` (cosim/generate.h, docs/scenarios.md "Generated scenarios"): large
// fleets and maps as scenario files. The text is loaded back (as `skein check` would, with
// --allow-long) before it is written, so a file the generator writes is one the loader accepts.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/cli.h"
#include "core/input_error.h"
#include "cosim/generate.h"
#include "cosim/scenario.h"

namespace skein::cli {

namespace fs = std::filesystem;

namespace {

void common_options(CLI::App* sub, GenerateCommand& c) {
  sub->add_option("--out", c.out, "Scenario file to write (default: the text on stdout)");
  sub->add_flag("--overwrite", c.overwrite, "Replace an existing --out file");
  sub->add_option("--seed", c.seed, "Seed of the placement and of disturbances.seed, 0 .. 2^64-1")
      ->default_str("1");
}

}  // namespace

void add_generate(CLI::App& app, GenerateCommand& c) {
  auto* gen = app.add_subcommand(
      "generate",
      "Write a scenario file for a large fleet (formations of up to 10 in lanes, seeded "
      "obstacles) or a city (a V through seeded box buildings); docs/scenarios.md");
  c.cmd = gen;
  gen->require_subcommand(1);
  auto* fl = gen->add_subcommand("fleet",
                                 "V formations of up to 10 in parallel lanes, hexagon "
                                 "pillars in every lane's path");
  c.fleet = fl;
  fl->add_option("--vehicles", c.f.vehicles, "Vehicles in total (1 .. 2000)")->required();
  fl->add_option("--group-size", c.f.group_size, "Vehicles per formation (1 .. 10)")
      ->default_val(c.f.group_size);
  fl->add_option("--spacing-m", c.f.spacing_m, "The V's slot spacing, m")
      ->default_val(c.f.spacing_m);
  fl->add_option("--lane-m", c.f.lane_m, "Distance between lanes, m")->default_val(c.f.lane_m);
  fl->add_option("--length-m", c.f.length_m, "Flight length, start to target, m")
      ->default_val(c.f.length_m);
  fl->add_option("--obstacles-per-lane", c.f.obstacles_per_lane,
                 "Hexagon pillars per lane (0 .. 3)")
      ->default_val(c.f.obstacles_per_lane);
  fl->add_option("--duration-s", c.f.duration_s,
                 "Simulated time, s (default: twice the flight at v_max, at least 30 s)");
  common_options(fl, c);
  auto* ct = gen->add_subcommand("city", "A V through a block of box buildings placed at random");
  c.city = ct;
  ct->add_option("--buildings", c.c.buildings, "Buildings (0 .. 1000)")->required();
  ct->add_option("--vehicles", c.c.vehicles, "Vehicles in the V (1 .. 10)")
      ->default_val(c.c.vehicles);
  ct->add_option("--spacing-m", c.c.spacing_m, "The V's slot spacing, m")
      ->default_val(c.c.spacing_m);
  ct->add_option("--block-length-m", c.c.block_length_m, "The city's extent along the flight, m")
      ->default_val(c.c.block_length_m);
  ct->add_option("--block-width-m", c.c.block_width_m, "The city's extent across it, m")
      ->default_val(c.c.block_width_m);
  ct->add_option("--building-size-m", c.c.building_size_m,
                 "A building's footprint side is drawn in [0.5, 1] x this, m")
      ->default_val(c.c.building_size_m);
  ct->add_option("--street-m", c.c.street_m, "The least gap between two buildings, m")
      ->default_val(c.c.street_m);
  ct->add_option("--duration-s", c.c.duration_s,
                 "Simulated time, s (default: twice the flight at v_max, at least 30 s)");
  common_options(ct, c);
}

int generate_main(const GenerateCommand& c) {
  const std::optional<uint64_t> seed = parse_seed(c.seed);
  std::string text;
  if (*c.fleet) {
    cosim::FleetGenSpec s = c.f;
    if (seed) s.seed = *seed;
    text = cosim::generate_fleet(s);
  } else {
    cosim::CityGenSpec s = c.c;
    if (seed) s.seed = *seed;
    text = cosim::generate_city(s);
  }
  if (!c.out.empty() && fs::exists(c.out) && !c.overwrite)
    throw skein::InputError("generate: --out " + c.out + " exists (--overwrite replaces it)");
  // load it back before it is written: a file the generator writes is one the loader accepts
  const fs::path dir =
      c.out.empty() ? fs::temp_directory_path() : fs::absolute(c.out).parent_path();
  if (!c.out.empty() && !fs::is_directory(dir))
    throw skein::InputError("generate: --out " + c.out + ": no folder " + dir.string());
  const fs::path tmp = dir / (".skein-generate-" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream f(tmp);
    f << text;
    if (!f) throw skein::InputError("generate: cannot write " + tmp.string());
  }
  cosim::Scenario sc;
  try {
    cosim::LoadOptions lo;
    lo.allow_long = true;
    sc = cosim::load_scenario(tmp, lo);
  } catch (...) {
    fs::remove(tmp);
    throw;
  }
  if (c.out.empty()) {
    fs::remove(tmp);
    std::fputs(text.c_str(), stdout);
  } else {
    fs::rename(tmp, c.out);
  }
  std::fprintf(
      stderr, "generate: %s%s: %zu vehicles, %zu obstacles, %g s%s\n",
      c.out.empty() ? "stdout" : "wrote ", c.out.c_str(), sc.vehicles.size(), sc.obstacles.size(),
      sc.duration_s,
      sc.vehicles.size() > 200 ? " (above 200 vehicles: run and check with --allow-long)" : "");
  return 0;
}

}  // namespace skein::cli
