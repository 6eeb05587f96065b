# The project version (project() in the top CMakeLists.txt, the one place it is written) as a
# generated header, skein_version.h, behind the interface target skein::version. It lives in the
# build tree (generated/) and is installed next to the other headers (include/skein/).
set(SKEIN_GENERATED_DIR ${PROJECT_BINARY_DIR}/generated)
configure_file(${CMAKE_CURRENT_LIST_DIR}/skein_version.h.in ${SKEIN_GENERATED_DIR}/skein_version.h @ONLY)

add_library(skein_version INTERFACE)
target_include_directories(skein_version INTERFACE
  $<BUILD_INTERFACE:${SKEIN_GENERATED_DIR}> $<INSTALL_INTERFACE:${SKEIN_INSTALL_INCLUDEDIR}>)
set_target_properties(skein_version PROPERTIES EXPORT_NAME version)
add_library(skein::version ALIAS skein_version)
install(TARGETS skein_version EXPORT skeinTargets)
install(FILES ${SKEIN_GENERATED_DIR}/skein_version.h DESTINATION ${SKEIN_INSTALL_INCLUDEDIR})
