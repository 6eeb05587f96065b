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

# Sanitizer build (scripts/sanitize.sh, docs/fuzzing.md): every target, tests included, gets
# ASan + UBSan, and any finding aborts (no recovery), so a test that triggers one fails.
# -O1 keeps the suite fast enough for CI while leaving stacks readable; it comes after the build
# type's -O flag on the command line, so it wins.
option(SKEIN_SANITIZE "Build everything with -fsanitize=address,undefined,float-cast-overflow" OFF)
if(SKEIN_SANITIZE)
  set(SKEIN_SANITIZE_FLAGS -fsanitize=address,undefined,float-cast-overflow
      -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g)
  add_compile_options(${SKEIN_SANITIZE_FLAGS})
  add_link_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all)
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

include(GNUInstallDirs)
include(cmake/skein.cmake)
include(cmake/lint.cmake)
include(cmake/version.cmake)

# --- libraries, in dependency order (see ../shared/design/architecture.md)
add_subdirectory(geometry)
add_subdirectory(sim)
add_subdirectory(controller)
add_subdirectory(render)
add_subdirectory(cosim)
add_subdirectory(sweep)
add_subdirectory(app)

if(SKEIN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  # install + an out-of-tree find_package(skein) consumer (tests/consumer/), label `install`
  add_test(NAME install_consumer
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${PROJECT_BINARY_DIR}/install-test -DVERSION=${PROJECT_VERSION} -DCONFIG=$<CONFIG>
            -DCXX_COMPILER=${CMAKE_CXX_COMPILER} "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
            "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
            -P ${PROJECT_SOURCE_DIR}/cmake/consumer_test.cmake)
  set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 600)
endif()
if(SKEIN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# --- install and export: libraries, headers, skeinConfig.cmake (cmake/install.cmake)
include(cmake/install.cmake)
