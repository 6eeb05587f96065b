skein_tests(cosim LABEL integration)
# The CLI tests run the `skein` executable itself (exit codes, messages on stderr).
if(TARGET cosim_test AND TARGET skein)
  add_dependencies(cosim_test skein)
  target_compile_definitions(cosim_test PRIVATE SKEIN_EXECUTABLE="$<TARGET_FILE:skein>")
endif()
