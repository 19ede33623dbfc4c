// SPDX-License-Identifier: MIT
#include "signts/core/file.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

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

// A SIGINT, SIGTERM, SIGHUP or SIGQUIT that ends the process removes the hidden temporary
// (.NAME.tmpPID) of every file being written, and the process still ends by
// that signal; a command's own handler (one that stops and finishes) is kept.
TEST(AtomicFile, TheSignalThatEndsTheProcessRemovesItsTemporaries) {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
    const auto dir = scratch(("signal" + std::to_string(sig)).c_str());
    fs::create_directories(dir);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      const struct rlimit no_core { 0, 0 };
      ::setrlimit(RLIMIT_CORE, &no_core);  // SIGQUIT's default action dumps core
      auto a = AtomicFile::create((dir / "a.bin").string());
      auto b = AtomicFile::create((dir / "b.bin").string());
      if (!a || !b || !a->write(std::string("partial")) || !b->write(std::string("partial"))) ::_exit(1);
      std::fflush(a->handle());
      ::raise(sig);
      ::_exit(2);  // not reached: the signal ends the process
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_EQ(entries(dir), 0u) << "a temporary is left in " << dir;
  }
}

// A scratch directory and its file (standard input spooled for an importer)
// are removed by the signal that ends the process, the file first.
TEST(RemoveOnSignal, TheSignalRemovesAScratchFileAndItsDirectory) {
  const auto dir = scratch("spool_signal");
  fs::create_directories(dir);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const fs::path sub = dir / "signts-stdin-x";
    fs::create_directories(sub);
    std::ofstream(sub / "-") << "spooled";
    if (!remove_on_signal((sub / "-").string()) || !remove_on_signal(sub.string(), true)) ::_exit(1);
    ::raise(SIGTERM);
    ::_exit(2);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status);
  EXPECT_EQ(entries(dir), 0u) << "the spool is left in " << dir;
}

// An output named by a symbolic link replaced the link with a regular file and
// left the file it named as it was; it now writes through the link (as cp,
// ffmpeg and tsp do), also when the link dangles, and an existing file keeps
// its mode.
TEST(AtomicFile, WritesThroughASymbolicLinkAndKeepsTheFilesMode) {
  const auto dir = scratch("links");
  fs::create_directories(dir / "store");
  const fs::path target = dir / "store" / "target.ts", link = dir / "link.ts";
  std::ofstream(target) << "old";
  fs::permissions(target, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  fs::create_symlink(fs::path("store") / "target.ts", link);
  ASSERT_TRUE(write_text_atomic(link.string(), "new"));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(signts::test::slurp(target.string()), "new");
  EXPECT_EQ(fs::status(target).permissions() & fs::perms::mask,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_EQ(entries(dir / "store"), 1u);
  const fs::path dangling = dir / "dangling.ts";
  fs::create_symlink(fs::path("store") / "made.ts", dangling);
  ASSERT_TRUE(write_text_atomic(dangling.string(), "made"));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dangling)));
  EXPECT_EQ(signts::test::slurp((dir / "store" / "made.ts").string()), "made");
}

TEST(AtomicFile, CommitReplacesTheFinalFile) {
  const auto path = scratch("committed.bin");
  ASSERT_TRUE(write_text_atomic(path.string(), "old"));
  ASSERT_TRUE(write_text_atomic(path.string(), "new"));
  EXPECT_EQ(read_text_file(path.string()).value(), "new");
}

// A command must not write over its own input (signts import x.bvh -o x.bvh).
TEST(SameFile, NamesOfOneFileAreTheSameFileAndOthersAreNot) {
  const auto dir = std::filesystem::temp_directory_path() / "signts_same_file";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string a = (dir / "a.bvh").string(), link = (dir / "link.bvh").string();
  std::ofstream(a) << "HIERARCHY\n";
  std::filesystem::create_hard_link(a, link);
  EXPECT_TRUE(same_file(a, a));
  EXPECT_TRUE(same_file(a, (dir / "." / "a.bvh").string()));
  EXPECT_TRUE(same_file(a, link));                       // by device and inode
  EXPECT_FALSE(same_file(a, (dir / "b.bvh").string()));  // not there: another path
  EXPECT_TRUE(same_file((dir / "new.baf").string(), (dir / "x" / ".." / "new.baf").string()));
  EXPECT_FALSE(same_file("-", "-"));
  auto r = check_output_is_not_input(link, a);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
  EXPECT_TRUE(check_output_is_not_input((dir / "out.baf").string(), a).ok());
  std::filesystem::remove_all(dir);
}

TEST(ReadFile, MissingFileIsAnIoErrorNamingTheFile) {
  auto r = read_file("/nonexistent/dir/x.baf");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::Io);
  EXPECT_NE(r.error().message().find("/nonexistent/dir/x.baf"), std::string::npos);
}

TEST(FileBytes, MapsARegularFileWithTheBytesReadFileReads) {
  const auto path = scratch("mapped.bin");
  std::vector<std::uint8_t> bytes(10000);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i * 7 + 3);
  ASSERT_TRUE(write_file_atomic(path.string(), bytes));
  auto f = FileBytes::open(path.string());
  ASSERT_TRUE(f);
  const auto moved = std::move(*f);  // the view survives a move (mapped: same pages)
  ASSERT_EQ(moved.bytes().size(), bytes.size());
  EXPECT_TRUE(std::equal(bytes.begin(), bytes.end(), moved.bytes().begin()));
  EXPECT_EQ(std::vector<std::uint8_t>(moved.bytes().begin(), moved.bytes().end()),
            read_file(path.string()).value());
}

TEST(FileBytes, EmptyFileAndDeviceAreReadNotMapped) {
  const auto empty = scratch("empty.bin");
  ASSERT_TRUE(write_file_atomic(empty.string(), {}));
  auto e = FileBytes::open(empty.string());
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->bytes().empty());
  auto d = FileBytes::open("/dev/null");  // not a regular file: read_file's path
  ASSERT_TRUE(d);
  EXPECT_TRUE(d->bytes().empty());
}

TEST(FileBytes, MissingFileAndDirectoryAreIoErrorsNamingThem) {
  for (const std::string& p : {std::string("/nonexistent/dir/x.sgn"), scratch("").string()}) {
    auto r = FileBytes::open(p);
    ASSERT_FALSE(r) << p;
    EXPECT_EQ(r.error().code, ErrorCode::Io);
    EXPECT_NE(r.error().message().find(p), std::string::npos) << r.error().message();
  }
}
