// SPDX-License-Identifier: MIT
// Injects a motion clip into a transport stream on a new PID, in place of
// null packets (every other packet stays where it was).
//   02_mux_to_ts IN.ts MOTION_FILE OUT.ts
#include <cmath>
#include <cstdio>
#include <string>

#include "signts/codec/codec.hpp"
#include "signts/codec/stream.hpp"
#include "signts/core/file.hpp"
#include "signts/import/importer.hpp"
#include "signts/ts/mux.hpp"
#include "signts/ts/packet_reader.hpp"

namespace codec = signts::codec;
namespace ts = signts::ts;
using signts::core::Result;

// Writes the muxed packets through an atomic file: OUT.ts appears only when complete.
struct FileSink final : ts::PacketSink {
  signts::core::AtomicFile& file;
  explicit FileSink(signts::core::AtomicFile& f) : file(f) {}
  Result<void> write(std::span<const std::uint8_t> r) override { return file.write(r.data(), r.size()); }
};

// One stream unit (type, length, payload), as carried in each PES.
static std::vector<std::uint8_t> unit(codec::UnitType type, signts::core::ByteSpan payload) {
  std::vector<std::uint8_t> out;
  codec::append_unit(out, type, payload);
  return out;
}

static Result<ts::MuxStats> run(const std::string& in, const std::string& motion, const std::string& out) {
  SIGNTS_ASSIGN_OR_RETURN(const codec::Clip clip, signts::import::import_file(motion));
  codec::EncoderConfig config;
  config.codec = codec::CodecId::V1;
  SIGNTS_ASSIGN_OR_RETURN(const codec::EncodedStream stream, codec::encode_clip(clip, config));
  // The stream header goes before the first access unit and again every second.
  const auto header = unit(codec::UnitType::StreamHeader, codec::write_stream_header(stream.header));
  const double fps = clip.rate.fps();
  std::vector<ts::MotionUnit> units;
  std::int64_t next_header_90k = 0;
  for (std::size_t i = 0; i < stream.units.size(); ++i) {
    const auto pts = static_cast<std::int64_t>(std::llround(stream.first_frame[i] * 90000.0 / fps));
    if (pts >= next_header_90k) {
      units.push_back({header, pts});
      next_header_90k = pts + 90000;
    }
    units.push_back({unit(codec::UnitType::AccessUnit, stream.units[i]), pts});
  }
  SIGNTS_ASSIGN_OR_RETURN(auto source, ts::FileSource::open(in));
  SIGNTS_ASSIGN_OR_RETURN(ts::PacketReader reader, ts::PacketReader::open(*source));
  SIGNTS_ASSIGN_OR_RETURN(signts::core::AtomicFile file, signts::core::AtomicFile::create(out));
  FileSink sink(file);
  SIGNTS_ASSIGN_OR_RETURN(const ts::MuxStats stats, ts::mux_motion(reader, ts::units_from(units), sink, {}));
  SIGNTS_RETURN_IF_ERROR(file.commit());
  return stats;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: 02_mux_to_ts IN.ts MOTION_FILE OUT.ts\n");
    return 2;
  }
  auto stats = run(argv[1], argv[2], argv[3]);
  if (!stats) {
    std::fprintf(stderr, "02_mux_to_ts: %s\n", stats.error().message().c_str());
    return 1;
  }
  std::printf("programme %u: motion on PID 0x%04X, %llu PES in %llu packets (%llu null packets replaced)\n",
              stats->program, stats->pid, static_cast<unsigned long long>(stats->pes_count),
              static_cast<unsigned long long>(stats->motion_packets),
              static_cast<unsigned long long>(stats->nulls_replaced));
  return 0;
}
