skein_tests(sweep LABEL integration)
# The CLI tests run the `skein` executable itself (it spawns itself for every run).
if(TARGET sweep_test AND TARGET skein)
  add_dependencies(sweep_test skein)
  target_compile_definitions(sweep_test PRIVATE SKEIN_EXECUTABLE="$<TARGET_FILE:skein>")
endif()
# The MPI engine gives the local pool's sweep.csv (`mpirun --oversubscribe -np 3`), and one rank
# is refused: labels integration + mpi.
if(SKEIN_HAVE_MPI AND TARGET skein)
  add_test(NAME sweep_mpi_matches_local
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_sweep_test.sh $<TARGET_FILE:skein> ${SKEIN_MPIEXEC}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(sweep_mpi_matches_local PROPERTIES LABELS "integration;mpi" TIMEOUT 600)
endif()
