// SPDX-License-Identifier: MIT
// The copy path of FileOutput (decision 0011): file to file, untouched
// records are copied by copy_file_range from the input file and only the
// rewritten or inserted ones written from memory. Each run here compares the
// file it makes with the bytes the engine hands to a VectorSink (the block
// path, the pipe path's bytes) for the same input.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "cli_run.hpp"
#include "mux_check.hpp"
#include "signts/ts/io.hpp"

using namespace signts::ts;
using namespace signts::ts::test;
using signts::test::ScratchDir;

namespace {

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  const std::string s = signts::test::slurp(path);
  return {s.begin(), s.end()};
}

struct CopyRun {
  std::vector<std::uint8_t> bytes;
  MuxStats stats;
  CopyPathStats copy;
};

// Muxes `input` from a file into a file with the copy path on.
Result<CopyRun> copy_mux(const ScratchDir& dir, const std::vector<std::uint8_t>& input,
                         const std::vector<MotionUnit>& units, const MuxConfig& cfg) {
  write_bytes(dir.file("in.ts"), input);
  SIGNTS_ASSIGN_OR_RETURN(auto src, FileSource::open(dir.file("in.ts")));
  SIGNTS_ASSIGN_OR_RETURN(PacketReader reader, PacketReader::open(*src));
  SIGNTS_ASSIGN_OR_RETURN(auto out, FileOutput::create(dir.file("out.ts")));
  const std::string refused = out->copy_from(src->fd(), src->start_offset());
  EXPECT_EQ(refused, "") << "the copy path should take a regular file to a new regular file";
  EXPECT_TRUE(out->copies_input());
  SIGNTS_ASSIGN_OR_RETURN(MuxStats st, mux_motion(reader, units_from(units), *out, cfg));
  SIGNTS_RETURN_IF_ERROR(out->finish());
  return CopyRun{read_bytes(dir.file("out.ts")), st, out->copy_stats()};
}

void expect_same_as_block_path(const std::vector<std::uint8_t>& input, const std::vector<MotionUnit>& units,
                               const MuxConfig& cfg, const char* what) {
  ScratchDir dir(std::string("copy_path_") + what);
  auto block = run_mux(input, units, cfg);
  ASSERT_TRUE(block) << what << ": " << block.error().message();
  auto copy = copy_mux(dir, input, units, cfg);
  ASSERT_TRUE(copy) << what << ": " << copy.error().message();
  EXPECT_EQ(copy->bytes.size(), block->bytes.size()) << what;
  EXPECT_TRUE(copy->bytes == block->bytes) << what << ": the copy path changed the bytes";
  EXPECT_TRUE(copy->copy.on) << what;
  EXPECT_EQ(copy->copy.fallback, "") << what;
  EXPECT_GT(copy->copy.copied_bytes, input.size() / 2)
      << what << ": most bytes should be copied in the kernel";
  EXPECT_GT(copy->copy.literal_bytes, 0u) << what << ": the PMT and the motion are written from memory";
  EXPECT_GE(copy->copy.extents, 1u) << what;
}

// Muxes `input` from a file read ahead with pinned blocks (decision 0016:
// the engine keeps the records where they were read and rewrites them there),
// into memory, or with `copy_path` into a file through the copy path.
Result<CopyRun> pinned_mux(const ScratchDir& dir, const std::vector<std::uint8_t>& input,
                           const std::vector<MotionUnit>& units, const MuxConfig& cfg,
                           const ReadAheadOptions& o, bool copy_path) {
  write_bytes(dir.file("in.ts"), input);
  SIGNTS_ASSIGN_OR_RETURN(auto src, FileSource::open(dir.file("in.ts")));
  EXPECT_EQ(src->read_ahead(o), "");
  SIGNTS_ASSIGN_OR_RETURN(PacketReader reader, PacketReader::open(*src));
  EXPECT_TRUE(reader.pinned());
  if (!copy_path) {
    VectorSink sink;
    SIGNTS_ASSIGN_OR_RETURN(MuxStats st, mux_motion(reader, units_from(units), sink, cfg));
    return CopyRun{std::move(sink.bytes), st, {}};
  }
  SIGNTS_ASSIGN_OR_RETURN(auto out, FileOutput::create(dir.file("out.ts")));
  EXPECT_EQ(out->copy_from(src->fd(), src->start_offset()), "");
  SIGNTS_ASSIGN_OR_RETURN(MuxStats st, mux_motion(reader, units_from(units), *out, cfg));
  SIGNTS_RETURN_IF_ERROR(out->finish());
  return CopyRun{read_bytes(dir.file("out.ts")), st, out->copy_stats()};
}

