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
# Each entry is "<target>/<file>|<where>" with a comment naming the finding; the ctest is marked
# WILL_FAIL so the suite stays green and turns red the day the fix lands (then delete the entry).
#   where = all:       fails in every build (e.g. an exception other than invalid_argument escapes);
#   where = sanitized: undefined behaviour only a sanitizer sees: WILL_FAIL in the SKEIN_SANITIZE
#                      build, DISABLED elsewhere (an unchecked read passes or fails by luck there);
#   where = fuzzonly:  a crash seen in a campaign that depends on the process's heap (state left
#                      by earlier inputs): DISABLED here, it would pass or fail by luck.
# (regression_main.cc runs each input in a child, so crashes, aborts and hangs > 10 s are plain
# failures that WILL_FAIL can invert.)
# Open fuzz findings: "target/input|all" (WILL_FAIL), "|fuzzonly" (DISABLED: needs the fuzz build),
# "|sanitized". Empty: every finding so far is fixed (docs/fuzzing.md lists them: the assimp
# abort, hang and use-after-free on malformed PLY are contained by reading meshes in a child
# process with a time limit and checking face indices, geometry/mesh.cc; the step-count overflow
# by exact_ratio's 2^53 bound and the duration bound, cosim/).
set(SKEIN_FUZZ_OPEN_FINDINGS)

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
    if("${target}/${name}|all" IN_LIST SKEIN_FUZZ_OPEN_FINDINGS)
      set_tests_properties(${test} PROPERTIES WILL_FAIL TRUE)
    elseif("${target}/${name}|fuzzonly" IN_LIST SKEIN_FUZZ_OPEN_FINDINGS)
      set_tests_properties(${test} PROPERTIES DISABLED TRUE)
    elseif("${target}/${name}|sanitized" IN_LIST SKEIN_FUZZ_OPEN_FINDINGS)
      if(SKEIN_SANITIZE)
        set_tests_properties(${test} PROPERTIES WILL_FAIL TRUE)
      else()
        set_tests_properties(${test} PROPERTIES DISABLED TRUE)
      endif()
    endif()
  endforeach()
endforeach()
