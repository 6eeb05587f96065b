// Update schedules (P2, P13; controller.md §1). Integer ticks only.
#pragma once

#include <cstdint>
#include <vector>

namespace skein::controller {

enum class Scheme {
  multiplexed,   // σ(k mod L) updates at tick k and applies at once (the paper's MMPC)
  simultaneous,  // Scheme 1: every L ticks all vehicles solve from the same measured states,
                 // with neighbours' plans from the previous cycle, and all apply at once
  centralized,   // one MIQP over the whole fleet every L ticks
};
const char* to_string(Scheme scheme);

// σ = (s_0, …, s_{L−1}); each entry one vehicle or a group of vehicles (Sec. 7).
class UpdateSchedule {
 public:
  UpdateSchedule() = default;
  // Throws std::invalid_argument if the sequence is empty, an entry is empty, an index is out of
  // range, an entry repeats a vehicle, or a vehicle never updates.
  UpdateSchedule(std::vector<std::vector<int>> sequence, int vehicle_count);

  int period() const { return static_cast<int>(sequence_.size()); }   // L
  const std::vector<std::vector<int>>& sequence() const { return sequence_; }
  // Vehicles that solve at tick k under `scheme` (multiplexed: σ(k mod L); the others: all
  // vehicles when k mod L = 0, none otherwise).
  std::vector<int> updating_at(int64_t tick, Scheme scheme) const;
  // Vehicle i's prediction steps, in ticks, for a solve at tick k: Δ_i(k), Δ_i(k+Δ_i(k)), …,
  // `count` of them — the gaps between i's consecutive updates, periodic when uneven. For the
  // simultaneous and centralized schemes every step is L ticks.
  std::vector<int64_t> step_ticks(int vehicle, int64_t tick, int count, Scheme scheme) const;
  // Per-vehicle gap pattern over one period starting at its first update in the period.
  std::vector<int64_t> gaps(int vehicle) const;

 private:
  std::vector<std::vector<int>> sequence_;
  int vehicle_count_ = 0;
};

}  // namespace skein::controller
