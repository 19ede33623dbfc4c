// SPDX-License-Identifier: MIT
// FileSource::read_ahead (decision 0015): a thread reads the file into a ring
// of blocks that PacketReader parses in place. Every run here reads the same
// file twice, with the plain FileSource and reading ahead (the default ring,
// and tiny blocks so that records, resyncs and format detection straddle many
// block boundaries), and compares everything the reader returns: packets,
// their index and byte offset, whole records, blocks, stats, errors.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <deque>
#include <filesystem>
#include <fstream>

#include "cli_run.hpp"
#include "signts/ts/packet_reader.hpp"
#include "ts_test_util.hpp"

using namespace signts::ts;
using signts::test::ScratchDir;
using signts::ts::test::record_stream;

namespace {

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// What a reader gave: one line per packet, the stats, the error.
struct Trace {
  std::vector<std::string> items;
  std::string format, stats, error;
  bool operator==(const Trace&) const = default;
};

std::string hex_of(std::span<const std::uint8_t> b) {
  // A digest of the bytes (FNV-1a) and the first ones: records are compared, not printed.
  std::uint64_t h = 1469598103934665603ull;
  for (const std::uint8_t c : b) h = (h ^ c) * 1099511628211ull;
  return std::to_string(b.size()) + ":" + std::to_string(h);
}

enum class Mode { Packets, Blocks };

// Pinned lending: the blocks a reader handed out, held as the mux engine
// holds its window, each rewritten in place (the last byte of every record
// flipped) and checked when it is given back: the thread must not have
// written into it meanwhile, nor the rewrite have reached later blocks (the
// records of those are compared with the plain reader's).
struct Held {
  std::span<std::uint8_t> bytes;
  std::string digest;       // after the rewrite
  std::uint64_t start = 0;  // input offset of the first record (prefix included)
};

void rewrite(std::span<std::uint8_t> b, std::size_t rs) {
  for (std::size_t i = rs - 1; i < b.size(); i += rs) b[i] ^= 0xFF;
}

void give_back(PacketReader& r, std::deque<Held>& held, std::size_t keep) {
  while (held.size() > keep) {
    EXPECT_EQ(hex_of(held.front().bytes), held.front().digest) << "a pinned block changed while held";
    held.pop_front();
  }
  r.release(held.empty() ? UINT64_MAX : held.front().start);
}

Trace trace(ByteSource& src, Mode mode, std::size_t max_packets = SIZE_MAX) {
  Trace t;
  auto r = PacketReader::open(src);
  if (!r) {
    t.error =
        std::to_string(static_cast<int>(r.error().code)) + " " + r.error().detail + " " + r.error().file;
    return t;
  }
  t.format = std::to_string(r->format().record_size);
  std::size_t n = 0, k = 0;
  std::deque<Held> held;
  while (n < max_packets) {
    if (mode == Mode::Packets) {
      auto p = r->next();
      if (!p) {
        t.error = p.error().detail + " " + p.error().file;
        break;
      }
      if (*p == nullptr) break;
      t.items.push_back(std::to_string((*p)->index) + "@" + std::to_string((*p)->byte_offset) + " " +
                        hex_of((*p)->record) + " " + std::to_string((*p)->data - (*p)->record.data()));
      if (r->pinned()) r->release((*p)->byte_offset - r->format().prefix);
      ++n;
    } else {
      // Pinned: about 2000 records held; all given back when the source asks.
      if (r->pinned()) give_back(*r, held, r->must_release() ? 0 : 1 + 2000 / (1 + (k * 37) % 700));
      auto b = r->next_block(1 + (k++ * 37) % 700);  // block sizes that fall anywhere in the ring's blocks
      if (!b) {
        t.error = b.error().detail + " " + b.error().file;
        break;
      }
      if (b->count == 0) break;
      EXPECT_EQ(b->pinned, r->pinned());
      // Where blocks end depends on the buffer: the records in them must not.
      const std::size_t rs = r->format().record_size;
      EXPECT_EQ(b->bytes.size(), b->count * rs);
      for (std::size_t i = 0; i < b->count; ++i)
        t.items.push_back(std::to_string(b->first_index + i) + "@" +
                          std::to_string(b->first_byte_offset + i * rs) + " " +
                          hex_of(b->bytes.subspan(i * rs, rs)) + " " + std::to_string(r->format().prefix));
      if (b->pinned) {
        std::span<std::uint8_t> mine(const_cast<std::uint8_t*>(b->bytes.data()), b->bytes.size());
        rewrite(mine, rs);
        held.push_back({mine, hex_of(mine), b->first_byte_offset - r->format().prefix});
      }
      n += b->count;
    }
  }
  if (r->pinned()) give_back(*r, held, 0);
  const ReaderStats& s = r->stats();
  t.stats = std::to_string(s.sync_losses) + "/" + std::to_string(s.bytes_skipped) + "/" +
            std::to_string(s.trailing_bytes);
  return t;
}

Trace plain(const std::string& path, Mode mode, std::size_t max_packets = SIZE_MAX) {
  auto src = FileSource::open(path);
  EXPECT_TRUE(src);
  if (!src) return {};
  return trace(**src, mode, max_packets);
}

Trace ahead(const std::string& path, Mode mode, const ReadAheadOptions& o,
            std::size_t max_packets = SIZE_MAX) {
  auto src = FileSource::open(path);
  EXPECT_TRUE(src);
  if (!src) return {};
  EXPECT_EQ((*src)->read_ahead(o), "");
  EXPECT_TRUE((*src)->reading_ahead());
  return trace(**src, mode, max_packets);
}

const ReadAheadOptions kRings[] = {
    ReadAheadOptions{},  // 960 KiB x 4, as the tools use it
    ReadAheadOptions{4096, 3},
    ReadAheadOptions{1000, 3},  // not a multiple of any record size
    ReadAheadOptions{188 * 3 + 5, 5},
    // Pinned (decision 0016): as mux uses it, and so small that the held
    // records fill the ring and the reader must give everything back.
    ReadAheadOptions{(std::size_t{1} << 20) - (std::size_t{64} << 10), 4, 20},
    ReadAheadOptions{4096, 3, 12},
    ReadAheadOptions{1000, 4, 6},
};

void expect_same_as_plain(const std::string& path) {
  const Trace want = plain(path, Mode::Packets);
  EXPECT_TRUE(plain(path, Mode::Blocks) == want) << path;
  for (const Mode mode : {Mode::Packets, Mode::Blocks}) {
    for (const ReadAheadOptions& o : kRings) {
      const Trace got = ahead(path, mode, o);
      EXPECT_EQ(got.format, want.format)
          << path << " block " << o.block_bytes << " pinned " << o.pinned_slots;
      EXPECT_EQ(got.stats, want.stats) << path << " block " << o.block_bytes;
      EXPECT_EQ(got.error, want.error) << path << " block " << o.block_bytes;
      EXPECT_EQ(got.items.size(), want.items.size()) << path << " block " << o.block_bytes;
      EXPECT_TRUE(got == want) << path << " block " << o.block_bytes << " pinned " << o.pinned_slots
                               << " mode " << static_cast<int>(mode);
    }
  }
}

}  // namespace

