// `skein compare`: run several scenarios or variants and write one table (compare.csv,
// compare.md) and one overlay figure (compare.png) in one folder, each run's own outputs in a
// sub-folder named after its label.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "cosim/run.h"
#include "cosim/scenario.h"

namespace skein::cosim {

struct CompareEntry {
  std::filesystem::path file;
  std::string variant;  // "" = base
  std::string label;    // sub-folder and legend name (unique)
};

struct CompareOptions {
  std::filesystem::path out_dir;
  bool overwrite = false;
  bool render = true;
  bool quiet = false;
  LoadOptions load;  // overrides and seed applied to every entry (variant taken from the entry)
  int threads = 1;   // ControllerConfig::threads of every run (`skein compare --threads N`); ≥ 1
};

struct CompareResult {
  std::vector<RunResult> runs;
  std::vector<std::string> labels;
  std::string table_markdown;
};

// Loads and validates every entry first (throws std::invalid_argument before any run), then runs.
CompareResult run_compare(const std::vector<CompareEntry>& entries, const CompareOptions& options);

}  // namespace skein::cosim
