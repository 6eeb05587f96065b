// What several `skein` commands share: safe folder names, --seed, comma lists, the stop flag.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

#include "app/cli.h"
#include "core/input_error.h"
#include "cosim/scenario.h"

namespace skein::cli {

// A scenario or variant name as one safe path element: nothing written outside out/ (a name such
// as "../../escaped" once put the default folder outside it).
std::string path_element(const std::string& name) {
  std::string s;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    s += ok ? c : '_';
  }
  while (!s.empty() && s.front() == '.') s.erase(s.begin());
  return s.empty() ? "scenario" : s.substr(0, 100);
}

// Appended piece by piece: `"lit" + std::string&&` here set off GCC 12's false -Wrestrict.
std::string default_out(const cosim::Scenario& sc, const std::string& prefix) {
  std::string out = "out/";
  out += prefix;
  out += path_element(sc.name);
  if (!sc.variant.empty()) {
    out += '-';
    out += path_element(sc.variant);
  }
  return out;
}

// --seed: a whole number in [0, 2^64 − 1], refused by name otherwise (CLI11 once wrapped −1 and
// 99999999999999999999 silently to 18446744073709551615).
std::optional<uint64_t> parse_seed(const std::string& text) {
  if (text.empty()) return std::nullopt;
  bool digits = text.size() <= 20;
  for (char c : text) digits = digits && c >= '0' && c <= '9';
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = digits ? std::strtoull(text.c_str(), &end, 10) : 0;
  if (!digits || errno == ERANGE || end == nullptr || *end != '\0')
    throw skein::InputError("--seed " + text +
                            ": must be a whole number from 0 to 18446744073709551615");
  return static_cast<uint64_t>(v);
}

CLI::Validator threads_validator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const unsigned hw = std::thread::hardware_concurrency();
        const long cores = hw > 0 ? static_cast<long>(hw) : 256;
        char* end = nullptr;
        errno = 0;
        const long n = std::strtol(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || errno != 0 || n < 1)
          return "must be a whole number of workers, at least 1, got " + text;
        if (n > cores)
          return "must be at most the " + std::to_string(cores) + " cores of this machine (" +
                 (hw > 0 ? "std::thread::hardware_concurrency" : "unknown: at most 256") +
                 "), got " + text + ": more workers than cores only add overhead";
        return "";
      },
      "1..cores");
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// SIGINT/SIGTERM end a run cleanly at its next physics step (summary marked "interrupted"). The
// handler may only touch a lock-free atomic, hence this one process-wide flag (the app's only one).
std::atomic<bool> g_stop_requested{false};

namespace {
extern "C" void request_stop(int) { g_stop_requested.store(true); }
}  // namespace

void stop_on_signals() {
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
}

WallClockLimit::WallClockLimit(double seconds) {
  if (!(seconds > 0)) return;
  thread_ = std::thread([this, seconds] {
    std::unique_lock<std::mutex> lock(m_);
    if (!cv_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return done_; })) {
      fired_.store(true);
      g_stop_requested.store(true);
    }
  });
}

WallClockLimit::~WallClockLimit() {
  {
    std::lock_guard<std::mutex> lock(m_);
    done_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

}  // namespace skein::cli
