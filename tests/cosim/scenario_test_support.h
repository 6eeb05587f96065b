// A scenario file of the repository's scenarios/ loaded as `skein run` would load it, with a
// variant and --set overrides: the helper the cosim tests share.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "cosim/scenario.h"

namespace skein::cosim::testing {

inline Scenario load_repo_scenario(const std::string& file, const std::string& variant = "",
                                   std::vector<std::string> sets = {}) {
  LoadOptions lo;
  lo.variant = variant;
  lo.overrides = std::move(sets);
  return load_scenario(std::filesystem::path(SKEIN_SOURCE_DIR) / "scenarios" / file, lo);
}

}  // namespace skein::cosim::testing
