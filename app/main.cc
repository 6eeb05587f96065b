// The `skein` command-line tool: run, compare, check, monodromy (docs/cosim.md) and identify
// (docs/identify.md), sweep (docs/sweep.md), generate (docs/scenarios.md), plot (docs/python.md:
// the Python package's skein.plot, run by the interpreter the package was built for), export
// (docs/export.md), view (docs/viewer.md: the browser viewer of a run, the dashboard of a sweep).
// This file builds the CLI11 app, dispatches to the commands (app/cli.h: one file per command
// group) and maps exceptions to exit codes (exit_code_of).
//
// Exit codes: 0 the command ran (for `run`/`compare`: the simulation finished, whatever its
// verdict, unless --strict); 1 --strict and a success criterion failed; 2 bad input (refused
// before any run, the message says what and where; bad command lines too); 3 an unexpected
// internal error; 130 a run stopped by SIGINT/SIGTERM (its outputs and summary are written).
// `plot`: 0 written, 2 a bad run folder or no usable Python (numpy, matplotlib, the package), 3
// an internal error of skein.plot. `export`: 0 written, 1 a check of the export failed (fit
// tolerance, v_max / a_max without --allow-over-limits; nothing written), 2 bad input.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

#include "app/cli.h"
#include "core/input_error.h"
#include "skein_version.h"

namespace {

using namespace skein::cli;

const char* const kCommands[] = {"run",   "compare",  "check", "monodromy", "identify",
                                 "sweep", "generate", "plot",  "export",    "view"};

// The one place an exception of a command becomes its exit code (the contract above): bad input
// (skein::InputError, core/input_error.h) 2, anything else an internal error, 3 — a broken
// precondition (std::invalid_argument from an API's own checks) included; the message goes to
// stderr.
template <class Command>
int exit_code_of(Command&& command) {
  try {
    return command();
  } catch (const skein::InputError& e) {
    std::fprintf(stderr, "skein: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skein: internal error: %s\n", e.what());
    return 3;
  }
}

// Parses the command line; returns an exit code when there is nothing to run (help, version, a
// bad command line), -1 when a command was parsed.
int parse_command_line(CLI::App& app, int argc, char** argv) {
  // an unknown command is named (CLI11 would only say that a subcommand is required)
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const char* c : kCommands) known = known || std::string(argv[1]) == c;
    if (!known) {
      std::fprintf(stderr,
                   "skein: error: unknown command '%s' (commands: run, compare, check, monodromy, "
                   "identify, sweep, generate, plot, export, view; see --help)\n",
                   argv[1]);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // bad command lines are bad input: exit 2, as documented (CLI11's own codes are 100-111)
    std::fprintf(stderr, "skein: error: %s (see skein --help)\n", e.what());
    return 2;
  }
  return -1;
}

// The tool: builds the app, parses the command line, runs the command.
int run_cli(int argc, char** argv) {
  CLI::App app{
      "skein: multi-UAV formation-flight co-simulation (Bullet physics, FCL ground truth, "
      "multiplexed robust decentralized MPC, offscreen video)"};
  app.require_subcommand(1);
  // `skein --version` prints "skein X.Y.Z" (the flag's callback runs before the subcommand check)
  app.set_version_flag("--version", std::string("skein ") + SKEIN_VERSION_STRING);

  // declared in the order `skein --help` lists them
  RunCommand run;
  CompareCommand cmp;
  CheckCommand chk;
  MonodromyCommand mono;
  IdentifyCommand idf;
  SweepCommand swp;
  GenerateCommand gen;
  PlotCommand plt;
  ExportCommand exp;
  ViewCommand viw;
  add_run(app, run);
  add_compare(app, cmp);
  add_check(app, chk);
  add_monodromy(app, mono);
  add_identify(app, idf);
  add_sweep(app, swp);
  add_generate(app, gen);
  add_plot(app, plt);
  add_export(app, exp);
  add_view(app, viw);

  if (const int code = parse_command_line(app, argc, argv); code >= 0) return code;
  return exit_code_of([&] {
    if (*plt.cmd) return plot_main(plt);
    if (*run.cmd) return run_main(run);
    if (*cmp.cmd) return compare_main(cmp);
    if (*chk.cmd) return check_main(chk);
    if (*mono.cmd) return monodromy_main(mono);
    if (*swp.cmd) return sweep_main(swp);
    if (*idf.cmd) return identify_main(idf);
    if (*gen.cmd) return generate_main(gen);
    if (*exp.cmd) return export_main(exp);
    if (*viw.cmd) return view_main(viw);
    return 0;
  });
}

}  // namespace

// Building the CLI11 app can throw too (CLI::ConstructionError for a bad option name,
// std::bad_alloc): such an exception goes through the same contract as a command's, not out of
// main (std::terminate).
int main(int argc, char** argv) {
  return exit_code_of([&] { return run_cli(argc, argv); });
}
