# The ctest test `install_consumer` (label `install`): installs this build into a fresh prefix,
# configures and builds tests/consumer/ against it as an out-of-tree project would, and runs it.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DVERSION=... [-DCONFIG=...]
#         [-DCXX_COMPILER=...] [-DCXX_FLAGS=...] [-DLINKER_FLAGS=...] [-DLAUNCHER=...] -P consumer_test.cmake
# The compiler and its flags are forwarded: the libraries are static, so a consumer of a sanitizer
# build (preset asan-ubsan) must compile and link with the same -fsanitize flags.
cmake_policy(VERSION 3.25)
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR VERSION)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "consumer_test.cmake: -D${v}=... is required")
  endif()
endforeach()
if(NOT CONFIG)
  set(CONFIG Release)
endif()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install_consumer: ${what} failed (exit ${rc}):\n${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/consumer-build)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --config ${CONFIG})
message(STATUS "installed into ${prefix}")

# the installed tool reports the project version
run("skein --version" ${prefix}/bin/skein --version)
string(STRIP "${run_output}" version_line)
if(NOT version_line STREQUAL "skein ${VERSION}")
  message(FATAL_ERROR "install_consumer: `skein --version` printed '${version_line}', expected 'skein ${VERSION}'")
endif()
message(STATUS "${prefix}/bin/skein --version: ${version_line}")

# the installed scenarios validate against the installed meshes (not the source tree's)
set(ENV{SKEIN_ASSETS_DIR} ${prefix}/share/skein/assets)
run("skein check on the installed case1.yaml" ${prefix}/bin/skein check ${prefix}/share/skein/scenarios/case1.yaml)
message(STATUS "installed case1.yaml checks against the installed assets")

set(configure_args -S ${SOURCE_DIR}/tests/consumer -B ${consumer_build}
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${CONFIG})
if(CXX_COMPILER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
endif()
if(LAUNCHER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
list(APPEND configure_args "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}")
run("configuring tests/consumer" ${CMAKE_COMMAND} ${configure_args})
run("building tests/consumer" ${CMAKE_COMMAND} --build ${consumer_build} --config ${CONFIG})

find_program(consumer_exe skein_consumer PATHS ${consumer_build} ${consumer_build}/${CONFIG} NO_DEFAULT_PATH REQUIRED)
run("running skein_consumer" ${consumer_exe})
message(STATUS "${run_output}")
