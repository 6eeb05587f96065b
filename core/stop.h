// Stopping a long stage on request (SIGINT/SIGTERM, `--max-wall-s`, Python's Ctrl-C): a stage
// that can run for more than a fraction of a second polls a StopToken and, when a stop was
// requested, throws Interrupted naming itself. The run catches it and writes its summary marked
// interrupted (cosim/run.h), so a stop loses nothing done so far and waits only for the stages
// that cannot poll (one node QP, FCL building a convex: docs/cosim.md "Stopping"). The flag is
// owned by whoever handles the signal (the CLI's one lock-free atomic); a default token never
// stops.
#pragma once

#include <atomic>
#include <stdexcept>
#include <string>
#include <utility>

namespace skein {

class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(std::string stage)
      : std::runtime_error("interrupted during " + stage), stage_(std::move(stage)) {}
  const std::string& stage() const { return stage_; }  // e.g. "reading mesh file 'rock.stl'"

 private:
  std::string stage_;
};

struct StopToken {
  const std::atomic<bool>* flag = nullptr;
  bool requested() const { return flag != nullptr && flag->load(std::memory_order_relaxed); }
  // Throws Interrupted(stage) if a stop was requested.
  void check(const std::string& stage) const {
    if (requested()) throw Interrupted(stage);
  }
};

}  // namespace skein
