cmake_minimum_required(VERSION 3.25)
# The one place the version lives: skein_version.h, `skein --version` and skeinConfigVersion.cmake
# are all generated from it (CHANGELOG.md says what each version holds).
project(skein VERSION 0.2.0 LANGUAGES C CXX)

# Release by default: the simulator, the MIQP and the ground truth are all hot loops.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SKEIN_BUILD_TESTS "Build the GoogleTest binaries" ON)
option(SKEIN_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(SKEIN_BUILD_SLOW_TESTS "Build the slow-label test binaries (tests/*/*_slow_test.cc)" ON)

# Sanitizer build (scripts/sanitize.sh, docs/fuzzing.md): every target, tests included, gets
# ASan + UBSan, and any finding aborts (no recovery), so a test that triggers one fails.
# -O1 keeps the suite fast enough for CI while leaving stacks readable; it comes after the build
# type's -O flag on the command line, so it wins.
option(SKEIN_SANITIZE "Build everything with -fsanitize=address,undefined,float-cast-overflow" OFF)
if(SKEIN_SANITIZE)
  set(SKEIN_SANITIZE_FLAGS -fsanitize=address,undefined,float-cast-overflow
      -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g)
  set(SKEIN_SANITIZE_LINK_FLAGS -fsanitize=address,undefined,float-cast-overflow
      -fno-sanitize-recover=all)
  add_compile_options(${SKEIN_SANITIZE_FLAGS})
  add_link_options(${SKEIN_SANITIZE_LINK_FLAGS})
endif()

# libFuzzer targets in tests/fuzz (scripts/fuzz.sh, docs/fuzzing.md). Needs clang: the whole tree
# is instrumented for coverage and sanitizers, and only the fuzz executables link libFuzzer.
option(SKEIN_FUZZ "Build the libFuzzer targets in tests/fuzz (CMAKE_CXX_COMPILER=clang++)" OFF)
if(SKEIN_FUZZ)
  if(SKEIN_SANITIZE)
    message(FATAL_ERROR "SKEIN_FUZZ and SKEIN_SANITIZE are separate builds (build-fuzz/ and build-asan/): enable one")
  endif()
  include(cmake/fuzz.cmake)
endif()

# --- third-party dependencies: all from Debian 12 packages (see ../shared/design/dependencies.md)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(ccd REQUIRED)
find_package(Qhull REQUIRED)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PNG REQUIRED)
# Bullet's CMake config is broken as shipped; pkg-config works. Double precision everywhere:
# every translation unit that includes Bullet gets -DBT_USE_DOUBLE_PRECISION from this target.
pkg_check_modules(SKEIN_BT REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(SKEIN_OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(SKEIN_CLP REQUIRED IMPORTED_TARGET clp)
# Bonmin is optional: a reference MIQP backend for tests and benchmarks only.
option(SKEIN_WITH_BONMIN "Build the Bonmin reference backend when Bonmin is installed" ON)
set(SKEIN_HAVE_BONMIN OFF)
if(SKEIN_WITH_BONMIN)
  pkg_check_modules(SKEIN_BONMIN IMPORTED_TARGET bonmin)
  if(SKEIN_BONMIN_FOUND)
    set(SKEIN_HAVE_BONMIN ON)
  endif()
endif()
message(STATUS "skein: Bonmin reference backend: ${SKEIN_HAVE_BONMIN}")

# The Python package (python/, docs/python.md): optional, built when pybind11 and Python 3 with its
# headers are found (scripts/setup.sh installs both: pybind11-dev, python3-dev, python3-numpy).
# Not in the fuzz and sanitizer builds: an ASan extension needs libasan preloaded into python3,
# and neither job runs the `python` label.
option(SKEIN_WITH_PYTHON "Build the Python package when pybind11 and Python 3 are found" ON)
set(SKEIN_HAVE_PYTHON OFF)
if(SKEIN_WITH_PYTHON AND NOT SKEIN_FUZZ AND NOT SKEIN_SANITIZE)
  # The interpreter: -DPython3_EXECUTABLE=... if given, else the python3 on PATH if it has numpy,
  # else Debian's own /usr/bin/python3 (the one python3-numpy and python3-pytest install into; a
  # pyenv or other python3 first on PATH often has neither).
  if(NOT Python3_EXECUTABLE)
    find_program(SKEIN_PATH_PYTHON3 python3)
    foreach(candidate ${SKEIN_PATH_PYTHON3} /usr/bin/python3)
      if(EXISTS ${candidate})
        execute_process(COMMAND ${candidate} -c "import numpy" RESULT_VARIABLE rc
          OUTPUT_QUIET ERROR_QUIET)
        if(rc EQUAL 0)
          set(Python3_EXECUTABLE ${candidate} CACHE FILEPATH "Python for the skein package")
          break()
        endif()
      endif()
    endforeach()
  endif()
  find_package(Python3 3.8 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(SKEIN_HAVE_PYTHON ON)
    # the extension module is a shared object linking the static libraries: they are compiled
    # position-independent, without semantic interposition (nothing interposes our symbols, and
    # it keeps -fPIC from blocking inlining in the hot loops)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fno-semantic-interposition>)
    endif()
  endif()
endif()
# read by scripts/setup.sh (whether to point the user's site folder at build/python)
set(SKEIN_PYTHON_PACKAGE ${SKEIN_HAVE_PYTHON} CACHE INTERNAL "the Python package is built")
if(SKEIN_HAVE_PYTHON)
  message(STATUS "skein: Python package: ON (${Python3_EXECUTABLE}, pybind11 ${pybind11_VERSION})")
elseif(NOT SKEIN_WITH_PYTHON)
  message(STATUS "skein: Python package: OFF (SKEIN_WITH_PYTHON=OFF)")
elseif(SKEIN_FUZZ OR SKEIN_SANITIZE)
  message(STATUS "skein: Python package: OFF (not in the fuzz and sanitizer builds)")
else()
  message(STATUS "skein: Python package: OFF (needs pybind11-dev, python3-dev and python3-numpy)")
endif()

include(GNUInstallDirs)
include(cmake/skein.cmake)
include(cmake/lint.cmake)
include(cmake/version.cmake)

# --- libraries, in dependency order (see ../shared/design/architecture.md)
add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(sim)
add_subdirectory(controller)
add_subdirectory(render)
add_subdirectory(view)
add_subdirectory(cosim)
add_subdirectory(sweep)
add_subdirectory(exporter)
add_subdirectory(app)
if(SKEIN_HAVE_PYTHON)
  add_subdirectory(python)
endif()

if(SKEIN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  # install + an out-of-tree find_package(skein) consumer (tests/consumer/), label `install`.
  # The libraries are static: a consumer of a sanitizer build compiles and links with its flags.
  set(consumer_cxx_flags "${CMAKE_CXX_FLAGS}")
  set(consumer_linker_flags "${CMAKE_EXE_LINKER_FLAGS}")
  if(SKEIN_SANITIZE)
    list(JOIN SKEIN_SANITIZE_FLAGS " " flags)
    string(STRIP "${consumer_cxx_flags} ${flags}" consumer_cxx_flags)
    list(JOIN SKEIN_SANITIZE_LINK_FLAGS " " flags)
    string(STRIP "${consumer_linker_flags} ${flags}" consumer_linker_flags)
  endif()
  add_test(NAME install_consumer
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${PROJECT_BINARY_DIR}/install-test -DVERSION=${PROJECT_VERSION} -DCONFIG=$<CONFIG>
            -DCXX_COMPILER=${CMAKE_CXX_COMPILER} "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
            "-DCXX_FLAGS=${consumer_cxx_flags}" "-DLINKER_FLAGS=${consumer_linker_flags}"
            -P ${PROJECT_SOURCE_DIR}/cmake/consumer_test.cmake)
  set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 600)
  # install into another fresh prefix: no private header is installed, and every installed header
  # includes only installed headers and public dependencies (cmake/installed_headers_test.cmake)
  add_test(NAME install_headers
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${PROJECT_BINARY_DIR}/install-headers-test
            -DCONFIG=$<CONFIG> -DPRIVATE_HEADERS_FILE=${PROJECT_BINARY_DIR}/private_headers.txt
            -P ${PROJECT_SOURCE_DIR}/cmake/installed_headers_test.cmake)
  set_tests_properties(install_headers PROPERTIES LABELS install TIMEOUT 300)
endif()
if(SKEIN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# --- install and export: libraries, headers, skeinConfig.cmake (cmake/install.cmake)
include(cmake/install.cmake)
