# Plans for real vehicles (`skein export`, docs/export.md): a run folder's flown or planned paths
# as Crazyswarm2 piecewise-polynomial trajectories (fitted, checked against the limits) or plain
# CSV. Reads run folders only: no dependency on the simulation.
skein_library(exporter
  PUBLIC_DEPS skein::core Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
