// SPDX-License-Identifier: MIT
#include "signts/ts/packet_reader.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>
#include <tuple>

#include "ts_test_util.hpp"

using namespace signts::ts;
using signts::ts::test::record_stream;

namespace {
std::vector<std::uint16_t> read_pids(std::span<const std::uint8_t> data, ReaderStats* stats = nullptr,
                                     PacketFormat* fmt = nullptr) {
  MemorySource src(data);
  auto r = PacketReader::open(src);
  EXPECT_TRUE(r) << (r ? "" : r.error().detail);
  std::vector<std::uint16_t> pids;
  if (!r) return pids;
  for (;;) {
    auto p = r->next();
    EXPECT_TRUE(p);
    if (!p || *p == nullptr) break;
    pids.push_back(raw_pid((*p)->packet()));
  }
  if (stats) *stats = r->stats();
  if (fmt) *fmt = r->format();
  return pids;
}
}  // namespace

TEST(PacketReader, DetectsEachKnownRecordSize) {
  struct Case {
    std::size_t prefix, suffix;
    PacketFormat want;
  } cases[] = {{0, 0, kFormat188}, {4, 0, kFormat192}, {0, 16, kFormat204}};
  for (const auto& c : cases) {
    const auto data = record_stream(12, c.prefix, c.suffix);
    PacketFormat fmt;
    const auto pids = read_pids(data, nullptr, &fmt);
    EXPECT_EQ(fmt, c.want) << "record " << c.want.record_size;
    EXPECT_EQ(pids.size(), 12u) << "record " << c.want.record_size;
    if (!pids.empty()) {
      EXPECT_EQ(pids.back(), 0x10B);
    }
  }
}

TEST(PacketReader, ResyncsAfterGarbageAndCountsTheLoss) {
  auto data = record_stream(10, 0, 0);
  data.insert(data.begin() + 188 * 4, {0x00, 0x11, 0x22});  // 3 stray bytes after packet 3
  ReaderStats stats;
  const auto pids = read_pids(data, &stats);
  ASSERT_EQ(pids.size(), 10u);
  EXPECT_EQ(pids[4], 0x104);
  EXPECT_EQ(stats.sync_losses, 1u);
  EXPECT_EQ(stats.bytes_skipped, 3u);
}

// Junk at the end of a capture: one 0x47 in it with less than a packet's
// worth of records behind it passed for a packet (a random PID in the output
// of relay and mux). Packets after a sync loss near the end are still read
// when they fill the input to its end or keep the grid of the packets before.
TEST(PacketReader, JunkAtTheEndIsNotTakenForAPacket) {
  for (const std::size_t behind : {188u + 5u, 2u * 188u + 9u, 3u * 188u + 100u}) {
    auto data = record_stream(10, 0, 0);
    std::vector<std::uint8_t> junk(700, 0x00);
    junk[junk.size() - behind] = 0x47;
    if (behind > 2 * 188) junk[junk.size() - behind + 188] = 0x47;  // two in a row, off the grid
    data.insert(data.end(), junk.begin(), junk.end());
    ReaderStats stats;
    const auto pids = read_pids(data, &stats);
    EXPECT_EQ(pids.size(), 10u) << behind;
    EXPECT_EQ(stats.bytes_skipped, 700u) << behind;
  }
  // 3 stray bytes in the last packets: the two after them fill the input to its end.
  auto data = record_stream(10, 0, 0);
  data.insert(data.begin() + 188 * 8, {0x00, 0x11, 0x22});
  ReaderStats stats;
  const auto pids = read_pids(data, &stats);
  ASSERT_EQ(pids.size(), 10u);
  EXPECT_EQ(pids[9], 0x109);
  EXPECT_EQ(stats.bytes_skipped, 3u);
}

TEST(PacketReader, SkipsLeadingGarbageAndReportsTrailingBytes) {
  auto data = record_stream(8, 0, 0);
  data.insert(data.begin(), 50, 0x00);
  data.resize(data.size() - 100);  // last packet cut short
  ReaderStats stats;
  const auto pids = read_pids(data, &stats);
  EXPECT_EQ(pids.size(), 7u);
  EXPECT_EQ(stats.bytes_skipped, 50u);
  EXPECT_EQ(stats.trailing_bytes, 88u);
}

