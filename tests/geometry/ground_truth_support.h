// Random-pose agreement campaign between the FCL checker and the exact references, shared by the
// fast test (10 000 poses per asset and shape) and the slow test (100 000).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "geometry/ground_truth.h"
#include "tests/geometry/reference_support.h"

namespace skein::geometry::test {

struct AgreementStats {
  int n = 0;
  int separated = 0;
  int overlapping = 0;
  int collision_mismatches = 0;
  int fcl_failures = 0;
  double max_distance_error_m = 0;  // over separated poses
  double max_depth_error_m = 0;     // over overlapping poses (FCL's EPA vs exact depth)
  std::string first_failure;
};

const std::vector<std::string>& obstacle_assets();
ConvexPolytope load_obstacle(const std::string& name);

// n poses of a sphere (r = 0.15 m) or a box (0.3 x 0.2 x 0.1 m, random orientation) around the
// asset, FCL (through GroundTruth) against the exact reference.
AgreementStats compare_random_poses(const std::string& asset_name, bool box_vehicle, int n,
                                    uint64_t seed);

}  // namespace skein::geometry::test
