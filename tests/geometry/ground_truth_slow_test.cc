// The full agreement campaign: >= 100 000 random poses of every asset against a sphere and a
// box (the fast binary runs 10 000 of each). Label "slow"; takes about two minutes in Release.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "tests/geometry/ground_truth_support.h"

namespace skein::geometry {
namespace {

constexpr int kPoses = 100000;

class RandomPosesFull : public ::testing::TestWithParam<std::string> {};

// ≥ 100 000 random poses of one asset against a sphere or a box: FCL vs the exact reference.
void expect_agreement_on_random_poses(const std::string& asset, bool box, uint64_t seed) {
  const auto st = test::compare_random_poses(asset, box, kPoses, seed);
  EXPECT_EQ(st.n, kPoses);
  EXPECT_EQ(st.collision_mismatches, 0) << st.first_failure;
  EXPECT_EQ(st.fcl_failures, 0);
  EXPECT_LE(st.max_distance_error_m, 1e-6) << st.first_failure;
  EXPECT_LE(st.max_depth_error_m, 1e-6);
  std::printf(
      "%s %s: %d separated, %d overlapping, max distance error %.3g m, max depth error %.3g m\n",
      asset.c_str(), box ? "box" : "sphere", st.separated, st.overlapping, st.max_distance_error_m,
      st.max_depth_error_m);
}

TEST_P(RandomPosesFull, SphereAgreesWithExactReference) {
  expect_agreement_on_random_poses(GetParam(), false, 99);
}

TEST_P(RandomPosesFull, BoxAgreesWithExactReference) {
  expect_agreement_on_random_poses(GetParam(), true, 98);
}

INSTANTIATE_TEST_SUITE_P(Assets, RandomPosesFull, ::testing::ValuesIn(test::obstacle_assets()),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (auto& c : s) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return s;
                         });

}  // namespace
}  // namespace skein::geometry
