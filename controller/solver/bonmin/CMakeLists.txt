# The Bonmin MIQP backend (big-M form): used by tests and benchmarks to cross-check the
# branch-and-bound, never by the simulator itself. Optional: without Bonmin a stub reports
# bonmin_available() = false and the tests that compare against it skip.
if(SKEIN_HAVE_BONMIN)
  add_library(skein_solver_bonmin STATIC bonmin_solver.cc)
  target_link_libraries(skein_solver_bonmin PRIVATE PkgConfig::SKEIN_BONMIN)
else()
  add_library(skein_solver_bonmin STATIC bonmin_unavailable.cc)
endif()
target_include_directories(skein_solver_bonmin PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skein_solver_bonmin PUBLIC skein::solver PRIVATE skein_warnings)
add_library(skein::solver_bonmin ALIAS skein_solver_bonmin)
