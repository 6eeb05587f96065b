// A run folder's summary.json for the cosim tests: parsed, and a test failure (not a crash) when it
// is missing or not valid JSON.
#pragma once

#include <gtest/gtest.h>

#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace skein::test {

inline nlohmann::json read_summary(const std::filesystem::path& dir) {
  std::ifstream f(dir / "summary.json");
  EXPECT_TRUE(f.good()) << (dir / "summary.json");
  nlohmann::json j;
  try {
    f >> j;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "summary.json is not valid JSON: " << e.what();
  }
  return j;
}

}  // namespace skein::test
