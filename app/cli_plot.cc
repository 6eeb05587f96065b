// `skein plot`: the time-series plots of a run folder are the Python package's (skein.plot,
// matplotlib; docs/python.md), run by the interpreter the package was built for.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli.h"
#include "core/input_error.h"

namespace skein::cli {

void add_plot(CLI::App& app, PlotCommand& c) {
  auto* plt = app.add_subcommand(
      "plot",
      "Time-series plots of a run folder: clearances with the tightened margins, formation "
      "error, speed and acceleration against their limits, solve times, commanded against flown "
      "position, kicks; one PNG each and an index.html with the summary table (Python package "
      "and python3-matplotlib; docs/python.md)");
  c.cmd = plt;
  plt->add_option("RUN", c.run,
                  "Run folder (written by skein run --out, or skein.run(..., out=...))")
      ->required();
  plt->add_option("--out", c.out, "Folder for the plots and index.html (default RUN/plots)");
  plt->add_option("--format", c.format,
                  "Image format of the plots: png (default) or svg (index.html shows either)")
      ->check(CLI::IsMember({"png", "svg"}));
}

// The folder is checked here first, with skein.plot's words, so that these refusals do not depend
// on Python (the sanitizer build has no package; docs/hostile_input.md runs there too).
namespace {

void check_plot_folder(const std::string& run) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(run, ec)) throw skein::InputError(run + ": no such folder");
  if (!fs::is_directory(run, ec))
    throw skein::InputError(
        run + ": not a folder (expected a run folder: skein run --out DIR writes one)");
  static const char* const kRunFiles[] = {"summary.json", "trajectory.csv", "clearances.csv",
                                          "commands.csv", "solves.csv",     "disturbances.csv",
                                          "events.jsonl"};
  std::string names;
  for (const char* f : kRunFiles) {
    if (fs::exists(fs::path(run) / f, ec)) return;
    names += std::string(names.empty() ? "" : ", ") + f;
  }
  // a compare or sweep folder holds run folders: name them
  std::vector<std::string> runs;
  for (const auto& e : fs::directory_iterator(run, ec))
    if (e.is_directory(ec) && fs::exists(e.path() / "summary.json", ec))
      runs.push_back(e.path().filename().string());
  std::sort(runs.begin(), runs.end());
  std::string hint;
  for (std::size_t i = 0; i < runs.size() && i < 5; ++i)
    hint += (i ? ", " : "; it holds run folders: ") + runs[i];
  if (runs.size() > 5) hint += ", ...";
  throw skein::InputError(run + ": not a run folder (none of " + names +
                          "; skein run --out DIR writes one)" + hint);
}

}  // namespace

// This replaces the process with the interpreter: SKEIN_PYTHON if set, else the one the package
// was built for, with this build's package (or SKEIN_PYTHON_PACKAGE_DIR's) first on PYTHONPATH (as
// scripts/setup.sh's skein.pth points at it). Returns only when the interpreter cannot be started
// (exit 2, said why).
int plot_main(const PlotCommand& c) {
  // options first, then "--": a run folder whose name starts with '-' stays a folder
  std::vector<std::string> args;
  if (!c.out.empty()) args.insert(args.end(), {"--out", c.out});
  if (!c.format.empty()) args.insert(args.end(), {"--format", c.format});
  args.insert(args.end(), {"--", c.run});
  check_plot_folder(c.run);
#ifdef SKEIN_PYTHON_EXECUTABLE
  std::string python = SKEIN_PYTHON_EXECUTABLE;
#else
  std::string python = "python3";
#endif
  if (const char* p = std::getenv("SKEIN_PYTHON"); p != nullptr && *p != '\0') python = p;
  // the folder holding the package: this build's, unless SKEIN_PYTHON_PACKAGE_DIR names
  // another (the wheel's launcher names the installed package, so that a wheel's `skein plot`
  // never imports the build tree it was made from)
  std::string pkg;
#ifdef SKEIN_PYTHON_DIR
  pkg = SKEIN_PYTHON_DIR;
#endif
  if (const char* d = std::getenv("SKEIN_PYTHON_PACKAGE_DIR"); d != nullptr && *d != '\0') pkg = d;
  if (!pkg.empty() && std::filesystem::exists(std::filesystem::path(pkg) / "skein" / "plot.py")) {
    const char* old = std::getenv("PYTHONPATH");
    const std::string path = old != nullptr && *old != '\0' ? pkg + ":" + old : pkg;
    setenv("PYTHONPATH", path.c_str(), 1);
  }
  // an import that fails (package not built, numpy or matplotlib missing) is said in one line
  static const char* const kScript =
      "import sys\n"
      "try:\n"
      "    import skein.plot as p\n"
      "except ImportError as e:\n"
      "    sys.stderr.write('skein: error: plot: cannot import the skein Python package with '\n"
      "        + sys.executable + ' (' + str(e) + '); build it (cmake --build build --target '\n"
      "        'skein_python, or scripts/setup.sh) or set SKEIN_PYTHON to an interpreter that '\n"
      "        'has it\\n')\n"
      "    sys.exit(2)\n"
      "sys.exit(p.main(sys.argv[1:], prog='skein plot'))\n";
  std::vector<char*> argv;
  argv.push_back(python.data());
  std::string dash_c = "-c", script = kScript;
  argv.push_back(dash_c.data());
  argv.push_back(script.data());
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  execvp(python.c_str(), argv.data());
  const int err = errno;
  std::fprintf(stderr,
               "skein: error: plot needs Python 3 with numpy and matplotlib (Debian: apt-get "
               "install python3-matplotlib, or scripts/setup.sh): cannot run '%s': %s\n",
               python.c_str(), std::strerror(err));
  return 2;
}

}  // namespace skein::cli