TEST(PacketReader, RefusesBytesThatAreNotTransportStream) {
  std::vector<std::uint8_t> text(5000, 'a');
  MemorySource src(text);
  auto r = PacketReader::open(src);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, signts::core::ErrorCode::NotTransportStream);
  EXPECT_NE(r.error().message().find("no run of sync bytes"), std::string::npos) << r.error().message();
}

// An empty input, or one shorter than a packet, says so (it read "no run of sync bytes").
TEST(PacketReader, SaysWhenTheInputIsEmptyOrShorterThanAPacket) {
  std::vector<std::uint8_t> none;
  MemorySource empty(none);
  auto r = PacketReader::open(empty);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, signts::core::ErrorCode::NotTransportStream);
  EXPECT_EQ(r.error().message(), "not a transport stream: the input is empty (0 bytes)");
  std::vector<std::uint8_t> cut = record_stream(1, 0, 0);
  cut.resize(100);
  MemorySource short_src(cut);
  r = PacketReader::open(short_src);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message(), "not a transport stream: 100 bytes, less than one 188-byte packet");
}

TEST(PacketReader, ReadsFilesLargerThanItsBuffer) {
  const auto data = record_stream(8000, 0, 0);  // 1.5 MB > 1 MiB buffer
  const auto pids = read_pids(data);
  EXPECT_EQ(pids.size(), 8000u);
}

TEST(PacketReader, Reads204BytePacketsOfRealIsdbCapture) {
  const std::string path = test::shared_ts("tsduck-test-ref__test-171.11.ts");
  if (path.empty()) GTEST_SKIP() << "shared data not present";
  auto src = FileSource::open(path);
  ASSERT_TRUE(src);
  auto r = PacketReader::open(**src);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->format(), kFormat204);
  int n = 0;
  while (true) {
    auto p = r->next();
    ASSERT_TRUE(p);
    if (*p == nullptr) break;
    ++n;
  }
  EXPECT_EQ(n, 329);
  EXPECT_EQ(r->stats().sync_losses, 0u);
}

namespace {
// A live source: one datagram per read, then an error if read again before
// `allowed` reads (it stands for a socket that has nothing more yet).
class DatagramSource final : public ByteSource {
 public:
  DatagramSource(std::vector<std::uint8_t> data, std::size_t size, std::size_t allowed)
      : data_(std::move(data)), size_(size), allowed_(allowed) {}
  signts::core::Result<std::size_t> read(std::span<std::uint8_t> out) override {
    if (reads_ >= allowed_) return signts::core::Error(signts::core::ErrorCode::Io, "no more datagrams yet");
    ++reads_;
    const std::size_t n = std::min({out.size(), size_, data_.size() - pos_});
    std::copy_n(data_.begin() + static_cast<std::ptrdiff_t>(pos_), n, out.begin());
    pos_ += n;
    return n;
  }
  std::size_t reads() const { return reads_; }

 private:
  std::vector<std::uint8_t> data_;
  std::size_t size_, allowed_, pos_ = 0, reads_ = 0;
};
}  // namespace

// TS over UDP: the format comes from the first datagram (7 packets), not from
// 64 KiB of input, and it is the format and first record that 64 KiB give.
TEST(PacketReader, DetectsALiveSourceOnItsFirstDatagram) {
  for (const auto& [prefix, suffix, size] :
       {std::tuple<std::size_t, std::size_t, std::size_t>{0, 0, 1316}, {4, 0, 7 * 192}, {0, 16, 7 * 204}}) {
    DatagramSource one(record_stream(400, prefix, suffix), size, 1);
    auto r = PacketReader::open(one);
    ASSERT_TRUE(r) << r.error().detail;
    EXPECT_EQ(one.reads(), 1u);
    EXPECT_EQ(r->format().record_size, 188 + prefix + suffix);
  }
  // Garbage ahead of the packets in the first datagram: the same first record
  // as detection on the whole head.
  auto data = record_stream(400, 0, 0);
  data.insert(data.begin(), {0x47, 0x00, 0x47, 0x11, 0x22});
  DatagramSource live(data, 1316, 2);
  auto a = PacketReader::open(live);
  ASSERT_TRUE(a) << a.error().detail;
  MemorySource whole(data);
  auto b = PacketReader::open(whole);
  ASSERT_TRUE(b);
  EXPECT_EQ(a->stats().bytes_skipped, 5u);
  EXPECT_EQ(a->stats().bytes_skipped, b->stats().bytes_skipped);
  auto pa = a->next();
  auto pb = b->next();
  ASSERT_TRUE(pa && pb && *pa && *pb);
  EXPECT_EQ((*pa)->byte_offset, (*pb)->byte_offset);
  // Fewer than five packets in a datagram: it reads on until a run stands.
  DatagramSource small(record_stream(400, 0, 0), 2 * 188, 10);
  auto c = PacketReader::open(small);
  ASSERT_TRUE(c) << c.error().detail;
  EXPECT_EQ(small.reads(), 3u);
}