TEST(ReadAhead, SamePacketsAsThePlainReaderOnTheBundledSample) {
  expect_same_as_plain(signts::test::sample_path("broadcast_cbr.ts"));
}

TEST(ReadAhead, SamePacketsAsThePlainReaderOnRealCaptures) {
  const auto files = test::shared_ts_files();
  if (files.empty()) GTEST_SKIP() << "shared data not present";
  for (const std::string& f : files) expect_same_as_plain(f);
}

TEST(ReadAhead, SameRecordsAndResyncsAcrossBlockBoundaries) {
  ScratchDir dir("read_ahead_sync");
  int n = 0;
  for (const auto& [prefix, suffix] : {std::pair<std::size_t, std::size_t>{0, 0}, {4, 0}, {0, 16}}) {
    auto data = record_stream(3000, prefix, suffix);
    // Garbage where blocks of 1000, 4096 and 569 bytes end, a lost byte, leading and trailing bytes.
    for (const std::size_t at :
         {std::size_t{4090}, std::size_t{8190}, std::size_t{100000}, std::size_t{2000}})
      data.insert(data.begin() + static_cast<std::ptrdiff_t>(at), {0x47, 0x00, 0x13});
    data.erase(data.begin() + 300000);
    data.insert(data.begin(), 77, 0x47);
    data.erase(data.end() - 99, data.end());
    const std::string path = dir.file("s" + std::to_string(n++) + ".ts");
    write_bytes(path, data);
    expect_same_as_plain(path);
    const Trace t = plain(path, Mode::Packets);
    EXPECT_GE(t.stats.size(), 5u);
    EXPECT_NE(t.stats.substr(0, 2), "0/") << "the garbage must make the reader resync";
  }
}

TEST(ReadAhead, ShortFiles) {
  ScratchDir dir("read_ahead_short");
  const std::vector<std::vector<std::uint8_t>> cases = {
      {},                                    // empty: not a transport stream
      std::vector<std::uint8_t>(100, 0x47),  // less than a packet
      record_stream(1, 0, 0),                // one packet
      record_stream(2, 0, 0),                // two
      record_stream(7, 4, 0),                // 192-byte records, a few
      record_stream(400, 0, 0),              // 75 KB: more than format detection reads
      record_stream(5000, 0, 0),             // 940 KB: less than one default block
      record_stream(5300, 0, 0),             // 996 400 bytes: just over one default block
      record_stream(5, 0, 0)};               // the 5 packets detection wants
  int n = 0;
  for (auto data : cases) {
    const std::string path = dir.file("c" + std::to_string(n++) + ".ts");
    write_bytes(path, data);
    expect_same_as_plain(path);
  }
  // A file of exactly one block, and of exactly two.
  for (const std::size_t blocks : {1u, 2u}) {
    ReadAheadOptions o{188 * 50, 3};
    const std::string path = dir.file("exact" + std::to_string(blocks) + ".ts");
    write_bytes(path, record_stream(static_cast<int>(50 * blocks), 0, 0));
    const Trace want = plain(path, Mode::Packets);
    EXPECT_TRUE(ahead(path, Mode::Packets, o) == want);
    EXPECT_EQ(want.items.size(), 50 * blocks);
  }
}

