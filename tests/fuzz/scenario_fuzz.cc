// Fuzz target: the scenario loader (cosim/scenario.h), the one place user files enter Skein.
//
// Input: YAML bytes, optionally followed by a line "---overrides---" and then one `--set`
// override "key.path=value" per line; a line "@variant=NAME" there selects a variant instead
// (so the variant merge is fuzzed too; "@" cannot start a key path). The YAML goes to a file in a
// private temp folder (the loader takes a path) and load_scenario() runs on it with the overrides,
// meshes checked against the repo's assets/. std::invalid_argument is the documented way to refuse
// an input; any other exception escapes and, like a crash, a sanitizer report, a timeout or an OOM,
// is a finding. A scenario that loads must also keep the promises cosim/scenario.h makes about
// derived fields (check_loaded below): a value the loader let through wrong is a finding too.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "cosim/scenario.h"
#include "tests/fuzz/fuzz_support.h"

#ifndef SKEIN_SOURCE_DIR
#error "SKEIN_SOURCE_DIR must name the repository (for assets/)"
#endif

namespace {

constexpr std::string_view kSeparator = "---overrides---";

constexpr std::string_view kVariantLine = "@variant=";

struct SplitInput {
  std::string_view yaml;
  std::vector<std::string> overrides;
  std::string variant;
};

// The separator counts only as a whole line, so YAML that merely contains the text is kept.
SplitInput split_input(std::string_view in) {
  SplitInput s{in, {}, {}};
  std::size_t at = std::string_view::npos;
  if (in.substr(0, kSeparator.size()) == kSeparator &&
      (in.size() == kSeparator.size() || in[kSeparator.size()] == '\n')) {
    at = 0;
  } else {
    const std::string needle = "\n" + std::string(kSeparator);
    for (std::size_t p = in.find(needle); p != std::string_view::npos; p = in.find(needle, p + 1)) {
      const std::size_t end = p + needle.size();
      if (end == in.size() || in[end] == '\n') {
        at = p + 1;
        break;
      }
    }
  }
  if (at == std::string_view::npos) return s;
  s.yaml = in.substr(0, at);
  std::string_view rest = in.substr(std::min(in.size(), at + kSeparator.size() + 1));
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    std::string_view line = rest.substr(0, nl);
    if (line.substr(0, kVariantLine.size()) == kVariantLine)
      s.variant = std::string(line.substr(kVariantLine.size()));
    else if (!line.empty())
      s.overrides.emplace_back(line);
    if (nl == std::string_view::npos) break;
    rest.remove_prefix(nl + 1);
  }
  return s;
}

// The loader's documented results (cosim/scenario.h): counts are exact ratios, the horizon is in
// the range the loader enforces (1..50), the timeline is sorted and inside the run, a solid world's
// vehicles start clear of the ground.
void check_loaded(const skein::cosim::Scenario& sc) {
  auto fail = [&](const std::string& what) {
    throw std::logic_error("loaded scenario breaks an invariant: " + what);
  };
  auto ratio_ok = [](int64_t n, double step, double total) {
    return n >= 1 && std::abs(static_cast<double>(n) * step - total) <=
                         1e-9 * std::max(1.0, std::abs(total)) * 2;
  };
  if (sc.dims != 2 && sc.dims != 3) fail("dims = " + std::to_string(sc.dims));
  if (!ratio_ok(sc.steps_per_tick, sc.physics_step_s, sc.controller.tick_s))
    fail("steps_per_tick = " + std::to_string(sc.steps_per_tick) +
         " is not tick_s / physics_step_s");
  if (!ratio_ok(sc.total_steps, sc.physics_step_s, sc.duration_s))
    fail("total_steps = " + std::to_string(sc.total_steps) + " is not duration_s / physics_step_s");
  if (sc.controller.horizon < 1 || sc.controller.horizon > 50)
    fail("controller.horizon = " + std::to_string(sc.controller.horizon));
  // a solid world never starts a vehicle touching the ground (docs/sim.md "Solid world")
  if (sc.obstacle_mode == skein::cosim::ObstacleMode::solid)
    for (const auto& v : sc.vehicles)
      if (!(v.position_m.z() - skein::cosim::kGroundZ_m - v.radius_m > 0))
        fail("vehicle '" + v.name + "' starts touching the ground in a solid world");
  int64_t last = 0;
  for (const auto& t : sc.controller.timeline) {
    if (t.tick < last || t.tick * sc.steps_per_tick > sc.total_steps)
      fail("timeline tick = " + std::to_string(t.tick) + " out of order or after the end");
    last = t.tick;
  }
}

}  // namespace

namespace skein::fuzz {
std::vector<uint8_t> seed_to_input(const std::filesystem::path& seed_file) {
  return read_file_bytes(seed_file);  // a scenario file is already an input
}
}  // namespace skein::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const SplitInput in = split_input(std::string_view(reinterpret_cast<const char*>(data), size));
  const std::filesystem::path file = skein::fuzz::write_temp_file("scenario.yaml", in.yaml);
  skein::cosim::LoadOptions options;
  options.overrides = in.overrides;
  options.variant = in.variant;
  options.assets_dir = std::filesystem::path(SKEIN_SOURCE_DIR) / "assets";
  try {
    const skein::cosim::Scenario sc = skein::cosim::load_scenario(file, options);
    // what `skein check` prints next: walks every loaded field once more
    check_loaded(sc);
    (void)skein::cosim::describe(sc);
    skein::fuzz::note("loaded", sc.name + " (horizon " + std::to_string(sc.controller.horizon) +
                                    ", total_steps " + std::to_string(sc.total_steps) + ")");
  } catch (const std::invalid_argument& e) {
    // refused with a message: the expected outcome for most inputs
    skein::fuzz::note("refused", e.what());
  }
  return 0;
}
