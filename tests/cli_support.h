// For tests that run the `skein` executable: its exit status and its stdout + stderr together, run
// from the repository root (SKEIN_SOURCE_DIR), and scratch folders with a random name. The test
// binary defines SKEIN_EXECUTABLE (tests/<lib>/CMakeLists.txt).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

namespace skein::test {

struct CliResult {
  int status = -1;  // the exit status; -1 if the command could not start or died by a signal
  std::string out;  // stdout and stderr together
};

// Runs a shell command line and collects its output.
inline CliResult run_shell(const std::string& command) {
  CliResult r;
  FILE* p = popen(command.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

#ifdef SKEIN_EXECUTABLE
// `skein ARGS` from the repository root (ARGS is shell text: quote paths yourself).
inline CliResult run_skein(const std::string& args) {
  return run_shell("cd '" + std::string(SKEIN_SOURCE_DIR) + "' && '" +
                   std::string(SKEIN_EXECUTABLE) + "' " + args + " 2>&1");
}
#endif

// A new, empty folder under the temp directory: skein_<tag>_<random>.
inline std::filesystem::path scratch_dir(const std::string& tag) {
  std::random_device rd;
  std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("skein_" + tag + "_" + std::to_string(rd()));
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace skein::test
