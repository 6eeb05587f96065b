// Update schedules (controller.md §1).
#include "controller/schedule.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace skein::controller {

const char* to_string(Scheme scheme) {
  switch (scheme) {
    case Scheme::multiplexed: return "multiplexed";
    case Scheme::simultaneous: return "simultaneous";
    case Scheme::centralized: return "centralized";
  }
  return "unknown";
}

UpdateSchedule::UpdateSchedule(std::vector<std::vector<int>> sequence, int vehicle_count)
    : sequence_(std::move(sequence)), vehicle_count_(vehicle_count) {
  if (sequence_.empty()) throw std::invalid_argument("update_sequence is empty");
  std::vector<int> seen(static_cast<size_t>(std::max(vehicle_count, 0)), 0);
  for (size_t j = 0; j < sequence_.size(); ++j) {
    const auto& e = sequence_[j];
    if (e.empty()) throw std::invalid_argument("update_sequence[" + std::to_string(j) + "] is empty");
    for (size_t a = 0; a < e.size(); ++a) {
      if (e[a] < 0 || e[a] >= vehicle_count)
        throw std::invalid_argument("update_sequence[" + std::to_string(j) + "] has vehicle " +
                                    std::to_string(e[a]) + " (fleet has " + std::to_string(vehicle_count) + ")");
      for (size_t b = 0; b < a; ++b)
        if (e[b] == e[a])
          throw std::invalid_argument("update_sequence[" + std::to_string(j) + "] repeats vehicle " +
                                      std::to_string(e[a]));
      seen[static_cast<size_t>(e[a])] = 1;
    }
  }
  for (int i = 0; i < vehicle_count; ++i)
    if (!seen[static_cast<size_t>(i)])
      throw std::invalid_argument("update_sequence never updates vehicle " + std::to_string(i));
}

std::vector<int> UpdateSchedule::updating_at(int64_t tick, Scheme scheme) const {
  const int64_t L = period();
  if (L == 0 || tick < 0) return {};
  if (scheme == Scheme::multiplexed) return sequence_[static_cast<size_t>(tick % L)];
  if (tick % L != 0) return {};
  std::vector<int> all(static_cast<size_t>(vehicle_count_));
  for (int i = 0; i < vehicle_count_; ++i) all[static_cast<size_t>(i)] = i;
  return all;
}

static bool in_entry(const std::vector<int>& e, int v) { return std::find(e.begin(), e.end(), v) != e.end(); }

std::vector<int64_t> UpdateSchedule::step_ticks(int vehicle, int64_t tick, int count, Scheme scheme) const {
  const int64_t L = period();
  std::vector<int64_t> out;
  if (scheme != Scheme::multiplexed) {
    out.assign(static_cast<size_t>(std::max(count, 0)), L);
    return out;
  }
  int64_t k = tick;
  for (int c = 0; c < count; ++c) {
    int64_t gap = 1;
    while (gap <= L && !in_entry(sequence_[static_cast<size_t>((k + gap) % L)], vehicle)) ++gap;
    if (gap > L) gap = L;  // unreachable for a validated schedule
    out.push_back(gap);
    k += gap;
  }
  return out;
}

std::vector<int64_t> UpdateSchedule::gaps(int vehicle) const {
  const int64_t L = period();
  int64_t first = 0;
  while (first < L && !in_entry(sequence_[static_cast<size_t>(first)], vehicle)) ++first;
  std::vector<int64_t> g;
  if (first == L) return g;
  int64_t k = first;
  do {
    int64_t gap = 1;
    while (!in_entry(sequence_[static_cast<size_t>((k + gap) % L)], vehicle)) ++gap;
    g.push_back(gap);
    k += gap;
  } while (k % L != first);
  return g;
}

}  // namespace skein::controller
