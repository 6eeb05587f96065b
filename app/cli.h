// Private to app/ (the `skein` executable; nothing is installed from this folder). One struct per
// command holds its parsed options; add_<command> declares the command on the CLI11 app (options,
// help texts, defaults) and <command>_main runs it and returns its exit code. main.cc builds the
// app, dispatches, and is the one place an exception becomes an exit code (its top comment lists
// the codes). Files: cli_run.cc (run, check), cli_tools.cc (compare, monodromy, identify),
// cli_sweep.cc (sweep), cli_generate.cc (generate), cli_plot.cc (plot), cli_export.cc (export),
// cli_view.cc (view),
// cli_common.cc (what several commands share).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cosim/generate.h"

namespace CLI {  // NOLINT(readability-identifier-naming): CLI11's own namespace
class App;
class Validator;
}  // namespace CLI
namespace skein::cosim {
struct Scenario;
}

namespace skein::cli {

// --- shared by several commands (cli_common.cc)

// A scenario or variant name as one safe path element (no '/', no leading '.', at most 100 chars).
std::string path_element(const std::string& name);
// The default output folder of a run of `sc`: out/<prefix><scenario>[-<variant>].
std::string default_out(const cosim::Scenario& sc, const std::string& prefix = "");
// --seed: a whole number in [0, 2^64 − 1]; empty text = not given; std::invalid_argument otherwise.
std::optional<uint64_t> parse_seed(const std::string& text);
// --threads: a whole number from 1 to the machine's cores (std::thread::hardware_concurrency;
// 256 when it is unknown): more workers than cores only add overhead (issue 26), so they are
// refused with both numbers.
CLI::Validator threads_validator();
// "a,b,,c" → {a, b, c} (empty items dropped).
std::vector<std::string> split_commas(const std::string& s);
// Set by SIGINT/SIGTERM once stop_on_signals() ran: a run (or sweep) ends at its next step.
extern std::atomic<bool> g_stop_requested;
void stop_on_signals();

// `--max-wall-s`: a thread that sets g_stop_requested once `seconds` of wall time have passed
// (the run then ends as on SIGTERM: summary written, marked interrupted). seconds <= 0: no limit.
// Ends its thread when destroyed.
class WallClockLimit {
 public:
  explicit WallClockLimit(double seconds);
  ~WallClockLimit();
  WallClockLimit(const WallClockLimit&) = delete;
  WallClockLimit& operator=(const WallClockLimit&) = delete;
  bool fired() const { return fired_.load(); }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool done_ = false;
  std::atomic<bool> fired_{false};
  std::thread thread_;
};

// --- the commands, in the order `skein --help` lists them

struct RunCommand {
  CLI::App* cmd = nullptr;
  std::string file, variant, out;
  std::vector<std::string> sets;
  std::string seed;
  bool video = false, no_render = false, overwrite = false, quiet = false, strict = false;
  bool allow_long = false;
  int threads = 1;
  double max_wall_s = 0.0;  // 0: no limit
};
void add_run(CLI::App& app, RunCommand& c);
int run_main(const RunCommand& c);

struct CompareCommand {
  CLI::App* cmd = nullptr;
  std::vector<std::string> files;
  std::string variants, out;
  std::vector<std::string> sets;
  std::string seed;
  bool overwrite = false, quiet = false, no_render = false;
  int threads = 1;
};
void add_compare(CLI::App& app, CompareCommand& c);
int compare_main(const CompareCommand& c);

struct CheckCommand {
  CLI::App* cmd = nullptr;
  std::string file, variant;
  std::vector<std::string> sets;
  bool allow_long = false;
};
void add_check(CLI::App& app, CheckCommand& c);
int check_main(const CheckCommand& c);

struct MonodromyCommand {
  CLI::App* cmd = nullptr;
  std::string file, variant;
  std::vector<std::string> sets;
};
void add_monodromy(CLI::App& app, MonodromyCommand& c);
int monodromy_main(const MonodromyCommand& c);

struct IdentifyCommand {
  CLI::App* cmd = nullptr;
  std::string file, variant, out, seed;
  std::vector<std::string> sets;
  double safety_factor = 1.2;
  bool keep_kicks = false;
  bool quiet = false;
};
void add_identify(CLI::App& app, IdentifyCommand& c);
int identify_main(const IdentifyCommand& c);

struct SweepCommand {
  CLI::App* cmd = nullptr;
  std::string file, variants = "all", seeds, out, keep = "failing";
  std::vector<std::string> grid, sets;
  int jobs = 0;
  double timeout_s = 0.0;
  bool quiet = false, no_plots = false, keep_going = false;
};
void add_sweep(CLI::App& app, SweepCommand& c);
int sweep_main(const SweepCommand& c);

struct GenerateCommand {
  CLI::App* cmd = nullptr;
  CLI::App* fleet = nullptr;
  CLI::App* city = nullptr;
  cosim::FleetGenSpec f;
  cosim::CityGenSpec c;
  std::string out, seed;
  bool overwrite = false;
};
void add_generate(CLI::App& app, GenerateCommand& c);
int generate_main(const GenerateCommand& c);

struct PlotCommand {
  CLI::App* cmd = nullptr;
  std::string run, out, format;
};
void add_plot(CLI::App& app, PlotCommand& c);
// Refuses (std::invalid_argument) a RUN that is not a run folder, before Python is involved; then
// replaces the process with skein.plot, and returns (2) only when the interpreter cannot start.
int plot_main(const PlotCommand& c);

struct ExportCommand {
  CLI::App* cmd = nullptr;
  std::string run, format, path = "flown", out, vehicles;
  double tolerance_m = 0.02, piece_s = 2.0, accel_tolerance_mps2 = 3.0;
  bool allow_over_limits = false, overwrite = false;
};
void add_export(CLI::App& app, ExportCommand& c);
// 0 written; 1 a check failed (a vehicle not fitted within the tolerance, or over its limits
// without --allow-over-limits): the report says which, nothing is written.
int export_main(const ExportCommand& c);
struct ViewCommand {
  CLI::App* cmd = nullptr;
  std::string folder, out;
};
void add_view(CLI::App& app, ViewCommand& c);
// A run folder → its viewer.html; a sweep folder → index.html and the kept runs' viewers. Bad
// input (a missing or malformed file, a foreign run) throws skein::InputError: exit 2.
int view_main(const ViewCommand& c);

}  // namespace skein::cli
