# libFuzzer build (SKEIN_FUZZ=ON): clang only, since gcc has no libFuzzer.
# Every translation unit gets coverage instrumentation (fuzzer-no-link) and ASan + UBSan with no
# recovery, so a sanitizer report is a crash libFuzzer saves; only the fuzz executables link the
# libFuzzer main (skein_fuzz_target in tests/fuzz/CMakeLists.txt adds -fsanitize=fuzzer).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SKEIN_FUZZ=ON needs clang (libFuzzer): configure with "
                      "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++, got "
                      "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER}")
endif()
set(SKEIN_FUZZ_SANITIZERS address,undefined,float-cast-overflow)
# -O1 -g after the build type's flags: fast enough to fuzz, stacks still readable; scripts/fuzz.sh
# uses the Debug build type so that assertions (Eigen's bounds checks among them) stay on.
add_compile_options(-fsanitize=fuzzer-no-link,${SKEIN_FUZZ_SANITIZERS}
                    -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g)
add_link_options(-fsanitize=${SKEIN_FUZZ_SANITIZERS} -fno-sanitize-recover=all)
