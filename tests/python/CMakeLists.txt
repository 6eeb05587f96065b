# pytest over the Python package (docs/python.md), label `python`: one ctest entry per test file
# (so `ctest -j` spreads them), run by the interpreter the package was built for, with the built
# package first on PYTHONPATH and the `skein` tool named for the tests that compare against it.
# Without the package (pybind11 or the Python headers missing) every entry is skipped, not failed.
file(GLOB py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(t ${py_tests})
  get_filename_component(stem ${t} NAME_WE)
  if(SKEIN_HAVE_PYTHON)
    add_test(NAME python_${stem}
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python_${stem} PROPERTIES LABELS python TIMEOUT 900
      ENVIRONMENT "PYTHONPATH=${SKEIN_PYTHON_DIR};SKEIN_EXECUTABLE=$<TARGET_FILE:skein>;PYTHONDONTWRITEBYTECODE=1")
  else()
    add_test(NAME python_${stem}
      COMMAND ${CMAKE_COMMAND} -E echo "skipped: the skein Python package was not built (needs pybind11-dev, python3-dev, python3-numpy)")
    set_tests_properties(python_${stem} PROPERTIES LABELS python SKIP_REGULAR_EXPRESSION "skipped:")
  endif()
endforeach()

# The wheel (label `wheel`, docs/python.md "Installing as a wheel"): built from this build folder
# (nothing compiled again), installed into a fresh venv without system site packages, with numpy
# from a wheel of Debian's own (no PyPI); it runs examples/case3_both_ways.py from outside the
# repository with the build tree's trajectory hashes, and its `skein` entry point.
if(SKEIN_HAVE_PYTHON)
  add_test(NAME python_wheel
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/wheel_test.py --build-dir ${PROJECT_BINARY_DIR}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_wheel PROPERTIES LABELS wheel TIMEOUT 600
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
else()
  add_test(NAME python_wheel
    COMMAND ${CMAKE_COMMAND} -E echo "skipped: the skein Python package was not built (needs pybind11-dev, python3-dev, python3-numpy)")
  set_tests_properties(python_wheel PROPERTIES LABELS wheel SKIP_REGULAR_EXPRESSION "skipped:")
endif()
