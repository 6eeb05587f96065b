# Monte Carlo campaigns (`skein sweep`, docs/sweep.md): the definition, the sweep folder, the local
# worker pool and the MPI engine, the report. Runs are `skein run` child processes.
skein_library(sweep
  PUBLIC_DEPS skein::cosim skein::render
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
# MPI (Debian: libopenmpi-dev, openmpi-bin) is optional: without it the local pool is the engine.
# The C API is all the engine uses (no C++ bindings: they were removed from MPI-3), found through
# the CXX component so that a C++-only consumer of the installed package can find it again.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_link_libraries(skein_sweep PRIVATE MPI::MPI_CXX)
  target_compile_definitions(skein_sweep PUBLIC SKEIN_HAVE_MPI=1)
  set(SKEIN_HAVE_MPI ON PARENT_SCOPE)
  set(SKEIN_MPIEXEC "${MPIEXEC_EXECUTABLE}" PARENT_SCOPE)
else()
  set(SKEIN_HAVE_MPI OFF PARENT_SCOPE)
endif()
message(STATUS "skein: MPI sweep engine: ${MPI_CXX_FOUND}")
