# Vehicle models, periodic LQ, invariant sets, tightening, the MIQP solver, the per-vehicle MPC,
# neighbour graph, schedules and the task manager. Never includes sim/ or Bullet.
skein_library(controller
  PUBLIC_DEPS Eigen3::Eigen skein::geometry
  PRIVATE_DEPS PkgConfig::SKEIN_CLP)
# Bonmin is a reference backend for tests and benchmarks only (slow, not thread-safe).
add_subdirectory(bonmin)
