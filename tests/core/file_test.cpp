// SPDX-License-Identifier: MIT
#include "signts/core/file.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "cli_run.hpp"

using namespace signts::core;
namespace fs = std::filesystem;

namespace {
// In a directory removed when the test binary exits.
fs::path scratch(const char* name) {
  static const signts::test::ScratchDir dir("file_test");
  return dir.path() / name;
}
std::size_t entries(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}
}  // namespace

TEST(AtomicFile, AbandonedFileLeavesNothingBehind) {
  const auto path = scratch("abandoned.bin");
  const std::size_t before = entries(path.parent_path());
  {
    auto f = AtomicFile::create(path.string());
    ASSERT_TRUE(f);
    ASSERT_TRUE(f->write(std::string("partial")));
  }  // no commit
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(entries(path.parent_path()), before);
}

TEST(AtomicFile, CommitReplacesTheFinalFile) {
  const auto path = scratch("committed.bin");
  ASSERT_TRUE(write_text_atomic(path.string(), "old"));
  ASSERT_TRUE(write_text_atomic(path.string(), "new"));
  EXPECT_EQ(read_text_file(path.string()).value(), "new");
}

TEST(ReadFile, MissingFileIsAnIoErrorNamingTheFile) {
  auto r = read_file("/nonexistent/dir/x.baf");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::Io);
  EXPECT_NE(r.error().message().find("/nonexistent/dir/x.baf"), std::string::npos);
}
