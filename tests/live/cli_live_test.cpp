// SPDX-License-Identifier: MIT
// signts send / signts receive on 127.0.0.1: the round trip equals encode + decode,
// SIGTERM finalizes the outputs, usage and input errors give their exit codes.
#include <gtest/gtest.h>

#include <chrono>

#include "cli_run.hpp"
#include "live_test_util.hpp"
#include "signts/codec/baf.hpp"
#include "signts/codec/codec.hpp"
#include "test_data.hpp"

namespace signts::test {
namespace {

std::string bin() { return std::string("'") + SIGNTS_BIN + "'"; }

TEST(LiveCli, SendReceiveRoundTripEqualsEncodeDecode) {
  for (const char* codec : {"v1", "v3"}) {
    ScratchDir dir(std::string("live_cli_rt_") + codec);
    ASSERT_EQ(run_signts(dir, "generate --seconds 10 -o clip.baf").exit_code, 0);
    ASSERT_EQ(run_signts(dir, std::string("encode --codec ") + codec + " clip.baf -o clip.sgn").exit_code, 0);
    ASSERT_EQ(run_signts(dir, "decode clip.sgn -o ref.baf").exit_code, 0);
    const std::uint16_t port = live::test::free_port();
    const std::string p = std::to_string(port);
    // The receiver first (in the background), then the sender 20 times faster than real time.
    const std::string cmd =
        "cd '" + dir.path().string() + "' && (" + bin() + " receive --listen 127.0.0.1:" + p +
        " -o got.baf --es got.sgn --frames 250 --duration 8 --json > r.json 2> r.err &" + " sleep 0.3; " +
        bin() + " send clip.baf --to 127.0.0.1:" + p + " --codec " + codec +
        " --transition 0 --clock-rate 20 --json > s.json 2> s.err; echo $? > s.rc; wait $!;" +
        " echo $? > r.rc)";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    EXPECT_EQ(slurp(dir.file("s.rc")), "0\n") << slurp(dir.file("s.err"));
    ASSERT_EQ(slurp(dir.file("r.rc")), "0\n") << slurp(dir.file("r.err"));
    auto got = codec::read_baf(dir.file("got.baf"));
    auto ref = codec::read_baf(dir.file("ref.baf"));
    ASSERT_TRUE(got) << got.error().message();
    ASSERT_TRUE(ref);
    ASSERT_EQ(got->frames.size(), 250u);
    ASSERT_EQ(ref->frames.size(), 250u);
    for (std::size_t k = 0; k < 250; ++k)
      ASSERT_EQ(got->frames[k].bones, ref->frames[k].bones) << codec << " frame " << k;
    const std::string r = slurp(dir.file("r.json"));
    EXPECT_NE(r.find("\"datagrams_lost\": 0"), std::string::npos) << r;
    EXPECT_NE(r.find("\"max_datagram\": 5"), std::string::npos) << r;  // 5xx bytes, never more than 512
    EXPECT_NE(slurp(dir.file("s.json")).find("\"clip_frames\": 250"), std::string::npos);
    // The .sgn written from the received units decodes too.
    EXPECT_EQ(run_signts(dir, "decode got.sgn -o es.baf").exit_code, 0);
  }
}

// Two sessions in one capture (the sender restarted): the second's PTS went
// back to 0, and a second one at 50 fps gave the whole clip 50 fps (the first
// session then played at double speed) and a .sgn that decode refused. Now a
// session of the first one's rate continues the PTS, another rate is left out
// of the clip and of --es, with a warning.
TEST(LiveCli, ASenderRestartedContinuesTheClipOrIsLeftOutWithAnotherRate) {
  ScratchDir dir("live_cli_two");
  ASSERT_EQ(run_signts(dir, "generate --seconds 2 -o clip.baf").exit_code, 0);
  std::size_t one = 0;  // the frames of one session
  for (const std::string second : {"--fps 50", "--codec v3"}) {
    const std::string p = std::to_string(live::test::free_port());
    const std::string send =
        bin() + " send clip.baf --to 127.0.0.1:" + p + " --transition 0 --clock-rate 10 -q";
    const std::string cmd = "cd '" + dir.path().string() + "' && (" + bin() +
                            " receive --listen 127.0.0.1:" + p +
                            " -o got.baf --es got.sgn --duration 3 2> r.err & sleep 0.3; " + send +
                            "; sleep 0.7; " + send + " " + second + "; wait $!; echo $? > r.rc)";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    ASSERT_EQ(slurp(dir.file("r.rc")), "0\n") << slurp(dir.file("r.err"));
    auto got = codec::read_baf(dir.file("got.baf"));
    ASSERT_TRUE(got) << got.error().message();
    EXPECT_EQ(got->rate, (codec::FrameRate{25, 1})) << second;
    EXPECT_EQ(run_signts(dir, "decode got.sgn -o es.baf").exit_code, 0) << second;
    for (std::size_t k = 1; k < got->frames.size(); ++k)
      ASSERT_GT(*got->frames[k].pts_90k, *got->frames[k - 1].pts_90k) << second << " frame " << k;
    if (second == "--fps 50") {
      one = got->frames.size();
      EXPECT_GE(one, 50u);
      EXPECT_LT(one, 70u) << "the second session's frames are not in the clip";
      EXPECT_NE(slurp(dir.file("r.err")).find("left out of the clip"), std::string::npos)
          << slurp(dir.file("r.err"));
    } else {
      // Both sessions (a sender's frame count varies by a few with its clock
      // and the machine's load).
      EXPECT_GT(got->frames.size(), one * 3 / 2);
      EXPECT_LT(got->frames.size(), one * 5 / 2);
    }
  }
}

TEST(LiveCli, SigtermStopsTheReceiverAndFinalizesItsOutput) {
  ScratchDir dir("live_cli_term");
  ASSERT_EQ(run_signts(dir, "generate --seconds 2 -o clip.baf").exit_code, 0);
  const std::string p = std::to_string(live::test::free_port());
  const std::string cmd = "cd '" + dir.path().string() + "' && (" + bin() + " receive --listen :" + p +
                          " -o got.baf --duration 20 2> r.err & R=$!; sleep 0.3; " + bin() +
                          " send clip.baf --to 127.0.0.1:" + p +
                          " --duration 1 2> s.err; kill -TERM $R; wait $R; echo $? > r.rc)";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(slurp(dir.file("r.rc")), "0\n") << slurp(dir.file("r.err"));
  auto got = codec::read_baf(dir.file("got.baf"));
  ASSERT_TRUE(got);
  EXPECT_GE(got->frames.size(), 10u);  // about 1 s at 25 fps, received in real time
  EXPECT_LE(got->frames.size(), 40u);
}

TEST(LiveCli, ReceiveRendersWhatArrived) {
  ScratchDir dir("live_cli_render");
  ASSERT_EQ(run_signts(dir, "generate --seconds 2 -o clip.baf").exit_code, 0);
  const std::string p = std::to_string(live::test::free_port());
  const std::string cmd =
      "cd '" + dir.path().string() + "' && (" + bin() + " receive --listen 127.0.0.1:" + p +
      " --render got.mp4 --frames 20 --duration 8 --json > r.json 2> r.err & R=$!; sleep 0.3; " + bin() +
      " send clip.baf --to 127.0.0.1:" + p + " --clock-rate 10 2> s.err; wait $R; echo $? > r.rc)";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ASSERT_EQ(slurp(dir.file("r.rc")), "0\n") << slurp(dir.file("r.err"));
  EXPECT_GT(std::filesystem::file_size(dir.file("got.mp4")), 1000u);
  EXPECT_FALSE(std::filesystem::exists(dir.file("got.mp4.receive.baf")));  // the temporary is gone
  EXPECT_NE(slurp(dir.file("r.json")).find("\"frames_written\": 20"), std::string::npos)
      << slurp(dir.file("r.json"));
}

// An output that cannot be created fails at once (exit 4), before anything is
// received, as ffmpeg does: not after a whole capture that is then lost.
TEST(LiveCli, ReceiveFailsAtOnceWhenItsOutputCannotBeCreated) {
  ScratchDir dir("live_cli_bad_output");
  const std::string listen = " --listen 127.0.0.1:" + std::to_string(live::test::free_port());
  for (const std::string out :
       {"-o /nonexistent/x.baf", "-o .", "--es /nonexistent/x.sgn", "--render /nonexistent/x.mp4"}) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = run_signts(dir, "receive" + listen + " " + out + " --duration 5");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.exit_code, 4) << out << ": " << r.err;
    EXPECT_LT(s, 3.0) << out << ": it listened first";
    EXPECT_NE(r.err.find("cannot create"), std::string::npos) << out << ": " << r.err;
  }
}

