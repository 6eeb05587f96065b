# The generic MIQP over disjunctions (controller.md §7): problem, settings, result, the
# branch-and-bound and its node-QP backends. Knows nothing of the MPC; the controller uses it.
skein_library(solver
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::SKEIN_CLP)
# Bonmin is a reference backend for tests and benchmarks only (slow, not thread-safe), and optional.
add_subdirectory(bonmin)