TEST(ReadAhead, StoppingEarlyEndsTheThread) {
  ScratchDir dir("read_ahead_stop");
  const std::string path = dir.file("in.ts");
  write_bytes(path, record_stream(20000, 0, 0));  // 3.8 MB: the thread fills the ring and waits
  for (const ReadAheadOptions& o : kRings) {
    const Trace want = plain(path, Mode::Packets, 10);
    EXPECT_TRUE(ahead(path, Mode::Packets, o, 10) == want);  // the source goes, with blocks still unread
    auto src = FileSource::open(path);
    ASSERT_TRUE(src);
    EXPECT_EQ((*src)->read_ahead(o), "");
    usleep(2000);  // let it fill the ring; destroyed without a byte read
  }
}

TEST(ReadAhead, ReadErrorIsReportedAsWithoutIt) {
  ScratchDir dir("read_ahead_error");  // a directory: fopen succeeds, read() fails with EISDIR
  auto src = FileSource::open(dir.path().string());
  if (!src) GTEST_SKIP() << "this system does not open a directory for reading";
  EXPECT_EQ((*src)->read_ahead(), "");
  const Trace got = trace(**src, Mode::Packets);
  const Trace want = plain(dir.path().string(), Mode::Packets);
  EXPECT_FALSE(want.error.empty());
  EXPECT_NE(want.error.find("read failed"), std::string::npos) << want.error;
  EXPECT_EQ(got.error, want.error);
}

TEST(ReadAhead, RefusedForAPipeAndAfterTheFirstRead) {
  ScratchDir dir("read_ahead_refused");
  const std::string fifo = dir.file("p");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int keep =
      ::open(fifo.c_str(), O_RDWR | O_NONBLOCK);  // a writer, so that opening to read does not block
  ASSERT_GE(keep, 0);
  auto pipe = FileSource::open(fifo);
  ASSERT_TRUE(pipe);
  EXPECT_NE((*pipe)->read_ahead(), "");
  EXPECT_FALSE((*pipe)->reading_ahead());
  EXPECT_EQ((*pipe)->lend_headroom(), 0u);
  ::close(keep);

  const std::string path = dir.file("in.ts");
  write_bytes(path, record_stream(10, 0, 0));
  auto file = FileSource::open(path);
  ASSERT_TRUE(file);
  std::uint8_t b[10];
  ASSERT_TRUE((*file)->read(b));
  EXPECT_EQ((*file)->read_ahead(), "the input was read already");
}

TEST(ReadAhead, ReadCopiesOutTheSameBytes) {
  ScratchDir dir("read_ahead_read");
  const std::string path = dir.file("in.ts");
  auto data = record_stream(3000, 0, 0);
  data.push_back(0x12);
  write_bytes(path, data);
  auto src = FileSource::open(path);
  ASSERT_TRUE(src);
  ASSERT_EQ((*src)->read_ahead(ReadAheadOptions{5000, 3}), "");
  std::vector<std::uint8_t> got;
  std::vector<std::uint8_t> chunk(777);
  for (;;) {
    auto n = (*src)->read(chunk);
    ASSERT_TRUE(n);
    if (*n == 0) break;
    got.insert(got.end(), chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(*n));
  }
  EXPECT_TRUE(got == data);
}

TEST(ReadAhead, PinnedBlocksAskToBeGivenBackBeforeTheRingRunsOut) {
  ScratchDir dir("read_ahead_pinned");
  const std::string path = dir.file("in.ts");
  write_bytes(path, record_stream(3000, 0, 0));  // 564 000 bytes: 139 blocks of 4096
  for (const bool heed : {true, false}) {
    auto src = FileSource::open(path);
    ASSERT_TRUE(src);
    ASSERT_EQ((*src)->read_ahead(ReadAheadOptions{4096, 3, 8}), "");
    EXPECT_TRUE((*src)->pins());
    auto r = PacketReader::open(**src);
    ASSERT_TRUE(r);
    ASSERT_TRUE(r->pinned());
    std::size_t records = 0, asked = 0;
    std::string error;
    for (;;) {
      if (r->must_release()) {
        ++asked;
        if (heed) r->release(UINT64_MAX);  // everything handed out is done with
      }
      auto b = r->next_block(50);
      if (!b) {
        error = b.error().detail;
        break;
      }
      if (b->count == 0) break;
      records += b->count;
    }
    if (heed) {  // the whole file, in rings of 8 blocks
      EXPECT_EQ(error, "");
      EXPECT_EQ(records, 3000u);
      EXPECT_GT(asked, 10u);
    } else {  // holding everything: a clear error, not a wait for ever
      EXPECT_NE(error.find("all 8 blocks are held"), std::string::npos) << error;
      EXPECT_LT(records, 3000u);
      EXPECT_GT(asked, 0u);
    }
  }
}
