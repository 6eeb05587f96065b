# Formatting and static analysis.
#   cmake --build build --target format        apply .clang-format to every tracked *.cc / *.h
#   cmake --build build --target format-check  fail (and list the files) if any of them would change
#   -DSKEIN_CLANG_TIDY=ON                       run clang-tidy (.clang-tidy) on every file compiled
# The file list is taken from `git ls-files` when the targets run (cmake/run_clang_format.cmake),
# so new files count without re-configuring and build trees or generated files never do.
find_program(SKEIN_CLANG_FORMAT NAMES clang-format clang-format-14)
if(SKEIN_CLANG_FORMAT)
  foreach(mode format check)
    if(mode STREQUAL "format")
      set(target format)
      set(what "clang-format: formatting the tracked *.cc/*.h in place")
    else()
      set(target format-check)
      set(what "clang-format: checking the tracked *.cc/*.h")
    endif()
    add_custom_target(${target}
      COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${SKEIN_CLANG_FORMAT} -DMODE=${mode}
              -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_LIST_DIR}/run_clang_format.cmake
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      COMMENT "${what}"
      VERBATIM)
  endforeach()
else()
  message(STATUS "skein: clang-format not found, no format/format-check targets (Debian: clang-format)")
endif()

option(SKEIN_CLANG_TIDY "Run clang-tidy with the checks of .clang-tidy while compiling" OFF)
if(SKEIN_CLANG_TIDY)
  find_program(SKEIN_CLANG_TIDY_EXE NAMES clang-tidy clang-tidy-14 REQUIRED)
  set(CMAKE_CXX_CLANG_TIDY ${SKEIN_CLANG_TIDY_EXE})
endif()
