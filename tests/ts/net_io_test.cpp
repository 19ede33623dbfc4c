// SPDX-License-Identifier: MIT
// Pipes and TS over UDP for mux, demux, bitrate and relay, run as real
// processes (shell pipes, sockets on 127.0.0.1 only). Every run is bounded by
// `timeout` and by --udp-timeout; ctest label `net`.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli_run.hpp"
#include "free_port.hpp"
#include "signts/codec/stream.hpp"
#include "test_data.hpp"

namespace {
using signts::test::CliResult;
using signts::test::run_signts;
using signts::test::sample_path;
using signts::test::ScratchDir;
using signts::test::slurp;
using Json = nlohmann::json;

const std::string kBin = SIGNTS_BIN;

std::uint16_t free_port() { return signts::test::free_udp_port(); }

std::string udp(std::uint16_t port) { return "udp://127.0.0.1:" + std::to_string(port); }

// Runs a shell line in `dir`, bounded to 60 s; returns the exit status.
int sh(const ScratchDir& dir, const std::string& line) {
  const std::string cmd = "cd '" + dir.path().string() + "' && timeout 60 sh -c '" + line + "'";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The first `packets` packets of the bundled sample (about 1.2 Mbit/s).
std::string cut_sample(const ScratchDir& dir, std::size_t packets) {
  const std::string all = slurp(sample_path("broadcast_cbr.ts"));
  const std::string path = dir.file("cut.ts");
  std::ofstream(path, std::ios::binary) << all.substr(0, std::min(all.size(), packets * 188));
  return path;
}

// A v1 motion stream of `seconds`.
std::string motion(const ScratchDir& dir, double seconds) {
  EXPECT_EQ(run_signts(dir, "generate -o clip.baf --seconds " + std::to_string(seconds)).exit_code, 0);
  EXPECT_EQ(run_signts(dir, "encode clip.baf -o clip.sgn --codec v1").exit_code, 0);
  return dir.file("clip.sgn");
}

// ------------------------------------------------------------------ pipes

// `signts relay udp://127.0.0.1:PORT -o got.ts --udp-timeout 1 --json` running
// in `dir` (rx.json, rx.err), and a socket `fd` to send it datagrams at `to`.
struct UdpCapture {
  explicit UdpCapture(const ScratchDir& dir) : port(free_port()) {
    const std::string recv =
        "\"" + kBin + "\" relay " + udp(port) + " -o got.ts --udp-timeout 1 --json > rx.json 2> rx.err";
    cmd = "cd '" + dir.path().string() + "' && timeout 30 sh -c '" + recv + "'";
    rx = std::thread([this] { EXPECT_EQ(std::system(cmd.c_str()), 0); });
    EXPECT_TRUE(signts::test::wait_udp_bound(port));
    fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(port);
  }
  // The socket closed, the relay ended (1 s after the last datagram).
  void finish() {
    ::close(fd);
    rx.join();
  }
  std::uint16_t port;
  std::string cmd;
  std::thread rx;
  int fd = -1;
  sockaddr_in to{};
};

TEST(NetPipes, MuxThroughPipesEqualsFileToFile) {
  ScratchDir dir("net_pipe_mux");
  const std::string in = sample_path("broadcast_cbr.ts");
  motion(dir, 2);
  ASSERT_EQ(run_signts(dir, "mux '" + in + "' --motion clip.sgn -o file.ts").exit_code, 0);
  ASSERT_EQ(sh(dir, "cat \"" + in + "\" | \"" + kBin + "\" mux - --motion clip.sgn -o - > pipe.ts"), 0);
  const std::string a = slurp(dir.file("file.ts")), b = slurp(dir.file("pipe.ts"));
  ASSERT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b) << "pipe output differs from the file output (" << a.size() << " vs " << b.size()
                      << ")";
  // --json would share standard output with the stream: refused.
  EXPECT_EQ(run_signts(dir, "mux '" + in + "' --motion clip.sgn -o - --json").exit_code, 2);
}

// File to file takes the copy path (copy_file_range for untouched packets,
// decision 0011); a pipe and --copy-path off take the block path: same bytes. On the
// bundled sample, in insert mode, and on the shared captures when present.
TEST(NetPipes, MuxCopyPathEqualsThePipeAndBlockPaths) {
  ScratchDir dir("net_copy_path");
  motion(dir, 2);
  std::vector<std::string> inputs = {sample_path("broadcast_cbr.ts")};
  std::error_code ec;  // the shared captures, when ../shared is there
  for (const auto& e : std::filesystem::directory_iterator(signts::test::shared_path("data/ts"), ec))
    if (e.path().extension() == ".ts") inputs.push_back(e.path().string());
  std::sort(inputs.begin() + 1, inputs.end());
  std::size_t compared = 0;
  for (const std::string& in : inputs) {
    for (const std::string mode : {"", " --insert"}) {
      SCOPED_TRACE(in + mode);
      std::filesystem::remove(dir.file("file.ts"));
      const CliResult f = run_signts(
          dir, "mux '" + in + "' --motion clip.sgn --truncate -o file.ts --copy-path on --json" + mode);
      const CliResult b =
          run_signts(dir, "mux '" + in + "' --motion clip.sgn --truncate -o block.ts --copy-path off" + mode);
      const int p =
          sh(dir, "cat \"" + in + "\" | \"" + kBin + "\" mux - --motion clip.sgn --truncate -o - -q" + mode +
                      " > pipe.ts 2> /dev/null");
      EXPECT_EQ(f.exit_code, b.exit_code) << f.err << b.err;
      EXPECT_EQ(f.exit_code, p);
      if (f.exit_code != 0) continue;  // a capture the mux cannot take (no PCR, no room): refused alike
      const Json j = Json::parse(f.out);
      EXPECT_EQ(j["copy_path"]["on"], true) << f.out;
      EXPECT_GT(j["copy_path"]["copied_bytes"].get<std::uint64_t>(), 0u);
      const std::string a = slurp(dir.file("file.ts"));
      EXPECT_TRUE(a == slurp(dir.file("pipe.ts"))) << "copy path differs from the pipe";
      EXPECT_TRUE(a == slurp(dir.file("block.ts"))) << "copy path differs from --copy-path off";
      ++compared;
    }
  }
  EXPECT_GE(compared, 2u);  // the bundled sample, both modes
  EXPECT_EQ(run_signts(dir, "mux '" + inputs[0] + "' --motion clip.sgn -o x.ts --copy-path maybe").exit_code,
            2);
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.ts")));
}

// An output that is not a regular file (a FIFO) is written in place through
// the block path, and -v says why the copy path is off.
TEST(NetPipes, MuxIntoAFifoFallsBackToTheBlockPath) {
  ScratchDir dir("net_copy_fifo");
  const std::string in = sample_path("broadcast_cbr.ts");
  motion(dir, 2);
  ASSERT_EQ(run_signts(dir, "mux '" + in + "' --motion clip.sgn -o file.ts").exit_code, 0);
  ASSERT_EQ(sh(dir, "mkfifo out.fifo"), 0);
  ASSERT_EQ(
      sh(dir, "(cat out.fifo > got.ts &) ; \"" + kBin + "\" mux \"" + in +
                  "\" --motion clip.sgn -o out.fifo --copy-path on -v 2> err.txt; s=$?; sleep 0.2; exit $s"),
      0)
      << slurp(dir.file("err.txt"));
  for (int i = 0; i < 50 && slurp(dir.file("got.ts")).size() < slurp(dir.file("file.ts")).size(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the background cat drains the FIFO
  EXPECT_TRUE(slurp(dir.file("got.ts")) == slurp(dir.file("file.ts")));
  EXPECT_NE(slurp(dir.file("err.txt")).find("copy path off: the output is not a regular file"),
            std::string::npos)
      << slurp(dir.file("err.txt"));
}

TEST(NetPipes, DemuxAndBitrateReadStandardInput) {
  ScratchDir dir("net_pipe_demux");
  motion(dir, 2);
  ASSERT_EQ(
      run_signts(dir, "mux '" + sample_path("broadcast_cbr.ts") + "' --motion clip.sgn -o m.ts").exit_code,
      0);
  ASSERT_EQ(run_signts(dir, "demux m.ts --es file.sgn -o file.baf").exit_code, 0);
  ASSERT_EQ(sh(dir, "cat m.ts | \"" + kBin + "\" demux - --es pipe.sgn -o pipe.baf"), 0);
  EXPECT_EQ(slurp(dir.file("file.sgn")), slurp(dir.file("pipe.sgn")));
  EXPECT_EQ(slurp(dir.file("file.baf")), slurp(dir.file("pipe.baf")));
  EXPECT_EQ(slurp(dir.file("file.sgn")),
            slurp(dir.file("clip.sgn")).substr(0, slurp(dir.file("file.sgn")).size()));
  // bitrate: the same report but for the input's name.
  const CliResult f = run_signts(dir, "bitrate m.ts --json");
  ASSERT_EQ(sh(dir, "cat m.ts | \"" + kBin + "\" bitrate - --json > pipe.json"), 0);
  ASSERT_EQ(f.exit_code, 0);
  Json jf = Json::parse(f.out), jp = Json::parse(slurp(dir.file("pipe.json")));
  EXPECT_EQ(jp["input"], "-");
  jf.erase("input");
  jp.erase("input");
  EXPECT_EQ(jf, jp);
  // --render reads its input twice: not from a pipe.
  EXPECT_EQ(sh(dir, "cat m.ts | \"" + kBin + "\" demux - --render r.mp4 2>/dev/null"), 2);
}

// ------------------------------------------------------------------ UDP

// relay file -> UDP -> relay UDP -> file: the same bytes, 7 packets per datagram.
TEST(NetUdp, RelayCarriesTheFileByteForByte) {
  ScratchDir dir("net_udp_relay");
  const std::string in = cut_sample(dir, 1400);  // 263 200 bytes, ~1.8 s
  const std::uint16_t port = free_port();
  const std::string recv =
      "\"" + kBin + "\" relay " + udp(port) + " -o got.ts --udp-timeout 1.5 --json > rx.json";
  const std::string send = "\"" + kBin + "\" relay cut.ts --realtime -o " + udp(port) + " --json > tx.json";
  ASSERT_EQ(sh(dir, recv + " & sleep 0.3; " + send + "; wait $!"), 0);
  EXPECT_TRUE(slurp(in) == slurp(dir.file("got.ts")));
  const Json rx = Json::parse(slurp(dir.file("rx.json"))), tx = Json::parse(slurp(dir.file("tx.json")));
  EXPECT_EQ(rx["udp_input"]["cc_errors"], 0);
  EXPECT_EQ(rx["udp_input"]["max_datagram"], 1316);
  EXPECT_EQ(rx["udp_input"]["ended"], "timeout");
  EXPECT_EQ(rx["udp_input"]["datagrams"], tx["udp_output"]["datagrams"]);
  EXPECT_EQ(tx["udp_output"]["packets"], 1400);
  EXPECT_EQ(tx["realtime"]["pcr_pid"], 0x100);
  EXPECT_EQ(tx["realtime"]["discontinuities"], 0);
}

// A file sent to udp:// without --realtime goes as fast as it is read (60 s
// of a 16 Mbit/s stream in half a second: a receiver loses 15-24 %): said at
// once, by relay and mux, and in their JSON; --realtime says nothing.
TEST(NetUdp, AFileSentAtFullSpeedIsWarnedOf) {
  ScratchDir dir("net_udp_full_speed");
  motion(dir, 2);
  const std::string in = sample_path("broadcast_cbr.ts");
  const std::uint16_t port = free_port();  // nobody listens: the datagrams are lost, as sent
  for (const std::string& cmd : {"relay '" + in + "' -o " + udp(port) + " --json",
                                 "mux '" + in + "' --motion clip.sgn -o " + udp(port) + " --json"}) {
    const CliResult r = run_signts(dir, cmd);
    ASSERT_EQ(r.exit_code, 0) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("goes to " + udp(port) + " as fast as it is read"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("as fast as it is read"), r.err.rfind("as fast as it is read"))
        << "said twice: " << r.err;
    EXPECT_NE(r.out.find("as fast as it is read"), std::string::npos) << r.out;
  }
  const CliResult paced =
      run_signts(dir, "relay '" + in + "' -o " + udp(port) + " --realtime --duration 0.3");
  EXPECT_EQ(paced.err.find("as fast as it is read"), std::string::npos) << paced.err;
}

// mux file -> UDP, demux UDP -> the motion that the file-to-file mux carries.
TEST(NetUdp, MuxToUdpThenDemuxFromUdpGivesTheMotion) {
  ScratchDir dir("net_udp_mux");
  motion(dir, 2);
  const std::string in = sample_path("broadcast_cbr.ts");
  ASSERT_EQ(run_signts(dir, "mux '" + in + "' --motion clip.sgn -o m.ts").exit_code, 0);
  ASSERT_EQ(run_signts(dir, "demux m.ts --es file.sgn").exit_code, 0);
  const std::uint16_t port = free_port();
  const std::string recv =
      "\"" + kBin + "\" demux " + udp(port) + " --es udp.sgn --udp-timeout 1.5 --json > rx.json";
  const std::string send = "\"" + kBin + "\" mux \"" + in + "\" --motion clip.sgn --realtime -o " + udp(port);
  ASSERT_EQ(sh(dir, recv + " & sleep 0.3; " + send + "; wait $!"), 0);
  EXPECT_EQ(slurp(dir.file("file.sgn")), slurp(dir.file("udp.sgn")));
  const Json rx = Json::parse(slurp(dir.file("rx.json")));
  EXPECT_EQ(rx["udp_input"]["cc_errors"], 0);
  EXPECT_GT(rx["frames"].get<int>(), 40);
}

// A live multiplex (udp://) muxed with a file's motion: the engine held a
// second of the input back and wrote it in large blocks, so the output came
// 1.2 s late on average and the end in one burst. It now passes the input on
// within about 0.1 s: when the input's playout ends, nearly all of the output
// has arrived.
TEST(NetUdp, MuxOfALiveInputPassesItOnAtOnce) {
  ScratchDir dir("net_udp_live_in");
  motion(dir, 4);
  const std::uint16_t in_port = free_port(), out_port = free_port();
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in at{};
  at.sin_family = AF_INET;
  at.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  at.sin_port = htons(out_port);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&at), sizeof at), 0);
  const timeval tick{0, 100'000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tick, sizeof tick);
  std::atomic<std::size_t> packets{0};
  std::atomic<bool> stop{false};
  std::thread rx([&] {
    std::vector<char> buf(65536);
    while (!stop) {
      const ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
      if (n > 0) packets += static_cast<std::size_t>(n) / 188;
    }
  });
  const std::string mux = "\"" + kBin + "\" mux udp://@127.0.0.1:" + std::to_string(in_port) +
                          " --motion clip.sgn -o " + udp(out_port) +
                          " --udp-timeout 1.5 --json > mux.json 2> mux.err";
  const std::string cmd = "cd '" + dir.path().string() + "' && timeout 60 sh -c '" + mux + "'";
  std::thread muxer([&] { EXPECT_EQ(std::system(cmd.c_str()), 0); });
  ASSERT_TRUE(signts::test::wait_udp_bound(in_port));
  ASSERT_EQ(sh(dir, "\"" + kBin + "\" relay \"" + sample_path("broadcast_cbr.ts") + "\" --realtime -o " +
                        udp(in_port) + " -q"),
            0);
  const std::size_t at_end = packets;  // the input's playout (5 s) is over
  muxer.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop = true;
  rx.join();
  ::close(fd);
  const Json m = Json::parse(slurp(dir.file("mux.json")));
  const std::size_t total = packets;
  EXPECT_EQ(total, m["packets_written"].get<std::size_t>()) << slurp(dir.file("mux.err"));
  EXPECT_GT(m["motion_packets"].get<int>(), 100);
  // The last 0.1 s (80 packets of 3988) is held until the input stops; 1 s was.
  EXPECT_GE(at_end, total * 9 / 10) << at_end << " of " << total << " packets out when the input ended";
}

// bitrate over UDP measures what the file measures (same PCR time base).
TEST(NetUdp, BitrateFromUdp) {
  ScratchDir dir("net_udp_bitrate");
  cut_sample(dir, 1400);
  const std::uint16_t port = free_port();
  const std::string recv = "\"" + kBin + "\" bitrate " + udp(port) + " --udp-timeout 1.5 --json > rx.json";
  const std::string send = "\"" + kBin + "\" relay cut.ts --realtime -o " + udp(port);
  ASSERT_EQ(sh(dir, recv + " & sleep 0.3; " + send + "; wait $!"), 0);
  const CliResult f = run_signts(dir, "bitrate cut.ts --json");
  ASSERT_EQ(f.exit_code, 0);
  Json jf = Json::parse(f.out), ju = Json::parse(slurp(dir.file("rx.json")));
  EXPECT_EQ(ju["udp_input"]["packets"], 1400);
  // The UDP run's warnings say how the input ended, as its stderr does.
  ASSERT_EQ(ju["warnings"].size(), 1u) << ju["warnings"];
  EXPECT_NE(ju["warnings"][0].get<std::string>().find("the TS source stopped"), std::string::npos);
  EXPECT_TRUE(jf["warnings"].empty());
  for (Json* j : {&jf, &ju}) {
    j->erase("input");
    j->erase("udp_input");
    j->erase("warnings");
  }
  EXPECT_EQ(jf, ju);
}

// Loss: every 10th datagram dropped by a sender in the test. The input counts
// the continuity errors, keeps going and ends on its timeout with exit 0.
TEST(NetUdp, InputToleratesLossAndCountsContinuityErrors) {
  ScratchDir dir("net_udp_loss");
  const std::string ts = slurp(cut_sample(dir, 1400));
  UdpCapture cap(dir);
  const int fd = cap.fd;
  const sockaddr_in to = cap.to;
  std::size_t sent = 0, dropped = 0;
  for (std::size_t o = 0, n = 0; o < ts.size(); o += 1316, ++n) {
    if (n % 10 == 5) {
      ++dropped;
      continue;
    }
    const std::size_t len = std::min<std::size_t>(1316, ts.size() - o);
    ::sendto(fd, ts.data() + o, len, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    ++sent;
    // 500 datagrams/s: a slow receiver (a sanitizer build on a loaded machine)
    // must not lose more to its socket buffer than the test drops on purpose.
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  cap.finish();
  const Json j = Json::parse(slurp(dir.file("rx.json")));
  EXPECT_EQ(j["udp_input"]["datagrams"], sent);
  // The same count as bitrate's per-PID checker finds in what arrived; at
  // least the 9 drops that cut video packets (PID 0x100) out of the middle.
  const std::size_t cc = j["udp_input"]["cc_errors"].get<std::size_t>();
  EXPECT_GE(cc, 9u);
  const CliResult b = run_signts(dir, "bitrate got.ts --json");
  std::size_t per_pid = 0;
  const Json report = Json::parse(b.out);
  for (const auto& p : report["pids"]) per_pid += p["cc_errors"].get<std::size_t>();
  EXPECT_EQ(cc, per_pid) << b.err;
  EXPECT_EQ(slurp(dir.file("got.ts")).size(), ts.size() - dropped * 1316);
  EXPECT_NE(slurp(dir.file("rx.err")).find("continuity errors"), std::string::npos);
  EXPECT_NE(slurp(dir.file("rx.err")).find("the TS source stopped"), std::string::npos);
}

// A first datagram that is not whole packets (1344 bytes of 192-byte records)
// made the reader take 192-byte packets and lose the stream: it is dropped.
// Later datagrams that are not whole packets are read as bytes: FFmpeg's
// udp:// output sends 1472-byte datagrams between whole flushes, socat and nc
// cut anywhere; only their first datagram is lost, and the reader resyncs.
// Continuity across a datagram that is not whole packets is not judged (a
// clean FFmpeg stream showed 8 continuity errors in 169 packets).
TEST(NetUdp, AStrayFirstDatagramIsDroppedAndAByteStreamGetsThrough) {
  ScratchDir dir("net_udp_stray");
  const std::string ts = slurp(cut_sample(dir, 1400));
  struct Case {
    std::vector<std::size_t> sizes;  // datagram sizes, in turn
    bool stray_first;
    std::size_t lost;  // bytes at the start that do not arrive
  };
  for (const Case& c :
       {Case{{1316}, true, 0}, Case{{1472, 1472, 564}, false, 1504}, Case{{1000}, false, 1128}}) {
    UdpCapture cap(dir);
    const auto send = [&](const char* p, std::size_t n) {
      ::sendto(cap.fd, p, n, 0, reinterpret_cast<const sockaddr*>(&cap.to), sizeof cap.to);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    };
    std::string m192;
    for (int k = 0; k < 7; ++k)
      m192 += std::string(4, '\0') + ts.substr(static_cast<std::size_t>(k) * 188, 188);
    if (c.stray_first) send(m192.data(), m192.size());
    for (std::size_t o = 0, n = 0; o < ts.size(); ++n) {
      const std::size_t len = std::min(c.sizes[n % c.sizes.size()], ts.size() - o);
      send(ts.data() + o, len);
      o += len;
    }
    cap.finish();
    const Json j = Json::parse(slurp(dir.file("rx.json")));
    EXPECT_EQ(j["udp_input"]["odd_dropped"], 1u) << c.sizes[0];
    // No continuity error for jumps across the datagrams it cannot check.
    EXPECT_EQ(j["udp_input"]["cc_errors"], 0u) << c.sizes[0];
    EXPECT_EQ(j["packet_size"], 188u);
    EXPECT_EQ(slurp(dir.file("got.ts")), ts.substr(c.lost))
        << c.sizes[0] << ": " << slurp(dir.file("rx.err"));
  }
}

TEST(NetUdp, SilentInputEndsWithAClearMessage) {
  ScratchDir dir("net_udp_silent");
  const auto t0 = std::chrono::steady_clock::now();
  const CliResult r = run_signts(dir, "bitrate " + udp(free_port()) + " --udp-timeout 0.5");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("no datagram arrived on udp://127.0.0.1:"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  EXPECT_LT(s, 10.0);
}

// source=: datagrams from another sender are dropped (and counted).
TEST(NetUdp, SourceFilterDropsOtherSenders) {
  ScratchDir dir("net_udp_source");
  cut_sample(dir, 300);
  const std::uint16_t port = free_port();
  const std::string recv = "\"" + kBin + "\" relay \"udp://@:" + std::to_string(port) +
                           "?source=127.0.0.2\" -o got.ts --udp-timeout 1 2> rx.err; echo $? > rc";
  ASSERT_EQ(
      sh(dir, "{ " + recv + "; } & sleep 0.3; \"" + kBin + "\" relay cut.ts -o " + udp(port) + "; wait"), 0);
  EXPECT_EQ(slurp(dir.file("rc")), "3\n");
  EXPECT_NE(slurp(dir.file("rx.err")).find("no datagram arrived"), std::string::npos);
  EXPECT_NE(slurp(dir.file("rx.err")).find("43 datagrams from other senders dropped"), std::string::npos)
      << slurp(dir.file("rx.err"));
}

// A multicast group on the loopback interface (localaddr=127.0.0.1): the join
// (IP_ADD_MEMBERSHIP), and a source-specific join (source=) that takes the
// sender 127.0.0.1 and not 127.0.0.2. Skipped where the system has no
// multicast on loopback.
TEST(NetUdp, MulticastJoinAndSourceSpecificJoinOnLoopback) {
  ScratchDir dir("net_udp_multicast");
  cut_sample(dir, 700);
  const std::uint16_t port = free_port();
  const std::string group = "udp://239.255.77.1:" + std::to_string(port) + "?localaddr=127.0.0.1";
  const std::string listen = "\"udp://@239.255.77.1:" + std::to_string(port) + "?localaddr=127.0.0.1";
  const std::string send =
      "sleep 0.3; \"" + kBin + "\" relay cut.ts -o \"" + group + "\" --ttl 0 --realtime; wait";
  const auto receive = [&](const std::string& extra, const std::string& out) {
    return "{ \"" + kBin + "\" relay " + listen + extra + "\" -o " + out + " --udp-timeout 1 2> " + out +
           ".err; echo $? > " + out + ".rc; } & ";
  };
  ASSERT_EQ(sh(dir, receive("", "any.ts") + send), 0);
  if (slurp(dir.file("any.ts.err")).find("IP_ADD_MEMBERSHIP") != std::string::npos)
    GTEST_SKIP() << "no multicast on loopback here: " << slurp(dir.file("any.ts.err"));
  EXPECT_EQ(slurp(dir.file("any.ts.rc")), "0\n") << slurp(dir.file("any.ts.err"));
  EXPECT_TRUE(slurp(dir.file("any.ts")) == slurp(dir.file("cut.ts")));
  ASSERT_EQ(sh(dir, receive("&source=127.0.0.1", "ssm.ts") + receive("&source=127.0.0.2", "other.ts") + send),
            0);
  EXPECT_EQ(slurp(dir.file("ssm.ts.rc")), "0\n") << slurp(dir.file("ssm.ts.err"));
  EXPECT_TRUE(slurp(dir.file("ssm.ts")) == slurp(dir.file("cut.ts")));
  EXPECT_EQ(slurp(dir.file("other.ts.rc")), "3\n");
  EXPECT_NE(slurp(dir.file("other.ts.err")).find("no datagram arrived"), std::string::npos);
}

// SIGINT ends a live input cleanly: exit 0, the output committed.
TEST(NetUdp, SigintEndsALiveInputCleanly) {
  ScratchDir dir("net_udp_sigint");
  cut_sample(dir, 2000);
  const std::uint16_t port = free_port();
  const std::string line =
      "\"" + kBin + "\" relay " + udp(port) + " -o got.ts --udp-timeout 0 & rx=$!; sleep 0.3; \"" + kBin +
      "\" relay cut.ts -o " + udp(port) + " --realtime --duration 0.8; kill -INT $rx; wait $rx";
  ASSERT_EQ(sh(dir, line), 0);
  const std::string got = slurp(dir.file("got.ts"));
  EXPECT_GT(got.size(), 20u * 1316);
  EXPECT_EQ(got.size() % 188, 0u);
  EXPECT_TRUE(got == slurp(dir.file("cut.ts")).substr(0, got.size()));
}

// SIGINT during a --realtime playout: the output is what was muxed so far
// (exit 0), and the report says the run was stopped. It said "the input ends
// in a cut packet" (the stop's last read) and "the input ends before the last
// frames", with realtime.stopped false.
TEST(NetRealtime, SigintStopsAPlayoutAndSaysSo) {
  ScratchDir dir("net_rt_sigint");
  motion(dir, 4);
  const std::string line = "\"" + kBin + "\" mux \"" + sample_path("broadcast_cbr.ts") +
                           "\" --motion clip.sgn -o rt.ts --realtime --json > rt.json 2> rt.err & m=$!; "
                           "sleep 1.5; kill -INT $m; wait $m";
  ASSERT_EQ(sh(dir, line), 0) << slurp(dir.file("rt.err"));
  const Json j = Json::parse(slurp(dir.file("rt.json")));
  EXPECT_TRUE(j["stopped"].get<bool>());
  EXPECT_TRUE(j["realtime"]["stopped"].get<bool>());
  EXPECT_EQ(j["errors"]["trailing_bytes"], 0);
  const std::string err = slurp(dir.file("rt.err"));
  EXPECT_EQ(err.find("cut packet"), std::string::npos) << err;
  EXPECT_NE(err.find("the run was stopped before the last"), std::string::npos) << err;
  EXPECT_NE(err.find("stopped (a signal, or --duration) after"), std::string::npos) << err;
  EXPECT_GT(slurp(dir.file("rt.ts")).size(), 100u * 188);
}

TEST(NetUdp, BadUrlsAreUsageErrors) {
  ScratchDir dir("net_udp_bad");
  // timeout=3000000: FFmpeg's 3 s (microseconds) was 35 days here.
  for (const char* u : {"udp://127.0.0.1", "udp://127.0.0.1:0", "udp://300.1.1.1:1234", "udp://:1234?ttl=999",
                        "udp://:1234?pkt_size=1000", "udp://@:1234?timeout=3000000"}) {
    const CliResult r = run_signts(dir, std::string("bitrate '") + u + "'");
    EXPECT_EQ(r.exit_code, 2) << u << ": " << r.err;
    EXPECT_NE(r.err.find(u), std::string::npos) << r.err;
  }
  EXPECT_EQ(run_signts(dir, "relay '" + sample_path("broadcast_cbr.ts") + "' -o udp://:1234").exit_code, 2);
  EXPECT_EQ(run_signts(dir, "relay '" + sample_path("broadcast_cbr.ts") + "' -o x.ts --ttl 3").exit_code, 2);
  const CliResult t = run_signts(dir, "bitrate 'udp://@:1234?timeout=3000000'");
  EXPECT_NE(t.err.find("seconds here (FFmpeg's udp timeout is in microseconds)"), std::string::npos) << t.err;
  // A --budget under the descriptor's unit (50 bytes/s) announced 0 kbit/s.
  motion(dir, 1);
  const CliResult b =
      run_signts(dir, "mux '" + sample_path("broadcast_cbr.ts") + "' --motion clip.sgn -o b.ts --budget 10");
  EXPECT_EQ(b.exit_code, 2) << b.err;
  EXPECT_NE(b.err.find("under 400 bit/s"), std::string::npos) << b.err;
}

// --realtime: a stream never leaves before its PCR says (the lower bound is
// exact; the upper bound is loose, for a loaded machine). Figures in docs/benchmarks.md.
TEST(NetRealtime, PlayoutTakesTheStreamDuration) {
  ScratchDir dir("net_realtime");
  cut_sample(dir, 1600);  // PCR span about 2.0 s
  const auto t0 = std::chrono::steady_clock::now();
  const CliResult r = run_signts(dir, "relay cut.ts --realtime -o paced.ts --json");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  const double paced = j["realtime"]["paced_s"].get<double>();
  EXPECT_GT(paced, 1.8);
  EXPECT_GE(s, paced);
  EXPECT_LT(s, paced * 3 + 1);
  EXPECT_EQ(slurp(dir.file("paced.ts")), slurp(dir.file("cut.ts")));
}

// --realtime --duration S ends the playout after S s: the reader runs a block
// ahead (the whole 5 s sample is one block), and all of it was played out
// (--duration 1 took 1.6 s, and mux 3.8 s). The output is the stream's head.
TEST(NetRealtime, DurationEndsThePlayoutOnTime) {
  ScratchDir dir("net_realtime_duration");
  { std::ofstream(dir.file("in.ts"), std::ios::binary) << slurp(sample_path("broadcast_cbr.ts")); }
  ASSERT_EQ(run_signts(dir, "generate -s 8 -o motion.baf").exit_code, 0);
  for (const char* c : {"relay in.ts --realtime --duration 0.5 -o head.ts --json",
                        "mux in.ts --motion motion.baf --realtime --duration 0.5 -o head.ts --json"}) {
    const std::string cmd = c;
    const auto t0 = std::chrono::steady_clock::now();
    const CliResult r = run_signts(dir, cmd);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Json j = Json::parse(r.out);
    EXPECT_TRUE(j["realtime"]["stopped"].get<bool>()) << cmd;
    EXPECT_LT(j["realtime"]["paced_s"].get<double>(), 1.0) << cmd;
    EXPECT_LT(s, 3.0) << cmd;
    const std::string head = slurp(dir.file("head.ts")), in = slurp(dir.file("in.ts"));
    EXPECT_GT(head.size(), 0u);
    EXPECT_LT(head.size(), in.size() / 3) << cmd;
    if (cmd.rfind("relay", 0) == 0) {
      EXPECT_EQ(head, in.substr(0, head.size()));
    }
  }
}

// ------------------------------------------------------------------ the chain

// Access unit payloads of a .sgn file, in order.
std::vector<std::vector<std::uint8_t>> access_units(const std::string& path) {
  const std::string s = slurp(path);
  const std::vector<std::uint8_t> bytes(s.begin(), s.end());
  std::vector<std::vector<std::uint8_t>> out;
  auto units = signts::codec::split_units(bytes);
  EXPECT_TRUE(units) << path << ": " << (units ? "" : units.error().message());
  if (!units) return out;
  for (const auto& u : *units)
    if (u.type == signts::codec::UnitType::AccessUnit) out.emplace_back(u.payload.begin(), u.payload.end());
  return out;
}

// The chain on loopback: `demux udp://` <- `mux udp:// --motion udp://` <-
// `relay --realtime` of the bundled sample, and `send clip.baf` into the
// mux's motion port after `send_after_s`; each process's JSON and stderr in
// the folder (demux.json/err, mux.json/err).
namespace {
struct ChainSpec {
  const char* codec = "v1";
  double mux_timeout_s = 3;
  double send_after_s = 1.2;
  double send_s = 2.6;
  std::string input;      // the TS played out (default: the bundled sample)
  std::string mux_extra;  // more options of the live mux
};
std::string chain_line(const ChainSpec& c) {
  const std::string in = c.input.empty() ? sample_path("broadcast_cbr.ts") : c.input;
  const std::uint16_t ts_in = free_port(), motion = free_port(), ts_out = free_port();
  const std::string b = "\"" + kBin + "\"";
  auto num = [](double v) {
    char t[32];
    std::snprintf(t, sizeof t, "%g", v);
    return std::string(t);
  };
  return b + " demux " + udp(ts_out) +
         " --udp-timeout 3 --es got.sgn -o got.baf --json > demux.json 2> demux.err & d=$!; " + b + " mux " +
         udp(ts_in) + " --motion " + udp(motion) + " -o " + udp(ts_out) + " --udp-timeout " +
         num(c.mux_timeout_s) + " " + c.mux_extra + " --json > mux.json 2> mux.err & m=$!; sleep 0.3; " + b +
         " relay \"" + in + "\" --realtime -o " + udp(ts_in) + " & r=$!; sleep " + num(c.send_after_s) +
         "; " + b + " send clip.baf --to 127.0.0.1:" + std::to_string(motion) + " --codec " + c.codec +
         " --duration " + num(c.send_s) + " -q; wait $r; wait $m || exit 10; wait $d || exit 11";
}
}  // namespace

// Issue 13's "done when", on loopback: the bundled 5 s TS played out in real
// time into UDP; `signts mux udp:// --motion udp:// -o udp://` with the motion
// from `signts send` (the live transmitter); `signts demux udp://` on the far
// side. Every frame of the clip that was sent comes out, unchanged and in
// order (v1: one access unit per frame, the transmitter sends a clip's own
// frames unchanged between its rest-pose frames).
TEST(NetChain, RealtimeFileToLiveMuxToDemuxGivesTheMotionSent) {
  ScratchDir dir("net_chain");
  ASSERT_EQ(run_signts(dir, "generate -o clip.baf --seconds 1.6").exit_code, 0);
  ASSERT_EQ(run_signts(dir, "encode clip.baf -o ref.sgn --codec v1").exit_code, 0);
  ASSERT_EQ(sh(dir, chain_line({.codec = "v1", .mux_timeout_s = 3, .send_after_s = 1.2, .send_s = 2.6})), 0)
      << slurp(dir.file("mux.err")) << slurp(dir.file("demux.err"));
  const Json mux = Json::parse(slurp(dir.file("mux.json")));
  EXPECT_EQ(mux["live"], true);
  EXPECT_EQ(mux["ended_by"], "input_end");
  EXPECT_EQ(mux["receiver"]["datagrams_lost"], 0);
  EXPECT_EQ(mux["udp_input"]["cc_errors"], 0);
  EXPECT_NE(slurp(dir.file("mux.err")).find("the TS source stopped"), std::string::npos);
  const Json demux = Json::parse(slurp(dir.file("demux.json")));
  EXPECT_EQ(demux["udp_input"]["cc_errors"], 0);
  EXPECT_EQ(demux["pid"], mux["pid"]);

  const auto sent = access_units(dir.file("ref.sgn"));
  const auto got = access_units(dir.file("got.sgn"));
  ASSERT_EQ(sent.size(), 40u);
  ASSERT_GE(got.size(), sent.size());
  // The clip's 40 frames appear as one contiguous run among the rest-pose frames.
  std::size_t at = 0;
  while (at < got.size() && got[at] != sent[0]) ++at;
  ASSERT_LT(at, got.size()) << "the clip's first frame never came out";
  ASSERT_LE(at + sent.size(), got.size()) << "the clip was cut off at the end of the TS";
  for (std::size_t k = 0; k < sent.size(); ++k) EXPECT_EQ(got[at + k], sent[k]) << "clip frame " << k;
  // Decoded: as many BAF frames as access units, none damaged.
  EXPECT_EQ(demux["frames"].get<std::size_t>(), got.size());
}

// Re-signing live (docs/tools/mux.md, --replace-motion): a signed recording
// played out, its motion stream taken out by the live mux and the live signer
// carried on its PID; the far side finds one motion stream, no continuity
// error, and the clip sent.
TEST(NetChain, LiveMuxReplacesTheMotionOfASignedStream) {
  ScratchDir dir("net_chain_resign");
  ASSERT_EQ(run_signts(dir, "generate -o old.baf --seconds 5 --seed 7").exit_code, 0);
  ASSERT_EQ(run_signts(dir, "mux '" + sample_path("broadcast_cbr.ts") + "' --motion old.baf -o signed.ts -q")
                .exit_code,
            0);
  ASSERT_EQ(run_signts(dir, "generate -o clip.baf --seconds 1.6").exit_code, 0);
  ASSERT_EQ(run_signts(dir, "encode clip.baf -o ref.sgn --codec v1").exit_code, 0);
  ChainSpec c{.codec = "v1", .mux_timeout_s = 3, .send_after_s = 1.2, .send_s = 2.6};
  c.input = dir.file("signed.ts");
  c.mux_extra = "--replace-motion";
  ASSERT_EQ(sh(dir, chain_line(c)), 0) << slurp(dir.file("mux.err")) << slurp(dir.file("demux.err"));
  const Json mux = Json::parse(slurp(dir.file("mux.json")));
  ASSERT_EQ(mux["replaced_pids"].size(), 1u) << mux.dump();
  EXPECT_EQ(mux["replaced_pids"][0], mux["pid"]);
  EXPECT_GT(mux["replaced_packets"].get<int>(), 50);
  EXPECT_NE(slurp(dir.file("mux.err")).find("taken out; the new one goes on its PID"), std::string::npos);
  const Json demux = Json::parse(slurp(dir.file("demux.json")));
  EXPECT_EQ(demux["pid"], mux["pid"]);
  EXPECT_TRUE(demux["other_motion_pids"].empty());
  // No continuity error on the PID where the old stream stopped and ours began.
  EXPECT_EQ(demux["errors"]["cc_errors"], 0) << demux.dump();
  const auto sent = access_units(dir.file("ref.sgn"));
  const auto got = access_units(dir.file("got.sgn"));
  std::size_t at = 0;
  while (at < got.size() && got[at] != sent[0]) ++at;
  ASSERT_LE(at + sent.size(), got.size()) << "the clip sent did not come out whole";
  for (std::size_t k = 0; k < sent.size(); ++k) EXPECT_EQ(got[at + k], sent[k]) << "clip frame " << k;
}

// v4 on the live path (issue 14 item 5), on loopback: the transmitter sends
// v4, the live mux packs consecutive units into one PES (at most 120 ms of
// frames each), and `signts demux udp://` unpacks them: every access unit
// decodes, none damaged, with far fewer PES than units.
TEST(NetChain, LiveMuxPacksV4AndDemuxUnpacksIt) {
  ScratchDir dir("net_chain_v4");
  ASSERT_EQ(run_signts(dir, "generate -o clip.baf --seconds 1.6").exit_code, 0);
  ASSERT_EQ(sh(dir, chain_line({.codec = "v4", .mux_timeout_s = 2, .send_after_s = 0.8, .send_s = 3.4})), 0)
      << slurp(dir.file("mux.err")) << slurp(dir.file("demux.err"));
  const Json mux = Json::parse(slurp(dir.file("mux.json")));
  const Json demux = Json::parse(slurp(dir.file("demux.json")));
  EXPECT_EQ(mux["ended_by"], "input_end");
  EXPECT_EQ(mux["pack_ms"], 120.0);
  EXPECT_GT(mux["passed_before_pmt"].get<int>(), 0);
  EXPECT_EQ(demux["pid"], mux["pid"]);
  EXPECT_EQ(demux["errors"]["damaged_units"], 0);
  EXPECT_EQ(demux["errors"]["pes_dropped"], 0);
  const auto aus = demux["access_units"].get<std::size_t>();
  const auto pes = demux["pes_count"].get<std::size_t>();
  EXPECT_GE(aus, 40u);
  EXPECT_GT(mux["packed_pes"].get<std::size_t>(), 0u);
  EXPECT_LE(pes * 3, aus * 2) << pes << " PES for " << aus << " access units";
  EXPECT_EQ(access_units(dir.file("got.sgn")).size(), aus);
  // Decoded from the first key frame on (at most one second of frames before it).
  EXPECT_GT(demux["frames"].get<std::size_t>(), 0u);
  EXPECT_GE(demux["frames"].get<std::size_t>() + 26, aus);
}

// The live mux ends cleanly on SIGINT: exit 0, the output file committed and
// carrying the motion received so far.
TEST(NetChain, LiveMuxStopsCleanlyOnSigint) {
  ScratchDir dir("net_chain_sigint");
  ASSERT_EQ(run_signts(dir, "generate -o clip.baf --seconds 4").exit_code, 0);
  const std::uint16_t ts_in = free_port(), motion = free_port();
  const std::string b = "\"" + kBin + "\"";
  const std::string line =
      b + " mux " + udp(ts_in) + " --motion " + udp(motion) +
      " -o live.ts --udp-timeout 0 --json > mux.json 2> mux.err & m=$!; sleep 0.3; " + b +
      " send clip.baf --to 127.0.0.1:" + std::to_string(motion) + " --codec v1 --duration 4 -q & s=$!; " + b +
      " relay \"" + sample_path("broadcast_cbr.ts") + "\" --realtime -o " + udp(ts_in) +
      " --duration 2.5; kill -INT $m; wait $m || exit 10; kill -TERM $s; wait $s; exit 0";
  ASSERT_EQ(sh(dir, line), 0) << slurp(dir.file("mux.err"));
  const Json mux = Json::parse(slurp(dir.file("mux.json")));
  EXPECT_EQ(mux["ended_by"], "stop");
  EXPECT_GT(mux["pes_count"].get<int>(), 10);
  const CliResult d = run_signts(dir, "demux live.ts -o back.baf --json");
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_GT(Json::parse(d.out)["frames"].get<int>(), 10);
}

// --duration in live mode is programme time, counted by the engine.
TEST(NetChain, LiveMuxEndsAfterItsDuration) {
  ScratchDir dir("net_chain_duration");
  ASSERT_EQ(run_signts(dir, "generate -o clip.baf --seconds 3").exit_code, 0);
  const std::uint16_t ts_in = free_port(), motion = free_port();
  const std::string b = "\"" + kBin + "\"";
  const std::string line =
      b + " mux " + udp(ts_in) + " --motion " + udp(motion) +
      " -o live.ts --udp-timeout 5 --duration 1.5 --json > mux.json 2> mux.err & m=$!; sleep 0.3; " + b +
      " send clip.baf --to 127.0.0.1:" + std::to_string(motion) + " --codec v1 --duration 3 -q & s=$!; " + b +
      " relay \"" + sample_path("broadcast_cbr.ts") + "\" --realtime -o " + udp(ts_in) +
      "; wait $m || exit 10; wait $s; exit 0";
  ASSERT_EQ(sh(dir, line), 0) << slurp(dir.file("mux.err"));
  const Json mux = Json::parse(slurp(dir.file("mux.json")));
  EXPECT_EQ(mux["ended_by"], "duration");
  // 1.5 s of the 1.2 Mbit/s programme, not the whole 5 s file.
  EXPECT_LT(mux["packets_in"].get<int>(), 3988 * 6 / 10);
  EXPECT_GT(mux["packets_in"].get<int>(), 3988 / 5);
}

// An output the live mux cannot create fails at once (exit 4), as receive's
// do: it was found only once the TS and the motion had begun to arrive.
TEST(NetChain, LiveMuxRefusesAnOutputItCannotCreateAtOnce) {
  ScratchDir dir("net_chain_badout");
  const auto t0 = std::chrono::steady_clock::now();
  const CliResult r = run_signts(dir, "mux " + udp(free_port()) + " --motion " + udp(free_port()) +
                                          " -o no/such/dir/live.ts --udp-timeout 5");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("no/such/dir/live.ts"), std::string::npos) << r.err;
  EXPECT_LT(s, 3.0);
}

}  // namespace
