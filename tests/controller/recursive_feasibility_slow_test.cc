// The slow label's slices of recursive_feasibility_test.cc: 200 more instances per claim, drawn
// past the default tests' (instances 200-399; the default tests draw from 0), so together CI
// checks 400 instances per setting and no claim rests on more than 200 in one test (CI carries a
// bounded slice; the long campaigns are in docs/robust_design.md §9.4 and docs/results.md).
// SKEIN_RF_SLOW_INSTANCES=N (≥ 20) runs the campaign instead: instances 0 to N-1, e.g.
//   SKEIN_RF_SLOW_INSTANCES=1000 build/tests/controller/controller_slow_test
//     --gtest_filter='RecursiveFeasibility.*Slow'
#include <cstdlib>

#include "tests/controller/recursive_feasibility_support.h"

namespace skein::controller {
namespace {

struct Slice {
  int first = 200;
  int count = 200;
};
Slice slow_slice() {
  const char* env = std::getenv("SKEIN_RF_SLOW_INSTANCES");
  const int n = env == nullptr ? 0 : std::atoi(env);
  if (n >= 20) return {0, n};
  return {};
}

TEST(RecursiveFeasibility, CandidateFeasibleAtEveryVertexSlow) {
  const Slice s = slow_slice();
  candidate_feasible_over(s.count, main_configs(), "hover ingredient on", s.first);
}
// The lag state and the tube check 1024 vertices per instance (4× the [p; v] settings).
TEST(RecursiveFeasibility, LagStateCandidateFeasibleAtEveryVertexSlow) {
  const Slice s = slow_slice();
  candidate_feasible_over(s.count, lag_configs(), "lag state, hover ingredient on", s.first);
}
TEST(RecursiveFeasibility, TubeCandidateFeasibleAtEveryVertexSlow) {
  const Slice s = slow_slice();
  candidate_feasible_over(s.count, tube_configs(), "the tube, hover ingredient on", s.first);
}
TEST(RecursiveFeasibility, IndependentUnionGridRowsAgreeSlow) {
  const Slice s = slow_slice();
  union_grid_over(s.count, s.first);
}
TEST(RecursiveFeasibility, ConnectivityOnBothSidesKeepsTheCandidateSlow) {
  const Slice s = slow_slice();
  connectivity_over(s.count, false, s.first);
}

}  // namespace
}  // namespace skein::controller
