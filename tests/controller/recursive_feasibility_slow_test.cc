// The 1000-instance versions of recursive_feasibility_test.cc (label "slow", ~3 min).
#include "tests/controller/recursive_feasibility_support.h"

namespace skein::controller {
namespace {

TEST(RecursiveFeasibility, CandidateFeasibleAtEveryVertex1000) { candidate_feasible_over(1000); }
TEST(RecursiveFeasibility, LagStateCandidateFeasibleAtEveryVertex1000) {
  candidate_feasible_over(1000, lag_configs(), "lag state, hover ingredient on");
}
TEST(RecursiveFeasibility, TubeCandidateFeasibleAtEveryVertex1000) {
  candidate_feasible_over(1000, tube_configs(), "the tube, hover ingredient on");
}
TEST(RecursiveFeasibility, IndependentUnionGridRowsAgree1000) { union_grid_over(1000); }
TEST(RecursiveFeasibility, ConnectivityOnBothSidesKeepsTheCandidate1000) {
  connectivity_over(1000, false);
}

}  // namespace
}  // namespace skein::controller
