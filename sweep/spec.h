// A sweep's definition as plain data (docs/sweep.md): which scenario, which variants, which grid
// of `--set` values, which seeds. One run = one (variant, grid point, seed); the runs are numbered
// in one fixed order (variant, then grid point, then seed), so every engine and every worker count
// sees the same list and the same run ids.
//
// Errors are std::invalid_argument naming the option and the value, e.g.
//   --seeds 5..3: empty range (5 > 3)
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace skein::sweep {

// One `--grid key.path=v1,v2,...`: the values are YAML, given to the run as `--set key.path=v`.
struct GridAxis {
  std::string key;
  std::vector<std::string> values;
};

// Which run folders survive a finished run (the logs are always in the run record).
enum class KeepRuns : std::uint8_t { none, failing, all };

struct SweepSpec {
  std::filesystem::path scenario;     // the scenario file (absolute once resolved)
  std::vector<std::string> variants;  // resolved names; {""} for a file without variants
  std::vector<std::uint64_t> seeds;   // in the order given, no duplicates
  std::vector<GridAxis> grid;         // cartesian product, first axis slowest
  std::vector<std::string> sets;      // `--set` overrides applied to every run, before the grid
  std::filesystem::path out_dir;
  int jobs = 1;                // local worker processes
  double run_timeout_s = 0.0;  // 0 = none; a run still going after it is killed and recorded
  KeepRuns keep_runs = KeepRuns::failing;
  bool plots = true;  // the report's PNG figures (need the renderer)
};

// One run of the sweep.
struct RunKey {
  int index = 0;       // position in the fixed order
  int variant = 0;     // into SweepSpec::variants
  int grid_point = 0;  // into grid_points()
  std::uint64_t seed = 0;
};

// "1..1000", "1,5,9", "1..10,20..30": inclusive ranges and single seeds, at most 10 000 000 in
// all. Refused: an empty text or element, a range whose end is below its start, a number outside
// 0 .. 2^64-1, a seed given twice.
std::vector<std::uint64_t> parse_seeds(const std::string& text);

// "key.path=v1,v2": commas inside [], {} or quotes do not split ("k=[1,2],[3,4]" has 2 values).
// Refused: no '=', an empty key or value, a key given twice across the list.
GridAxis parse_grid_axis(const std::string& text);

// "none" | "failing" | "all".
KeepRuns parse_keep_runs(const std::string& text);
const char* to_string(KeepRuns k);

// Every grid point as a list of "key=value" overrides (one per axis); a single empty point when
// there is no grid.
std::vector<std::vector<std::string>> grid_points(const SweepSpec& spec);

// Every run in the fixed order.
std::vector<RunKey> enumerate_runs(const SweepSpec& spec);

// A run's id, unique in the sweep and safe as a file name: "<variant>.g<point>.s<seed>" ("base"
// for the file's own variant).
std::string run_id(const SweepSpec& spec, const RunKey& key);

// The overrides that define one run, in the order they are applied: the sweep's --set, then the
// grid point's.
std::vector<std::string> run_overrides(const SweepSpec& spec, const RunKey& key);

// What makes two sweeps the same (stored as sweep.json and compared on a re-run): the scenario's
// path and content hash, variants, seeds, grid, sets and the tool's version; not jobs, timeout,
// keep-runs or plots, which do not change a run's result.
std::string definition_json(const SweepSpec& spec, const std::string& tool_version);

// 64-bit FNV-1a of a file's bytes as 16 hex digits (the sweep's identity of the scenario file).
std::string file_hash(const std::filesystem::path& file);

}  // namespace skein::sweep
