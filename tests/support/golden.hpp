// SPDX-License-Identifier: MIT
#pragma once
// Golden-file comparison. SIGNTS_UPDATE_GOLDEN=1 rewrites the golden instead
// of comparing (review the diff and commit it with a note; tests/golden/README.md).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "test_data.hpp"

namespace signts::test {

inline std::string golden_path(const std::string& relative) {
  return std::string(SIGNTS_SOURCE_DIR) + "/tests/golden/" + relative;
}

inline std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

/// Compares `actual` with the golden file and reports the first differing offset.
inline void expect_matches_golden(const std::string& relative, const std::vector<std::uint8_t>& actual) {
  const std::string path = golden_path(relative);
  if (const char* u = std::getenv("SIGNTS_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(actual.data()), static_cast<std::streamsize>(actual.size()));
    return;
  }
  const auto expected = read_bytes(path);
  ASSERT_FALSE(expected.empty()) << "missing golden file " << path << " (run with SIGNTS_UPDATE_GOLDEN=1)";
  std::size_t first = 0;
  while (first < expected.size() && first < actual.size() && expected[first] == actual[first]) ++first;
  EXPECT_TRUE(first == expected.size() && first == actual.size())
      << relative << ": first difference at byte " << first << " (golden " << expected.size()
      << " bytes, actual " << actual.size() << ")";
}

}  // namespace signts::test
