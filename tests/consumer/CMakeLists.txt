# An out-of-tree consumer of an installed Skein: the smallest project a user would write.
# Configured against an install prefix (-DCMAKE_PREFIX_PATH=P) by cmake/consumer_test.cmake, the
# ctest test `install_consumer` (label `install`); it must never see the source tree.
cmake_minimum_required(VERSION 3.25)
project(skein_consumer LANGUAGES CXX)

find_package(skein 0.2 REQUIRED)

add_executable(skein_consumer main.cc)
# skein::controller for the MPC; skein::cosim so that linking checks the whole exported graph
# (Bullet, OSMesa, yaml-cpp ... come back through skeinConfig.cmake's find_dependency calls).
target_link_libraries(skein_consumer PRIVATE skein::controller skein::cosim skein::version)
