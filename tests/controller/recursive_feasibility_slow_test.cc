// The 1000-instance versions of recursive_feasibility_test.cc (label "slow", ~3 min).
#include <cstdlib>

#include "tests/controller/recursive_feasibility_support.h"

namespace skein::controller {
namespace {

TEST(RecursiveFeasibility, CandidateFeasibleAtEveryVertex1000) { candidate_feasible_over(1000); }
// The lag state and the tube check 1024 vertices per instance (4× the [p; v] settings): 300
// instances each here (~3 and ~2 min); SKEIN_RF_SLOW_INSTANCES=1000 runs the campaign
// docs/robust_design.md §9.4 quotes.
int lag_slow_instances() {
  const char* env = std::getenv("SKEIN_RF_SLOW_INSTANCES");
  const int n = env == nullptr ? 0 : std::atoi(env);
  return n >= 20 ? n : 300;
}
TEST(RecursiveFeasibility, LagStateCandidateFeasibleAtEveryVertexSlow) {
  candidate_feasible_over(lag_slow_instances(), lag_configs(), "lag state, hover ingredient on");
}
TEST(RecursiveFeasibility, TubeCandidateFeasibleAtEveryVertexSlow) {
  candidate_feasible_over(lag_slow_instances(), tube_configs(), "the tube, hover ingredient on");
}
TEST(RecursiveFeasibility, IndependentUnionGridRowsAgree1000) { union_grid_over(1000); }
TEST(RecursiveFeasibility, ConnectivityOnBothSidesKeepsTheCandidate1000) {
  connectivity_over(1000, false);
}

}  // namespace
}  // namespace skein::controller