// A second receive on a port another receive listens on fails with one line
// (exit 4) instead of binding too and taking the stream from the first.
TEST(LiveCli, ASecondReceiveOnTheSamePortIsRefused) {
  ScratchDir dir("live_cli_port_taken");
  const std::string p = std::to_string(live::test::free_port());
  const std::string cmd =
      "cd '" + dir.path().string() + "' && (" + bin() + " receive --listen 127.0.0.1:" + p +
      " -o a.baf --duration 3 2> a.err & R=$!; sleep 0.3; " + bin() + " receive --listen 127.0.0.1:" + p +
      " -o b.baf --duration 1 2> b.err; echo $? > b.rc; kill -TERM $R; wait $R)";
  (void)std::system(cmd.c_str());
  EXPECT_EQ(slurp(dir.file("b.rc")), "4\n") << slurp(dir.file("b.err"));
  EXPECT_NE(slurp(dir.file("b.err")).find("already in use"), std::string::npos) << slurp(dir.file("b.err"));
}

// A receiver that heard only other senders than --from says so, naming them.
TEST(LiveCli, AReceiverThatHeardOnlyOtherSendersSaysSo) {
  ScratchDir dir("live_cli_from");
  ASSERT_EQ(run_signts(dir, "generate --seconds 1 -o clip.baf").exit_code, 0);
  const std::string p = std::to_string(live::test::free_port());
  const std::string cmd =
      "cd '" + dir.path().string() + "' && (" + bin() + " receive --listen 127.0.0.1:" + p +
      " --from 127.0.0.2 -o got.baf --duration 1.5 2> r.err & R=$!; sleep 0.3; " + bin() +
      " send clip.baf --to 127.0.0.1:" + p + " --clock-rate 5 -q 2> s.err; wait $R; echo $? > r.rc)";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(slurp(dir.file("r.rc")), "3\n");
  EXPECT_NE(slurp(dir.file("r.err")).find("all from other senders than --from: 127.0.0.1:"),
            std::string::npos)
      << slurp(dir.file("r.err"));
}

