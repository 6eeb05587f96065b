# Benchmarks: bench/<name>_bench.cc becomes the executable bench_<name>. They are measurements,
# not tests: run them by hand (see docs/benchmarks.md), never from ctest.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(src ${bench_srcs})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "_bench$" "" name ${stem})
  add_executable(bench_${name} ${src})
  target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(bench_${name} PRIVATE skein::cosim skein::sim skein::controller
    skein::solver_bonmin skein::geometry skein::render benchmark::benchmark skein_warnings)
  target_compile_definitions(bench_${name} PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# Benchmarks that reuse a test's instance generator link its support file.
target_sources(bench_miqp PRIVATE ${PROJECT_SOURCE_DIR}/tests/solver/miqp_support.cc)
target_sources(bench_qp PRIVATE ${PROJECT_SOURCE_DIR}/tests/solver/miqp_support.cc)
