# The Bonmin MIQP backend (big-M form): used by tests and benchmarks to cross-check the
# branch-and-bound, never by the simulator itself.
skein_library(controller_bonmin
  PUBLIC_DEPS skein::controller
  PRIVATE_DEPS PkgConfig::SKEIN_BONMIN)
