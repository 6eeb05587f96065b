# Poses, convex polytopes, mesh loading and hulls, FCL ground truth, line of sight.
skein_library(geometry
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS fcl ccd Qhull::qhullcpp Qhull::qhull_r assimp::assimp)
