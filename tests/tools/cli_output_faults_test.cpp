// SPDX-License-Identifier: MIT
// Output faults, for every command that writes a file: a full disk
// (/dev/full), an output directory that is not writable, and an output path
// that is a directory. Each must exit 4 with a one-line error that names the
// output, and leave no file under the final name (and never replace a device
// node or a directory).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "test_data.hpp"

namespace fs = std::filesystem;
using signts::test::CliResult;
using signts::test::ScratchDir;

namespace {

struct Writer {
  const char* name;
  std::string args;  ///< "OUT" stands for the output path
  const char* ext;   ///< the output's extension, for the directory cases
};

// Inputs, made once per process (on first use, not at registration) in a
// world-readable scratch folder.
std::string input_dir() {
  return (fs::temp_directory_path() / ("signts_output_faults_in_" + std::to_string(::getpid()))).string();
}

bool make_inputs() {
  static const bool made = [] {
    static const ScratchDir dir("output_faults_in");  // the folder input_dir() names
    fs::permissions(dir.path(), fs::perms::all, fs::perm_options::replace);
    const auto r1 = signts::test::run_signts(dir, "generate --seconds 1 -o clip.baf");
    const auto r2 = signts::test::run_signts(dir, "encode --codec v1 clip.baf -o clip.sgn");
    const auto r3 = signts::test::run_signts(
        dir, "mux '" + signts::test::sample_path("broadcast_cbr.ts") + "' --motion clip.sgn -o muxed.ts");
    return r1.exit_code == 0 && r2.exit_code == 0 && r3.exit_code == 0;
  }();
  return made;
}

// Names the case in test listings (instead of the struct's bytes).
void PrintTo(const Writer& w, std::ostream* os) { *os << w.name; }

std::vector<Writer> writers() {
  const std::string in = input_dir() + "/";
  const std::string ts = "'" + signts::test::sample_path("broadcast_cbr.ts") + "'";
  return {
      {"generate", "generate --seconds 1 -o OUT", ".baf"},
      {"import", "import '" + signts::test::sample_path("sgg_essen.pose") + "' -o OUT", ".baf"},
      {"encode", "encode --codec v2 " + in + "clip.baf -o OUT", ".sgn"},
      {"decode", "decode " + in + "clip.sgn -o OUT", ".baf"},
      {"export", "export " + in + "clip.baf -o OUT", ".bvh"},
      {"train", "train " + in + "clip.baf -o OUT", ".tables"},
      {"mux", "mux " + ts + " --motion " + in + "clip.sgn -o OUT", ".ts"},
      {"demux-baf", "demux " + in + "muxed.ts -o OUT", ".baf"},
      {"demux-es", "demux " + in + "muxed.ts --es OUT", ".sgn"},
      {"bitrate-csv", "bitrate " + ts + " --csv OUT", ".csv"},
      {"render-png", "render " + in + "clip.baf --frames 3 --size 64x48 -f png -o OUT", ".png"},
      {"render-video", "render " + in + "clip.baf --frames 0:4 --size 64x48 -f matroska -o OUT", ".mkv"},
  };
}

std::string with_out(std::string args, const std::string& out) {
  const auto at = args.find("OUT");
  return args.replace(at, 3, "'" + out + "'");
}

// Root ignores directory permissions, so root tests an unwritable folder as
// user nobody.
const char* const kAsNobody = "setpriv --reuid=65534 --regid=65534 --clear-groups ";

void expect_output_error(const CliResult& r, const std::string& what) {
  EXPECT_EQ(r.exit_code, 4) << what << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": " << r.err;
}

bool is_char_device(const char* path) {
  struct stat st {};
  return ::stat(path, &st) == 0 && S_ISCHR(st.st_mode);
}

class OutputFaults : public ::testing::TestWithParam<Writer> {
 protected:
  void SetUp() override {
    if (!fs::exists(SIGNTS_BIN)) GTEST_SKIP() << "signts binary not built";
    ASSERT_TRUE(make_inputs()) << "could not make the inputs in " << input_dir();
  }
};

}  // namespace

TEST_P(OutputFaults, FullDiskExitsFourAndKeepsTheDevice) {
  const Writer& w = GetParam();
  if (!is_char_device("/dev/full")) GTEST_SKIP() << "no /dev/full";
  ScratchDir dir(std::string("faults_full_") + w.name);
  const CliResult r = signts::test::run_signts(dir, with_out(w.args, "/dev/full"));
  expect_output_error(r, w.name);
  EXPECT_NE(r.err.find("/dev/full"), std::string::npos) << w.name << ": " << r.err;
  EXPECT_TRUE(is_char_device("/dev/full")) << w.name << " replaced /dev/full";
  EXPECT_EQ(dir.entries(), 0u) << w.name;
}

