skein_tests(exporter LABEL unit)
# The round trip exports a real short run: the `skein` executable flies it first.
if(TARGET exporter_test AND TARGET skein)
  add_dependencies(exporter_test skein)
  target_compile_definitions(exporter_test PRIVATE SKEIN_EXECUTABLE="$<TARGET_FILE:skein>")
endif()
