# Fuzz targets (docs/fuzzing.md). Each target is one <target>_fuzz.cc defining
# LLVMFuzzerTestOneInput and seed_to_input():
#   - with SKEIN_FUZZ=ON (clang): fuzz_<target>, linked with libFuzzer (scripts/fuzz.sh runs it);
#   - otherwise: <target>_fuzz_regression, a plain main (regression_main.cc) that feeds the seed
#     corpus and every file of regressions/<target>/ through the same entry point, as ctests
#     labelled unit (and under ASan/UBSan in the SKEIN_SANITIZE build).

# target -> the libraries its entry point calls
set(SKEIN_FUZZ_TARGETS scenario mesh)
set(SKEIN_FUZZ_LIBS_scenario skein::cosim)
set(SKEIN_FUZZ_LIBS_mesh skein::geometry)

# Seed files in their own format (converted by seed_to_input()), and inputs already in the
# target's format (seeds/<target>/, e.g. a scenario with an overrides section).
file(GLOB SKEIN_FUZZ_SEEDS_scenario CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
file(GLOB_RECURSE SKEIN_FUZZ_SEEDS_mesh CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/assets/*.obj ${PROJECT_SOURCE_DIR}/assets/*.stl
     ${PROJECT_SOURCE_DIR}/assets/*.ply)

# Open findings: regression inputs that still fail because the fix belongs to another folder.
# Each entry is "<target>/<file>" and the comment names the finding; the ctest is marked
# WILL_FAIL so the suite stays green and turns red the day the fix lands (then delete the entry).
set(SKEIN_FUZZ_OPEN_FINDINGS
)

foreach(target IN LISTS SKEIN_FUZZ_TARGETS)
  if(SKEIN_FUZZ)
    set(exe fuzz_${target})
    add_executable(${exe} ${target}_fuzz.cc fuzz_support.cc)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe ${target}_fuzz_regression)
    add_executable(${exe} ${target}_fuzz.cc fuzz_support.cc regression_main.cc)
  endif()
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${exe} PRIVATE ${SKEIN_FUZZ_LIBS_${target}} skein_warnings)
  target_compile_definitions(${exe} PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(SKEIN_FUZZ)
    continue()
  endif()

  set(extra_inputs)
  file(GLOB handmade CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${target}/*)
  list(FILTER handmade EXCLUDE REGEX "/README[^/]*$")
  add_test(NAME fuzz_${target}_seeds
           COMMAND ${exe} --seeds ${SKEIN_FUZZ_SEEDS_${target}})
  set_tests_properties(fuzz_${target}_seeds PROPERTIES LABELS unit)
  if(handmade)
    add_test(NAME fuzz_${target}_handmade_seeds COMMAND ${exe} ${handmade})
    set_tests_properties(fuzz_${target}_handmade_seeds PROPERTIES LABELS unit)
  endif()

  # one ctest per regression input, so an open finding can be marked alone
  file(GLOB regressions CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}/*)
  list(FILTER regressions EXCLUDE REGEX "/README[^/]*$")
  foreach(input IN LISTS regressions)
    get_filename_component(name ${input} NAME)
    set(test fuzz_${target}_regression_${name})
    add_test(NAME ${test} COMMAND ${exe} ${input})
    set_tests_properties(${test} PROPERTIES LABELS unit TIMEOUT 120)
    if("${target}/${name}" IN_LIST SKEIN_FUZZ_OPEN_FINDINGS)
      set_tests_properties(${test} PROPERTIES WILL_FAIL TRUE)
    endif()
  endforeach()
endforeach()