// send says what the importer did to a clip, as encode and mux do: a phone
// video's landmarks on the picture's side are turned upright (import.md 7.1).
// Once a clip, not again on every --loop; -q says nothing.
TEST(LiveCli, SendSaysOnceWhatTheImporterDid) {
  const std::string pose = shared_path("data/motion/slp-pose/hand_estimation_0ff215ef.pose");
  if (!std::filesystem::exists(pose)) GTEST_SKIP() << "no shared data";
  ScratchDir dir("live_cli_import_note");
  const std::string to = " --to 127.0.0.1:" + std::to_string(live::test::free_port());
  auto r = run_signts(dir, "send '" + pose + "'" + to + " --loop --clock-rate 20 --duration 1.5");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::string note = "hand_estimation_0ff215ef.pose: the picture turned 270 degrees clockwise";
  const std::size_t first = r.err.find(note);
  EXPECT_NE(first, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(note, first + 1), std::string::npos) << "told more than once: " << r.err;
  r = run_signts(dir, "send '" + pose + "'" + to + " --clock-rate 20 --duration 0.5 -q");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("turned"), std::string::npos) << r.err;
}

TEST(LiveCli, UsageAndInputErrors) {
  ScratchDir dir("live_cli_err");
  ASSERT_EQ(run_signts(dir, "generate --seconds 1 -o clip.baf").exit_code, 0);
  EXPECT_EQ(run_signts(dir, "send clip.baf").exit_code, 2);
  EXPECT_EQ(run_signts(dir, "send clip.baf --to 127.0.0.1:99999").exit_code, 2);
  EXPECT_EQ(run_signts(dir, "send clip.baf --to 127.0.0.1:5000 --codec v9").exit_code, 2);
  EXPECT_EQ(run_signts(dir, "send --to 127.0.0.1:5000").exit_code, 2);
  auto r = run_signts(dir, "send missing.baf --to 127.0.0.1:5000");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("missing.baf"), std::string::npos) << r.err;
  EXPECT_EQ(run_signts(dir, "receive --listen :5000").exit_code, 2);
  EXPECT_EQ(run_signts(dir, "receive --listen :5000 --view -o x.baf").exit_code, 2);
  EXPECT_EQ(run_signts(dir, "receive --listen :5000 -o x.baf --frames 0").exit_code, 2);
  // Nothing arrives: exit 3, and no output file appears.
  r = run_signts(dir, "receive --listen 127.0.0.1:" + std::to_string(live::test::free_port()) +
                          " -o none.baf --duration 0.3");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("none.baf")));
  // A broadcast address without --broadcast: the kernel's EACCES, with the hint.
  r = run_signts(dir, "send clip.baf --to 127.255.255.255:" + std::to_string(live::test::free_port()) +
                          " --duration 0.3 -q");
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("(a broadcast address: give --broadcast)"), std::string::npos) << r.err;
  // IPv6 is not supported: a usage error saying so.
  r = run_signts(dir, "receive --listen '[::1]:5000' -o x.baf");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("not an IPv4 address"), std::string::npos) << r.err;
  EXPECT_EQ(run_signts(dir, "send --help").exit_code, 0);
  EXPECT_EQ(run_signts(dir, "receive --help").exit_code, 0);
}

}  // namespace
}  // namespace signts::test
