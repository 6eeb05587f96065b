// Regression driver for a fuzz target, without libFuzzer: feeds files through the target's
// LLVMFuzzerTestOneInput in the ordinary build, so every input a campaign found stays a test.
//
//   <target>_fuzz_regression [--seeds] [--timeout-s S] [--rss-limit-mb M] FILE|DIR...
//
// --seeds: the following files are seed files (scenarios/*.yaml, assets/**) and go through the
// target's seed_to_input() first; otherwise a file is a raw input as libFuzzer saved it.
// Folders are walked recursively in sorted order; README* files in them are skipped.
// An exception escaping the entry point, an input slower than the timeout (libFuzzer's -timeout)
// or a peak RSS above the limit (-rss_limit_mb) fails the run; every input is still tried.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_support.h"

namespace {

struct Input {
  std::filesystem::path file;
  bool seed = false;
};

long peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;  // ru_maxrss is in KiB on Linux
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
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const std::vector<uint8_t> bytes =
          in.seed ? skein::fuzz::seed_to_input(in.file) : skein::fuzz::read_file_bytes(in.file);
      LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "  FINDING: exception escaped: %s\n", e.what());
      ++failures;
      continue;
    } catch (...) {
      std::fprintf(stderr, "  FINDING: non-std exception escaped\n");
      ++failures;
      continue;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s > timeout_s) {
      std::fprintf(stderr, "  FINDING: took %.1f s (limit %.1f s)\n", s, timeout_s);
      ++failures;
    }
    if (peak_rss_mb() > rss_limit_mb) {
      std::fprintf(stderr, "  FINDING: peak RSS %ld MB (limit %ld MB)\n", peak_rss_mb(), rss_limit_mb);
      ++failures;
    }
  }
  std::fprintf(stderr, "fuzz regression: %zu inputs, %d findings\n", inputs.size(), failures);
  return failures == 0 ? 0 : 1;
}
