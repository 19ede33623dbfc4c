// SPDX-License-Identifier: MIT
// Reads the motion of a recorded transport stream and prints the path of the
// right index fingertip in object space, one line per frame:
//   03_demux_decode IN.ts [EVERY_NTH_FRAME]
// columns: frame, PTS in seconds, x y z (skeleton units), or "-" when the
// right hand was not captured in that frame.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "signts/codec/bone_set.hpp"
#include "signts/codec/stream_decoder.hpp"
#include "signts/ts/demux.hpp"
#include "signts/ts/packet_reader.hpp"

namespace codec = signts::codec;
namespace ts = signts::ts;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: 03_demux_decode IN.ts [EVERY_NTH_FRAME]\n");
    return 2;
  }
  // A whole number >= 1 (std::stoul took "0", which never moved on, and "-3").
  std::size_t every = 1;
  if (argc > 2) {
    char* end = nullptr;
    const long n = std::strtol(argv[2], &end, 10);
    if (end == argv[2] || *end != '\0' || n < 1) {
      std::fprintf(stderr, "03_demux_decode: EVERY_NTH_FRAME must be a whole number >= 1, not '%s'\n",
                   argv[2]);
      return 2;
    }
    every = static_cast<std::size_t>(n);
  }
  auto source = ts::FileSource::open(argv[1]);
  if (!source) {
    std::fprintf(stderr, "03_demux_decode: %s\n", source.error().message().c_str());
    return 1;
  }
  auto reader = ts::PacketReader::open(**source);
  if (!reader) {
    std::fprintf(stderr, "03_demux_decode: %s\n", reader.error().message().c_str());
    return 1;
  }
  // Each payload holds whole stream units (the demuxer joins the units that v4
  // carries across PES); the lenient decoder takes them as they come (it waits
  // for the first stream header) and yields frames. A unit that a PES finished,
  // or a PES without PTS, is timed on from the units before it (has_pts false).
  codec::StreamDecoder decoder;
  std::vector<codec::Frame> frames;
  auto stats = ts::demux_motion(*reader, {}, [&](ts::DemuxedUnit&& u) -> signts::core::Result<void> {
    if (!u.has_pts)
      decoder.push_continued(u.payload, frames);
    else
      decoder.push(u.payload, u.pts.ticks, frames);
    return {};
  });
  if (!stats) {
    std::fprintf(stderr, "03_demux_decode: %s\n", stats.error().message().c_str());
    return 1;
  }
  const std::size_t tip = codec::fingertip_bones()[6];  // left thumb..little, then right: 6 = right index
  const codec::Skeleton& skeleton = codec::Skeleton::standard();
  std::printf("# %zu frames from PID 0x%04X; %s\n", frames.size(), stats->pid.value_or(0),
              skeleton.bones[tip].name.c_str());
  for (std::size_t i = 0; i < frames.size(); i += every) {
    const codec::Frame& f = frames[i];
    const double t = f.pts_90k ? static_cast<double>(*f.pts_90k) / 90000.0 : 0.0;
    if (!f.group_valid(codec::Group::RightHand)) {
      std::printf("%zu %.3f -\n", i, t);
      continue;
    }
    codec::BoneSet bones(skeleton, f.bones);  // local values, the standard hierarchy
    bones.to_global();                        // object space
    const auto& p = bones.bone(tip).position;
    std::printf("%zu %.3f %.4f %.4f %.4f\n", i, t, p.x, p.y, p.z);
  }
  if (decoder.stats().damaged_units > 0)
    std::fprintf(stderr, "03_demux_decode: %zu damaged access units dropped (%s)\n",
                 decoder.stats().damaged_units, decoder.stats().first_problem.c_str());
  return 0;
}
