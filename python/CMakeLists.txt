# The Python package `skein` (docs/python.md): the extension module skein._skein (pybind11, over
# skein::cosim) and the pure-Python files next to it, assembled in <build>/python/skein/ so that
# PYTHONPATH=<build>/python -- or the .pth file scripts/setup.sh writes into the user's site
# folder -- makes `import skein` work. Built only when pybind11 and Python 3 with its headers are
# found (the top-level CMakeLists.txt decides and says so).
pybind11_add_module(skein_python MODULE skein_module.cc)
target_link_libraries(skein_python PRIVATE skein::cosim skein_version skein_warnings)
target_include_directories(skein_python PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set(SKEIN_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
set_target_properties(skein_python PROPERTIES
  OUTPUT_NAME _skein
  LIBRARY_OUTPUT_DIRECTORY ${SKEIN_PYTHON_DIR}/skein)

# the pure-Python files, copied at build time (an edit reaches the build on the next build)
file(GLOB skein_py_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/skein/*.py)
set(copied)
foreach(f ${skein_py_files})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${SKEIN_PYTHON_DIR}/skein/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${SKEIN_PYTHON_DIR}/skein/${name}
    DEPENDS ${f} COMMENT "python/skein/${name}")
  list(APPEND copied ${SKEIN_PYTHON_DIR}/skein/${name})
endforeach()
add_custom_target(skein_python_files ALL DEPENDS ${copied})
add_dependencies(skein_python skein_python_files)
set(SKEIN_PYTHON_DIR ${SKEIN_PYTHON_DIR} PARENT_SCOPE)
