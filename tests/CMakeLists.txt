add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(sim)
add_subdirectory(solver)
add_subdirectory(controller)
add_subdirectory(render)
add_subdirectory(cosim)
add_subdirectory(sweep)
add_subdirectory(exporter)
add_subdirectory(view)
add_subdirectory(fuzz)
add_subdirectory(python)

# every file tracked at the repository's top level is on an allow-list (cmake/root_files_test.cmake)
find_program(SKEIN_GIT git)
add_test(NAME root_files
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} "-DGIT=${SKEIN_GIT}"
          -P ${PROJECT_SOURCE_DIR}/cmake/root_files_test.cmake)
set_tests_properties(root_files PROPERTIES LABELS unit)
