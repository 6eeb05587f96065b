# The ctest test `root_files` (label unit): every file tracked at the repository's top level is on
# the allow-list below, so a file committed there by accident (like the stray `0`, a shell
# redirect's output, removed for issue 25) fails the suite, naming the file. Folders are not
# checked: a new library folder is a design change, reviewed as one. Outside a git checkout (a
# source tarball) it passes.
#   cmake -DSOURCE_DIR=... [-DGIT=...] -P root_files_test.cmake
# A new top-level file that belongs there: add it to the list, in the same commit.
cmake_policy(VERSION 3.25)
set(allowed
  README.md CHANGELOG.md LICENSE
  CMakeLists.txt CMakePresets.json
  .clang-format .clang-tidy .gitignore .gitattributes
  pyproject.toml setup.py)

if(NOT SOURCE_DIR)
  message(FATAL_ERROR "root_files_test.cmake: -DSOURCE_DIR=... is required")
endif()
if(NOT GIT)
  find_program(GIT git)
endif()
if(NOT GIT)
  message(STATUS "root_files: no git, nothing checked")
  return()
endif()
execute_process(COMMAND ${GIT} -C ${SOURCE_DIR} rev-parse --show-toplevel
  RESULT_VARIABLE rc OUTPUT_VARIABLE top OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
# only when SOURCE_DIR is itself the checkout's root (not a tarball unpacked inside another repo)
if(NOT rc EQUAL 0 OR NOT EXISTS "${top}")
  message(STATUS "root_files: ${SOURCE_DIR} is not a git checkout, nothing checked")
  return()
endif()
file(REAL_PATH "${top}" top)
file(REAL_PATH "${SOURCE_DIR}" src)
if(NOT top STREQUAL src)
  message(STATUS "root_files: ${SOURCE_DIR} is not the root of its git checkout, nothing checked")
  return()
endif()

# the index (staged files count: the check is meant to fail before the commit, not after)
# (git quotes a name with unusual characters, so one name per line holds)
execute_process(COMMAND ${GIT} -C ${SOURCE_DIR} ls-files
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "root_files: git ls-files failed (exit ${rc}): ${err}")
endif()
string(REPLACE "\n" ";" files "${out}")
set(unexpected)
foreach(f IN LISTS files)
  if(f STREQUAL "" OR f MATCHES "/")
    continue()
  endif()
  if(NOT f IN_LIST allowed)
    list(APPEND unexpected "${f}")
  endif()
endforeach()
if(unexpected)
  list(JOIN unexpected "', '" names)
  list(JOIN allowed " " allowed_names)
  message(FATAL_ERROR "root_files: unexpected tracked file(s) at the repository root: '${names}'. "
                      "Move them into a folder, `git rm` them, or, if one belongs at the root, add it "
                      "to the allow-list in cmake/root_files_test.cmake (today: ${allowed_names}).")
endif()
list(LENGTH files n)
message(STATUS "root_files: every top-level tracked file is on the allow-list (${n} tracked files)")