// The rings: as mux uses it (never runs short), and tiny ones that make the
// engine copy its window out of the pinned blocks (MuxEngine::unpin) again and again.
struct PinnedRing {
  ReadAheadOptions options;
  bool runs_short;
};
const PinnedRing kPinnedRings[] = {
    {ReadAheadOptions{(std::size_t{1} << 20) - (std::size_t{64} << 10), 4, 20}, false},
    {ReadAheadOptions{4096, 3, 12}, true},
    {ReadAheadOptions{1000, 4, 6}, true},
};

void expect_pinned_same_as_memory(const std::vector<std::uint8_t>& input,
                                  const std::vector<MotionUnit>& units, const MuxConfig& cfg,
                                  const char* what) {
  ScratchDir dir(std::string("pinned_") + what);
  auto want = run_mux(input, units, cfg);
  ASSERT_TRUE(want) << what << ": " << want.error().message();
  for (const PinnedRing& ring : kPinnedRings)
    for (const bool copy_path : {false, true}) {
      auto got = pinned_mux(dir, input, units, cfg, ring.options, copy_path);
      ASSERT_TRUE(got) << what << ": " << got.error().message();
      EXPECT_TRUE(got->bytes == want->bytes)
          << what << ", blocks of " << ring.options.block_bytes << (copy_path ? ", copy path" : "")
          << ": pinned input changed the output";
      EXPECT_EQ(got->stats.packets_out, want->stats.packets_out) << what;
      if (ring.runs_short)
        EXPECT_GT(got->stats.unpinned, 0u) << what << ": the tiny ring should run short";
      else
        EXPECT_EQ(got->stats.unpinned, 0u) << what << ": the default ring holds the window";
    }
}

const std::vector<std::uint8_t>& cbr() {
  static const auto s = make_cbr_stream(CbrSpec{});  // 10 Mbit/s, 3 s, 28 % nulls
  return s;
}

}  // namespace

TEST(CopyPath, ReplacingNullsGivesTheBlockPathBytes) {
  expect_same_as_block_path(cbr(), make_units(50, 25), MuxConfig{}, "replace");
}

TEST(CopyPath, InsertModeShiftsOutputOffsetsAndGivesTheBlockPathBytes) {
  CbrSpec spec;
  spec.null_per_period = 0;
  MuxConfig cfg;
  cfg.mode = MuxMode::Insert;
  expect_same_as_block_path(make_cbr_stream(spec), make_units(50, 25), cfg, "insert");
}

TEST(CopyPath, M2tsRecordsGiveTheBlockPathBytes) {
  CbrSpec spec;
  spec.record_prefix = 4;
  expect_same_as_block_path(make_cbr_stream(spec), make_units(50, 25), MuxConfig{}, "m2ts");
}

TEST(CopyPath, GarbageAndLostSyncSplitTheCopiedRanges) {
  // Junk before the first packet and 77 bytes of junk in the middle: the
  // reader resynchronises, so input offsets jump where the output does not.
  std::vector<std::uint8_t> in(100, 0x00);
  const auto& s = cbr();
  const std::size_t cut = 188 * 4321;
  in.insert(in.end(), s.begin(), s.begin() + static_cast<std::ptrdiff_t>(cut));
  in.insert(in.end(), 77, 0x47);
  in.insert(in.end(), s.begin() + static_cast<std::ptrdiff_t>(cut), s.end());
  ScratchDir dir("copy_path_resync");
  auto block = run_mux(in, make_units(50, 25), MuxConfig{});
  ASSERT_TRUE(block) << block.error().message();
  EXPECT_GT(block->stats.reader.bytes_skipped, 100u);
  auto copy = copy_mux(dir, in, make_units(50, 25), MuxConfig{});
  ASSERT_TRUE(copy) << copy.error().message();
  EXPECT_TRUE(copy->bytes == block->bytes);
  EXPECT_GE(copy->copy.extents, 2u) << "the copy restarts after the jump";
}

TEST(CopyPath, InputsLargerThanSeveralExtentsGiveTheBlockPathBytes) {
  CbrSpec spec;
  spec.periods = 1500;  // 28 MB: several 8 MB extents and a full queue
  ASSERT_GT(spec.periods * 100 * 188, 3 * FileOutput::kExtentBytes);
  expect_same_as_block_path(make_cbr_stream(spec), make_units(300, 25), MuxConfig{}, "large");
}

