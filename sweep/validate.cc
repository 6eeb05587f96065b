#include "sweep/validate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "core/input_error.h"
#include "cosim/cosim.h"
#include "cosim/scenario.h"

namespace skein::sweep {
namespace {

std::string number_text(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%g", v);
  return b;
}

}  // namespace

bool asks_all_variants(const std::vector<std::string>& asked) {
  return asked.empty() || (asked.size() == 1 && asked[0] == "all");
}

void resolve_spec(SweepSpec& spec, const std::vector<std::string>& asked) {
  if (!std::filesystem::exists(spec.scenario))
    throw skein::InputError(spec.scenario.string() + ": no such file");
  spec.scenario = std::filesystem::absolute(spec.scenario).lexically_normal();
  const std::vector<std::string> names = cosim::list_variants(spec.scenario);
  spec.variants.clear();
  if (asks_all_variants(asked)) {
    spec.variants = names;
    if (spec.variants.empty()) spec.variants.push_back("");
  } else {
    for (const auto& v : asked) {
      if (v != "base" && std::find(names.begin(), names.end(), v) == names.end()) {
        std::string known;
        for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
        throw skein::InputError(
            "--variants " + v + ": " + spec.scenario.string() + " has no such variant (it has: " +
            (known.empty() ? "none" : known) + "; 'base' = the file as written)");
      }
      if (std::find(spec.variants.begin(), spec.variants.end(), v == "base" ? "" : v) !=
          spec.variants.end())
        throw skein::InputError("--variants: " + v + " is given twice");
      spec.variants.push_back(v == "base" ? "" : v);
    }
  }
  if (spec.seeds.empty()) throw skein::InputError("--seeds: no seed given");
  if (spec.jobs < 1)
    throw skein::InputError("--jobs " + std::to_string(spec.jobs) + ": must be >= 1");
  if (!(spec.run_timeout_s >= 0.0) || !std::isfinite(spec.run_timeout_s))
    throw skein::InputError("--run-timeout " + number_text(spec.run_timeout_s) +
                            ": must be a number of seconds >= 0 (0 = no limit)");
  {
    std::vector<std::string> keys;
    for (const auto& a : spec.grid) {
      if (std::find(keys.begin(), keys.end(), a.key) != keys.end())
        throw skein::InputError("--grid " + a.key + ": the key is given twice");
      keys.push_back(a.key);
    }
  }
}

std::vector<std::string> validate_runs(const SweepSpec& spec, bool keep_going) {
  const auto points = grid_points(spec);
  std::vector<std::string> refused;
  // each mesh file read once for every (variant, grid point) that flies it as loaded
  const auto meshes = std::make_shared<cosim::MeshCache>();
  for (size_t v = 0; v < spec.variants.size(); ++v) {
    for (size_t g = 0; g < points.size(); ++g) {
      RunKey key{0, static_cast<int>(v), static_cast<int>(g), spec.seeds.front()};
      cosim::LoadOptions lo;
      lo.mesh_cache = meshes;
      lo.variant = spec.variants[v];
      lo.overrides = run_overrides(spec, key);
      lo.seed = spec.seeds.front();
      std::string where = spec.variants[v].empty() ? "" : "variant " + spec.variants[v];
      for (const auto& kv : points[g]) where += (where.empty() ? "grid " : ", grid ") + kv;
      try {
        const cosim::Scenario sc = cosim::load_scenario(spec.scenario, lo);
        cosim::CoSimulation probe(sc);
      } catch (const std::invalid_argument& e) {
        std::string msg = std::string(e.what()) + (where.empty() ? "" : " (" + where + ")");
        if (!keep_going) throw skein::InputError(msg);
        refused.push_back(std::move(msg));
      }
    }
  }
  if (!refused.empty() && refused.size() == spec.variants.size() * points.size())
    throw skein::InputError(
        "every (variant, grid point) is refused, nothing would run; the "
        "first: " +
        refused.front());
  return refused;
}

}  // namespace skein::sweep