// A live pipe (tsp, ffmpeg -re or a --realtime playout on the other end) is
// read as it comes: the packets written so far are returned while the writer
// keeps the pipe open and silent (fread() would wait for a full buffer, or the
// end). Bounded: the writer closes after 5 s whatever happens.
TEST(PacketReader, ReadsAPipeAsItComes) {
  const std::string fifo =
      (std::filesystem::temp_directory_path() / ("signts_fifo_" + std::to_string(::getpid()))).string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto data = record_stream(20, 0, 0);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    const int fd = ::open(fifo.c_str(), O_WRONLY);
    if (fd < 0) return;
    EXPECT_EQ(::write(fd, data.data(), data.size()), static_cast<ssize_t>(data.size()));
    for (int i = 0; i < 500 && !done; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ::close(fd);
  });
  const auto t0 = std::chrono::steady_clock::now();
  auto src = FileSource::open(fifo);
  ASSERT_TRUE(src);
  auto r = PacketReader::open(**src);
  ASSERT_TRUE(r) << r.error().detail;
  int n = 0;
  while (n < 20) {
    auto p = r->next();
    ASSERT_TRUE(p);
    if (*p == nullptr) break;
    ++n;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  done = true;
  writer.join();
  ::unlink(fifo.c_str());
  EXPECT_EQ(n, 20);
  EXPECT_LT(s, 2.0) << "the packets waited for the writer to close the pipe";
}

// After lost sync, a start is proven by three records in sync wherever the
// reads cut the input: the end of one read (a datagram, a read-ahead block)
// must not prove a false start with the one or two records it holds. Garbage
// with stray sync bytes at record spacing, read whole and in reads of every
// size from 100 to 1000 bytes: the same packets and the same stats. (Found by
// the mux fuzz target reading its input through tiny read-ahead blocks.)
TEST(PacketReader, ResyncGivesTheSamePacketsWhateverTheReadSizes) {
  auto data = record_stream(30, 0, 0);
  std::vector<std::uint8_t> garbage(1500, 0x00);
  for (const std::size_t o : {7u, 400u, 900u})
    garbage[o] = garbage[o + 188] = 0x47;  // two in a row, then a miss
  data.insert(data.begin() + 188 * 10, garbage.begin(), garbage.end());
  data.insert(data.begin() + 188 * 25 + 1500, {0x47, 0x01});
  const auto packets = [](ByteSource& src) {
    std::vector<std::uint64_t> offsets;
    auto r = PacketReader::open(src);
    EXPECT_TRUE(r);
    if (!r) return std::make_pair(offsets, ReaderStats{});
    for (;;) {
      auto p = r->next();
      EXPECT_TRUE(p);
      if (!p || *p == nullptr) break;
      offsets.push_back((*p)->byte_offset);
    }
    return std::make_pair(offsets, r->stats());
  };
  MemorySource whole(data);
  const auto [want, want_stats] = packets(whole);
  EXPECT_EQ(want.size(), 30u);
  EXPECT_EQ(want_stats.sync_losses, 2u);
  for (std::size_t size = 100; size <= 1000; size += 37) {
    DatagramSource cut(data, size, SIZE_MAX);
    const auto [got, stats] = packets(cut);
    EXPECT_EQ(got, want) << "reads of " << size << " bytes";
    EXPECT_EQ(stats.bytes_skipped, want_stats.bytes_skipped) << "reads of " << size << " bytes";
    EXPECT_EQ(stats.sync_losses, want_stats.sync_losses) << "reads of " << size << " bytes";
  }
}