TEST(CopyPath, RefusedForPipesStandardOutputAndFifosWithTheReason) {
  ScratchDir dir("copy_path_refused");
  write_bytes(dir.file("in.ts"), cbr());
  auto src = FileSource::open(dir.file("in.ts"));
  ASSERT_TRUE(src);
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  {
    auto out = FileOutput::create(dir.file("a.ts"));
    ASSERT_TRUE(out);
    EXPECT_EQ((*out)->copy_from(p[0], 0), "the input is not a regular file");
    EXPECT_FALSE((*out)->copies_input());
    EXPECT_EQ((*out)->copy_stats().fallback, "the input is not a regular file");
  }
  ::close(p[0]);
  ::close(p[1]);
  {
    auto out = FileOutput::create("-");
    ASSERT_TRUE(out);
    EXPECT_EQ((*out)->copy_from((*src)->fd(), 0), "the output is standard output");
    EXPECT_FALSE((*out)->copies_input());
  }
  ASSERT_EQ(::mkfifo(dir.file("fifo").c_str(), 0600), 0);
  const int reader = ::open(dir.file("fifo").c_str(), O_RDONLY | O_NONBLOCK);  // so the writer's open returns
  ASSERT_GE(reader, 0);
  {
    auto out = FileOutput::create(dir.file("fifo"));
    ASSERT_TRUE(out) << out.error().message();
    EXPECT_EQ((*out)->copy_from((*src)->fd(), 0), "the output is not a regular file");
    EXPECT_FALSE((*out)->copies_input());
  }
  ::close(reader);
}

TEST(CopyPath, FallsBackToTheBlockPathWhenRefusedAndGivesTheSameBytes) {
  // A refused copy path leaves the sink on the block path: a mux through it
  // still gives the block path's bytes (the engine checks copies_input()).
  ScratchDir dir("copy_path_fallback");
  write_bytes(dir.file("in.ts"), cbr());
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  auto src = FileSource::open(dir.file("in.ts"));
  ASSERT_TRUE(src);
  auto reader = PacketReader::open(**src);
  ASSERT_TRUE(reader);
  auto out = FileOutput::create(dir.file("out.ts"));
  ASSERT_TRUE(out);
  EXPECT_NE((*out)->copy_from(p[0], 0), "");
  ::close(p[0]);
  ::close(p[1]);
  const auto units = make_units(50, 25);
  auto st = mux_motion(*reader, units_from(units), **out, MuxConfig{});
  ASSERT_TRUE(st) << st.error().message();
  ASSERT_TRUE((*out)->finish());
  auto block = run_mux(cbr(), units, MuxConfig{});
  ASSERT_TRUE(block);
  EXPECT_TRUE(read_bytes(dir.file("out.ts")) == block->bytes);
  EXPECT_FALSE((*out)->copy_stats().on);
}

TEST(CopyPath, AnAbandonedRunLeavesNoFileAndStopsTheWriter) {
  // An engine error mid-run: the FileOutput is destroyed with extents
  // queued; the writer thread stops and the temporary file goes.
  ScratchDir dir("copy_path_abandoned");
  CbrSpec spec;
  spec.null_per_period = 1;  // too few nulls: NoRoom after some output
  write_bytes(dir.file("in.ts"), make_cbr_stream(spec));
  {
    auto src = FileSource::open(dir.file("in.ts"));
    ASSERT_TRUE(src);
    auto reader = PacketReader::open(**src);
    ASSERT_TRUE(reader);
    auto out = FileOutput::create(dir.file("out.ts"));
    ASSERT_TRUE(out);
    ASSERT_EQ((*out)->copy_from((*src)->fd(), (*src)->start_offset()), "");
    auto st = mux_motion(*reader, units_from(make_units(60, 25, 2000)), **out, MuxConfig{});
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().code, signts::core::ErrorCode::NoRoom);
  }
  EXPECT_EQ(dir.entries(), 1u) << "only in.ts is left";
}

TEST(PinnedInput, ReplaceInsertM2tsAndResyncGiveTheBytesOfAMemoryInput) {
  expect_pinned_same_as_memory(cbr(), make_units(50, 25), MuxConfig{}, "replace");
  CbrSpec spec;
  spec.null_per_period = 0;
  MuxConfig insert;
  insert.mode = MuxMode::Insert;
  expect_pinned_same_as_memory(make_cbr_stream(spec), make_units(50, 25), insert, "insert");
  CbrSpec m2ts;
  m2ts.record_prefix = 4;
  expect_pinned_same_as_memory(make_cbr_stream(m2ts), make_units(50, 25), MuxConfig{}, "m2ts");
  std::vector<std::uint8_t> junk(100, 0x00);  // junk before the first packet and in the middle
  const auto& s = cbr();
  const std::size_t cut = 188 * 4321;
  junk.insert(junk.end(), s.begin(), s.begin() + static_cast<std::ptrdiff_t>(cut));
  junk.insert(junk.end(), 5000, 0x47);  // longer than a tiny block: the reader steps over whole blocks
  junk.insert(junk.end(), s.begin() + static_cast<std::ptrdiff_t>(cut), s.end());
  expect_pinned_same_as_memory(junk, make_units(50, 25), MuxConfig{}, "resync");
}

TEST(PinnedInput, TheBundledSampleGivesTheBytesOfAMemoryInput) {
  const std::string s = signts::test::slurp(signts::test::sample_path("broadcast_cbr.ts"));
  MuxConfig cfg;
  cfg.truncate_at_end = true;
  expect_pinned_same_as_memory({s.begin(), s.end()}, make_units(100, 25), cfg, "sample");
}
