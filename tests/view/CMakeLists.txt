skein_tests(view LABEL integration LIBS skein::cosim nlohmann_json::nlohmann_json)
# The bad-input and sweep tests run the `skein` executable itself (exit codes, messages).
if(TARGET view_test AND TARGET skein)
  add_dependencies(view_test skein)
  target_compile_definitions(view_test PRIVATE SKEIN_EXECUTABLE="$<TARGET_FILE:skein>")
endif()
# The viewer in headless Chromium (label browser; docs/viewer.md): one ctest test, since its runs
# and pages share one set-up. Its screenshots go to <build>/browser/screenshots/
# (scripts/viewer_screenshots.sh copies them into docs/images/).
if(TARGET skein)
  add_executable(view_browser_test browser_check.cc)
  target_include_directories(view_browser_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(view_browser_test PRIVATE skein::render nlohmann_json::nlohmann_json
    GTest::gtest GTest::gtest_main skein_warnings)
  target_compile_definitions(view_browser_test PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SKEIN_EXECUTABLE="$<TARGET_FILE:skein>" SKEIN_BROWSER_WORK="${PROJECT_BINARY_DIR}/browser")
  add_dependencies(view_browser_test skein)
  add_test(NAME view_browser COMMAND view_browser_test WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(view_browser PROPERTIES LABELS browser TIMEOUT 600)
endif()
