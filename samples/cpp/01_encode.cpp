// SPDX-License-Identifier: MIT
// Encodes a motion clip with one codec and prints the rate it needs.
//   01_encode [MOTION_FILE] [CODEC]
// MOTION_FILE is anything `signts import` reads (.bvh, .pose, OpenPose/MMPose
// JSON) or a .baf; without it, 10 s of generated motion. CODEC: v1, v2, v3...
#include <cstdio>
#include <string>

#include "signts/codec/baf.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/generator.hpp"
#include "signts/import/importer.hpp"

namespace codec = signts::codec;

static signts::core::Result<codec::Clip> load(const std::string& path) {
  if (path.empty()) return codec::generate_motion({});
  if (path.size() > 4 && path.substr(path.size() - 4) == ".baf") return codec::read_baf(path);
  return signts::import::import_file(path);
}

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : "";
  const std::string codec_name = argc > 2 ? argv[2] : "v3";
  auto clip = load(path);
  if (!clip) {
    std::fprintf(stderr, "01_encode: %s\n", clip.error().message().c_str());
    return 1;
  }
  codec::EncoderConfig config;
  const auto id = codec::parse_codec_id(codec_name);
  if (!id) {
    std::fprintf(stderr, "01_encode: unknown codec '%s'\n", codec_name.c_str());
    return 2;
  }
  config.codec = *id;
  auto stream = codec::encode_clip(*clip, config);
  if (!stream) {
    std::fprintf(stderr, "01_encode: %s\n", stream.error().message().c_str());
    return 1;
  }
  std::size_t bytes = 0;
  for (const codec::AccessUnit& au : stream->units) bytes += au.size();
  const double seconds = clip->duration_s();
  std::printf("%zu frames (%.2f s at %.3f fps), codec %s: %zu access units, %zu bytes\n", clip->frames.size(),
              seconds, clip->rate.fps(), codec::codec_name(*id).c_str(), stream->units.size(), bytes);
  if (seconds > 0) std::printf("rate: %.1f kbit/s (access units only)\n", bytes * 8.0 / seconds / 1000.0);
  return 0;
}
