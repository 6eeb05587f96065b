# Shared build helpers. Every folder is one library, `skein_<folder>`, aliased `skein::<folder>`,
# built from the *.cc files in that folder; headers are included by path from the repo root.

# Headers install under include/skein/ (not straight into include/): folder names such as
# geometry/ or sim/ are too generic to share /usr/local/include with other projects.
set(SKEIN_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/skein)
set(SKEIN_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/skein)

# The project's warnings: every skein target links skein_warnings (libraries, the tool, tests,
# benchmarks, fuzz targets, the Python module); third-party headers come in as system headers and
# are not diagnosed.
add_library(skein_warnings INTERFACE)
target_compile_options(skein_warnings INTERFACE -Wall -Wextra)
# SKEIN_WERROR=ON turns those warnings into errors. Off by default (a newer compiler's new warning
# should not stop a user's build); CI turns it on (docs/contributing.md: which compiler checks
# which code). The environment variable SKEIN_WERROR, when set, wins over the cache at every
# configure: scripts/test.sh and scripts/fuzz.sh set it when CI=true, and scripts/setup.sh,
# which configures for test.sh, takes no -D options.
option(SKEIN_WERROR "Compile with -Werror (the warnings of skein_warnings are errors)" OFF)
if(DEFINED ENV{SKEIN_WERROR} AND NOT "$ENV{SKEIN_WERROR}" STREQUAL "")
  set(SKEIN_WERROR "$ENV{SKEIN_WERROR}" CACHE BOOL
      "Compile with -Werror (the warnings of skein_warnings are errors)" FORCE)
endif()
if(SKEIN_WERROR)
  target_compile_options(skein_warnings INTERFACE -Werror)
endif()
message(STATUS "skein: -Werror (SKEIN_WERROR): ${SKEIN_WERROR}")

# skein_library(<name> [PUBLIC_DEPS ...] [PRIVATE_DEPS ...] [PRIVATE_HEADERS ...])
# PRIVATE_HEADERS: headers of the folder that include a PRIVATE dependency (GL, yaml-cpp) and
# are used only by its own .cc files; they are not installed. Headers named *_impl.h or
# *_internal.h are private by their name and never installed either, listed or not. Every private
# header is recorded (global property SKEIN_PRIVATE_HEADERS, folder/name.h) for the ctest test
# install_headers (cmake/installed_headers_test.cmake), which fails if one is installed.
# Also installs the library into the export set `skeinTargets` (exported as skein::<name>) and
# its folder's *.h under include/skein/<folder>/, so a consumer's -I<prefix>/include/skein makes
# the same `#include "controller/mpc.h"` work as inside the tree (cmake/install.cmake).
function(skein_library name)
  cmake_parse_arguments(A "" "" "PUBLIC_DEPS;PRIVATE_DEPS;PRIVATE_HEADERS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  set(includes $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${SKEIN_INSTALL_INCLUDEDIR}>)
  if(srcs)
    add_library(skein_${name} STATIC ${srcs})
    target_include_directories(skein_${name} PUBLIC ${includes})
    # skein_warnings is a build-time choice, not a usage requirement: kept out of the export.
    target_link_libraries(skein_${name} PUBLIC ${A_PUBLIC_DEPS}
      PRIVATE ${A_PRIVATE_DEPS} $<BUILD_INTERFACE:skein_warnings>)
    # The headers are C++20 (e.g. the defaulted operator<=> in geometry/ground_truth.h): a
    # consumer compiles them with at least that standard.
    target_compile_features(skein_${name} PUBLIC cxx_std_20)
  else()
    add_library(skein_${name} INTERFACE)
    target_include_directories(skein_${name} INTERFACE ${includes})
    target_link_libraries(skein_${name} INTERFACE ${A_PUBLIC_DEPS})
    target_compile_features(skein_${name} INTERFACE cxx_std_20)
  endif()
  set_target_properties(skein_${name} PROPERTIES EXPORT_NAME ${name})
  add_library(skein::${name} ALIAS skein_${name})

  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  set(private ${A_PRIVATE_HEADERS})
  foreach(h IN LISTS headers)
    get_filename_component(h ${h} NAME)
    if(h MATCHES "_(impl|internal)\\.h$")
      list(APPEND private ${h})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES private)
  foreach(h IN LISTS private)
    if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${h})
      message(WARNING "skein_library(${name}): PRIVATE_HEADERS names ${h}, not in ${folder}/")
    endif()
    list(REMOVE_ITEM headers ${CMAKE_CURRENT_SOURCE_DIR}/${h})
    set_property(GLOBAL APPEND PROPERTY SKEIN_PRIVATE_HEADERS ${folder}/${h})
  endforeach()
  install(TARGETS skein_${name} EXPORT skeinTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${headers} DESTINATION ${SKEIN_INSTALL_INCLUDEDIR}/${folder})
endfunction()

# skein_tests(<library> LABEL <label> [LIBS ...])
# One GoogleTest binary per library from tests/<library>/*_test.cc, labelled <label>;
# files named *_slow_test.cc go into a second binary labelled "slow" (kept out of the default run;
# not built with SKEIN_BUILD_SLOW_TESTS=OFF).
function(skein_tests lib)
  cmake_parse_arguments(A "" "LABEL" "LIBS" ${ARGN})
  file(GLOB all CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  file(GLOB slow CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_slow_test.cc)
  file(GLOB support CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_support.cc)
  set(fast ${all})
  if(slow)
    list(REMOVE_ITEM fast ${slow})
  endif()
  if(NOT SKEIN_BUILD_SLOW_TESTS)
    set(slow "")  # the sanitizer build: its job runs no slow-label test (CMakePresets.json)
  endif()
  foreach(kind fast slow)
    if(NOT ${kind})
      continue()
    endif()
    if(kind STREQUAL "fast")
      set(exe ${lib}_test)
      set(label ${A_LABEL})
    else()
      set(exe ${lib}_slow_test)
      set(label slow)
    endif()
    add_executable(${exe} ${${kind}} ${support})
    target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${exe} PRIVATE skein::${lib} ${A_LIBS} GTest::gtest GTest::gtest_main skein_warnings)
    target_compile_definitions(${exe} PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(${exe}
      WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
      PROPERTIES LABELS "${label}"
      DISCOVERY_TIMEOUT 120)
  endforeach()
endfunction()
