# The `skein` command-line tool.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(app_srcs)
  add_executable(skein ${app_srcs})
  target_include_directories(skein PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(skein PRIVATE skein::sweep skein::exporter skein::cosim skein::sim skein::controller skein::geometry
    skein::render skein::view skein::version CLI11::CLI11 nlohmann_json::nlohmann_json skein_warnings)
  target_compile_definitions(skein PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # `skein plot` runs the Python package of this build with the interpreter it was built for
  if(SKEIN_HAVE_PYTHON)
    target_compile_definitions(skein PRIVATE SKEIN_PYTHON_EXECUTABLE="${Python3_EXECUTABLE}"
      SKEIN_PYTHON_DIR="${PROJECT_BINARY_DIR}/python")
  endif()
  install(TARGETS skein RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
