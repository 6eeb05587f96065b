// Update sequences and schedules (P2, P13; controller.md §1). Integer ticks only.
//
// UpdateSequence is THE description of σ: parsed (from vehicle names or indices), validated once
// at construction, and typed thereafter. Everything that needs σ's gaps, its text or who updates
// at a tick asks this one type.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace skein::controller {

enum class Scheme {
  multiplexed,   // σ(k mod L) updates at tick k and applies at once (the paper's MMPC)
  simultaneous,  // Scheme 1: every L ticks all vehicles solve from the same measured states,
                 // with neighbours' plans from the previous cycle, and all apply at once
  centralized,   // one MIQP over the whole fleet every L ticks
  direct,        // no MPC: every tick each leader is commanded toward its target (a carrot at
                 // most v_max·k_d/k_p ahead per axis) and each wingman at its slot; no obstacle
                 // avoidance. The baseline that shows what the MPC adds.
};
const char* to_string(Scheme scheme);

// σ = (s_0, …, s_{L−1}); each entry one vehicle or a group of vehicles (Sec. 7), by index.
class UpdateSequence {
 public:
  UpdateSequence() = default;
  // Throws std::invalid_argument ("update_sequence[j] = v: why") if the sequence is empty, an
  // entry is empty, an index is out of range, an entry repeats a vehicle, or a vehicle never
  // updates.
  UpdateSequence(std::vector<std::vector<int>> entries, int vehicle_count);
  // The same from names, resolved against `vehicle_names` (an unknown name is an error that lists
  // the known ones).
  static UpdateSequence from_names(const std::vector<std::vector<std::string>>& entries,
                                   const std::vector<std::string>& vehicle_names);

  int period() const { return static_cast<int>(entries_.size()); }  // L
  int vehicle_count() const { return vehicle_count_; }
  const std::vector<std::vector<int>>& entries() const { return entries_; }
  bool empty() const { return entries_.empty(); }

  // Vehicles that solve at tick k under `scheme` (multiplexed: σ(k mod L); simultaneous and
  // centralized: all vehicles when k mod L = 0, none otherwise; direct: all, every tick).
  std::vector<int> updating_at(int64_t tick, Scheme scheme) const;
  // Vehicle i's prediction steps, in ticks, for a solve at tick k: Δ_i(k), Δ_i(k+Δ_i(k)), …,
  // `count` of them — the gaps between i's consecutive updates, periodic when uneven. For the
  // simultaneous and centralized schemes every step is L ticks.
  std::vector<int64_t> step_ticks(int vehicle, int64_t tick, int count, Scheme scheme) const;
  // Vehicle i's gaps over one period, starting at its first update in the period:
  // (1,2,3) → {3} for every vehicle; (1,2,1,3) → {2,2} for 1, {4} for 2 and 3.
  std::vector<int64_t> gaps(int vehicle) const;
  // Tick of vehicle i's first update within the period.
  int first_update(int vehicle) const;
  // "1,2,1,3" (1-based, as the paper writes σ; a group entry as {1 2}); with names, "leader,w1,…".
  std::string text() const;
  std::string text(const std::vector<std::string>& vehicle_names) const;

 private:
  UpdateSequence(std::vector<std::vector<int>> entries, int vehicle_count,
                 const std::vector<std::string>& names);
  std::vector<std::vector<int>> entries_;
  int vehicle_count_ = 0;
};

}  // namespace skein::controller