TEST_P(OutputFaults, UnwritableDirectoryExitsFourAndLeavesNothing) {
  const Writer& w = GetParam();
  ScratchDir dir(std::string("faults_ro_") + w.name);
  fs::permissions(dir.path(), fs::perms::all, fs::perm_options::replace);
  const fs::path ro = dir.path() / "readonly";
  fs::create_directory(ro);
  fs::permissions(ro,
                  fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                      fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec,
                  fs::perm_options::replace);
  const bool root = ::geteuid() == 0;
  if (root && std::system("setpriv --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "running as root without setpriv: directory permissions cannot be tested";
  const std::string out = (ro / (std::string("out") + w.ext)).string();
  const CliResult r = signts::test::run_signts(dir, with_out(w.args, out), root ? kAsNobody : "");
  expect_output_error(r, w.name);
  EXPECT_NE(r.err.find(out), std::string::npos) << w.name << ": " << r.err;
  EXPECT_TRUE(fs::is_empty(ro)) << w.name;
  fs::permissions(ro, fs::perms::owner_all, fs::perm_options::replace);
}

TEST_P(OutputFaults, OutputPathThatIsADirectoryExitsFourAndKeepsIt) {
  const Writer& w = GetParam();
  ScratchDir dir(std::string("faults_dir_") + w.name);
  const fs::path target = dir.path() / (std::string("out") + w.ext);
  fs::create_directory(target);
  const CliResult r = signts::test::run_signts(dir, with_out(w.args, target.string()));
  expect_output_error(r, w.name);
  EXPECT_TRUE(fs::is_directory(target)) << w.name;
  EXPECT_TRUE(fs::is_empty(target)) << w.name;
  EXPECT_EQ(dir.entries(), 1u) << w.name << ": a temporary was left";
}

// Standard output is an output too: "-o -" into a full disk fails the same way.
TEST(OutputFaultsStdout, WritingToAFullStandardOutputExitsFour) {
  if (!fs::exists(SIGNTS_BIN)) GTEST_SKIP() << "signts binary not built";
  if (!is_char_device("/dev/full")) GTEST_SKIP() << "no /dev/full";
  ASSERT_TRUE(make_inputs());
  ScratchDir dir("faults_stdout");
  for (const std::string& args :
       {"decode " + input_dir() + "/clip.sgn -o -",
        "render " + input_dir() + "/clip.baf --frames 0:4 --size 64x48 -f matroska -o -"}) {
    const std::string cmd = "cd '" + dir.path().string() + "' && '" SIGNTS_BIN "' " + args +
                            " >/dev/full 2>'" + dir.file("err") + "' </dev/null";
    const int status = std::system(cmd.c_str());
    EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 4) << args;
    const std::string err = signts::test::slurp(dir.file("err"));
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << args << ": " << err;
  }
}

// A closed pipe is an output error too: a reader that has gone (`| head -c 1M`,
// a tsp that exited) must give exit 4 and one line, not a silent death by
// SIGPIPE (exit 141 from the shell). The pipe's read end is closed before the
// command starts, so that its first write fails whatever the timing.
TEST(OutputFaultsStdout, WritingToAClosedPipeExitsFour) {
  if (!fs::exists(SIGNTS_BIN)) GTEST_SKIP() << "signts binary not built";
  ASSERT_TRUE(make_inputs());
  ScratchDir dir("faults_pipe");
  const std::string in = input_dir() + "/";
  const std::string ts = signts::test::sample_path("broadcast_cbr.ts");
  const std::vector<std::vector<std::string>> cases = {
      {"mux", ts, "--motion", in + "clip.sgn", "-o", "-"},
      {"relay", ts, "-o", "-"},
      {"decode", in + "clip.sgn", "-o", "-"},
      {"demux", in + "muxed.ts", "--es", "-"},
      {"render", in + "clip.baf", "--frames", "0:4", "--size", "64x48", "-f", "matroska", "-o", "-"},
  };
  for (const auto& c : cases) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    ::close(fds[0]);
    const std::string err_path = dir.file("err");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    posix_spawn_file_actions_addclose(&fa, fds[1]);
    posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    std::vector<std::string> args = {SIGNTS_BIN};
    args.insert(args.end(), c.begin(), c.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    ASSERT_EQ(posix_spawn(&pid, SIGNTS_BIN, &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[1]);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << c[0] << ": ended by signal "
                                   << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    EXPECT_EQ(WEXITSTATUS(status), 4) << c[0];
    const std::string err = signts::test::slurp(err_path);
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << c[0] << ": " << err;
    EXPECT_NE(err.find("-: "), std::string::npos) << c[0] << ": " << err;
  }
}

// A report on standard output is an output as well: `signts eval --json >
// r.json` on a full disk must not exit 0 with an empty report (every report
// printed with printf or print_json exited 0 before main flushed and checked).
TEST(OutputFaultsStdout, AReportToAFullStandardOutputExitsFour) {
  if (!fs::exists(SIGNTS_BIN)) GTEST_SKIP() << "signts binary not built";
  if (!is_char_device("/dev/full")) GTEST_SKIP() << "no /dev/full";
  ASSERT_TRUE(make_inputs());
  ScratchDir dir("faults_report");
  const std::string in = input_dir() + "/";
  for (const std::string& args :
       {"eval --codec v4 " + in + "clip.baf", "eval --codec v1 --json " + in + "clip.baf",
        "info " + in + "clip.sgn", "info --json " + in + "muxed.ts", "bitrate " + in + "muxed.ts",
        "encode --codec v4 --json " + in + "clip.baf -o out.sgn",
        "decode --json " + in + "clip.sgn -o out.baf", "demux --json " + in + "muxed.ts --es out2.sgn"}) {
    const std::string cmd = "cd '" + dir.path().string() + "' && '" SIGNTS_BIN "' " + args +
                            " >/dev/full 2>'" + dir.file("err") + "' </dev/null";
    const int status = std::system(cmd.c_str());
    EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 4) << args;
    const std::string err = signts::test::slurp(dir.file("err"));
    EXPECT_NE(err.find("standard output: No space left on device"), std::string::npos) << args << ": " << err;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryWriter, OutputFaults, ::testing::ValuesIn(writers()),
                         [](const ::testing::TestParamInfo<Writer>& i) {
                           std::string n = i.param.name;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });
