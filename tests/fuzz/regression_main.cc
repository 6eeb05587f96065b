// Regression driver for a fuzz target, without libFuzzer: feeds files through the target's
// LLVMFuzzerTestOneInput in the ordinary build, so every input a campaign found stays a test.
//
//   <target>_fuzz_regression [--seeds] [--timeout-s S] [--rss-limit-mb M] FILE|DIR...
//
// --seeds: the following files are seed files (scenarios/*.yaml, assets/**) and go through the
// target's seed_to_input() first; otherwise a file is a raw input as libFuzzer saved it.
// Folders are walked recursively in sorted order; README* files in them are skipped.
// Each input runs in a forked child, so that what libFuzzer would report is a plain non-zero exit
// here (ctest's WILL_FAIL cannot invert a signal): an exception escaping the entry point, a crash
// or an abort (a signal), a sanitizer report (exit code 1), an input slower than the timeout
// (libFuzzer's -timeout; the child is killed) or a peak RSS above the limit (-rss_limit_mb).
// Every input is still tried.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "tests/fuzz/fuzz_support.h"

namespace {

struct Input {
  std::filesystem::path file;
  bool seed = false;
};

// The child: 0 if the entry point returned, 1 if an exception escaped.
int run_one(const Input& in) {
  try {
    const std::vector<uint8_t> bytes =
        in.seed ? skein::fuzz::seed_to_input(in.file) : skein::fuzz::read_file_bytes(in.file);
    LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "  FINDING: exception escaped: %s\n", e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "  FINDING: non-std exception escaped\n");
    return 1;
  }
  return 0;
}

// Runs one input in a child; true if it is clean.
bool run_isolated(const Input& in, double timeout_s, long rss_limit_mb) {
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) {
    std::perror("fork");
    return false;
  }
  if (pid == 0) _exit(run_one(in));
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  rusage usage{};
  for (;;) {
    const pid_t r = wait4(pid, &status, WNOHANG, &usage);
    if (r == pid) break;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s > timeout_s) {
      kill(pid, SIGKILL);
      wait4(pid, &status, 0, &usage);
      std::fprintf(stderr, "  FINDING: still running after %.1f s (limit), killed\n", timeout_s);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  bool clean = true;
  if (WIFSIGNALED(status)) {
    std::fprintf(stderr, "  FINDING: killed by signal %d (%s)\n", WTERMSIG(status),
                 strsignal(WTERMSIG(status)));
    clean = false;
  } else if (WEXITSTATUS(status) != 0) {
    // 1 is also what ASan/UBSan exit with after a report (printed above by the child)
    std::fprintf(stderr, "  FINDING: exit code %d\n", WEXITSTATUS(status));
    clean = false;
  }
  const long rss_mb = usage.ru_maxrss / 1024;  // KiB on Linux
  if (rss_mb > rss_limit_mb) {
    std::fprintf(stderr, "  FINDING: peak RSS %ld MB (limit %ld MB)\n", rss_mb, rss_limit_mb);
    clean = false;
  }
  return clean;
}

}  // namespace

int main(int argc, char** argv) {
  double timeout_s = 10.0;
  long rss_limit_mb = 2048;
  bool seeds = false;
  std::vector<Input> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds") {
      seeds = true;
    } else if (a == "--timeout-s" && i + 1 < argc) {
      timeout_s = std::atof(argv[++i]);
    } else if (a == "--rss-limit-mb" && i + 1 < argc) {
      rss_limit_mb = std::atol(argv[++i]);
    } else if (std::filesystem::is_directory(a)) {
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::recursive_directory_iterator(a))
        if (e.is_regular_file() && e.path().filename().string().rfind("README", 0) != 0)
          files.push_back(e.path());
      std::sort(files.begin(), files.end());
      for (const auto& f : files) inputs.push_back({f, seeds});
    } else if (std::filesystem::is_regular_file(a)) {
      inputs.push_back({a, seeds});
    } else {
      std::fprintf(stderr, "fuzz regression: '%s' is neither a file nor a folder\n", a.c_str());
      return 2;
    }
  }
  if (inputs.empty()) {
    // an empty run would pass silently when a glob or a path is wrong
    std::fprintf(stderr, "fuzz regression: no inputs given\n");
    return 2;
  }

  int failures = 0;
  for (const Input& in : inputs) {
    std::fprintf(stderr, "[fuzz-regression] %s%s\n", in.file.c_str(), in.seed ? " (seed)" : "");
    if (!run_isolated(in, timeout_s, rss_limit_mb)) ++failures;
  }
  std::fprintf(stderr, "fuzz regression: %zu inputs, %d findings\n", inputs.size(), failures);
  return failures == 0 ? 0 : 1;
}
