// One child process with a time limit: how the sweep runs `skein run` (the same code path as the
// command; a run that crashes or hangs costs that run, never the sweep).
#pragma once

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

namespace skein::sweep {

struct ProcessResult {
  enum class End : std::uint8_t { exited, signalled, timed_out, interrupted, spawn_failed };
  End end = End::spawn_failed;
  int code = 0;         // the exit status (exited) or the signal number (signalled)
  double wall_s = 0.0;  // from fork to reaped
  std::string error;    // spawn_failed: why
};

// Runs argv (argv[0] is the executable's path) with stdin from /dev/null and stdout + stderr into
// `log` (created or truncated), in its own process group, killed by the kernel if the calling
// thread dies (PR_SET_PDEATHSIG: a SIGKILLed sweep leaves no orphans). timeout_s > 0: the group
// is SIGKILLed after that long. `stop` set: the group gets SIGTERM (then SIGKILL after 2 s).
// Waits on a pidfd (exact wake-up, no polling interval added to short runs).
ProcessResult run_process(const std::vector<std::string>& argv, const std::filesystem::path& log,
                          double timeout_s, const std::atomic<bool>* stop);

// The last `max_lines` lines of a text file ("" if it cannot be read).
std::string tail_lines(const std::filesystem::path& file, int max_lines);

}  // namespace skein::sweep
