skein_tests(cosim LABEL integration)
# The CLI tests run the `skein` executable itself (exit codes, messages on stderr).
if(TARGET cosim_test AND TARGET skein)
  add_dependencies(cosim_test skein)
  target_compile_definitions(cosim_test PRIVATE SKEIN_EXECUTABLE="$<TARGET_FILE:skein>")
endif()
# Every hostile-input class of docs/hostile_input.md, run against the built tool (exit code and the
# message's expected text per case; the table goes into the build folder, not the docs).
if(TARGET skein)
  add_test(NAME hostile_input_table
    COMMAND bash ${PROJECT_SOURCE_DIR}/tools/hostile_inputs/make_table.sh $<TARGET_FILE:skein>
            ${PROJECT_BINARY_DIR}/hostile_input_table.md
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(hostile_input_table PROPERTIES LABELS integration TIMEOUT 600)
endif()
