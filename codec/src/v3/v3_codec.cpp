// SPDX-License-Identifier: MIT
// Codec v3 encoder and decoder: V3Group access units (docs/format/v3.md §2).
#include "v3_codec.hpp"

#include <string>

#include "lzfg.hpp"
#include "signts/codec/quantize.hpp"
#include "v1/v1_frame.hpp"
#include "v2/v2_codec.hpp"

namespace signts::codec::v3 {
namespace {
using core::Error;
using core::ErrorCode;
using core::Location;

inline constexpr std::size_t kGroupHeaderBytes = 3;  // frame_count, group_bytes

/// Bytes of the longest V2Frame the component table allows (every component a literal).
std::size_t max_frame_bytes(const V2ComponentTable& t) {
  std::size_t bits = kFaceBones * 3 * kFacePositionBits;
  for (std::size_t b = 0; b < kBoneCount; ++b)
    for (bool sent : t.transmitted[b]) bits += sent ? 1 + v1::quat_bits(b) : 0;
  return (bits + 7) / 8;
}

// V3Group() {                                   docs/format/v3.md §2
//   frame_count    8     // 1..8; 8 except in the last group of a stream
//   group_bytes    16    // bytes of group_data, <= frame_count * max V2Frame bytes
//   while (!end_of_access_unit) lzfg_token()
// }
// group_data = LZFG-decoded tokens = frame_count x V2Frame(), each byte-aligned, nothing else.
class V3Encoder final : public Encoder {
 public:
  V3Encoder(StreamHeader h, v2::FrameTables t) : Encoder(std::move(h)), tables_(std::move(t)) {
    group_.reserve_bytes(kFramesPerGroup * v2::kMaxFrameBytes);
  }
  void encode(const Frame& frame, std::vector<AccessUnit>& out) override {
    v2::encode_frame(frame, tables_, group_);
    if (++frames_ == kFramesPerGroup) emit(out);
  }
  void flush(std::vector<AccessUnit>& out) override {
    if (frames_ > 0) emit(out);
  }
  int delay_frames() const override { return kFramesPerGroup - 1; }

 private:
  void emit(std::vector<AccessUnit>& out) {
    const std::vector<std::uint8_t> raw = group_.finish();  // frames are byte-aligned: no padding added
    AccessUnit au;
    core::put_u8(au, frames_);
    core::put_u16(au, static_cast<std::uint16_t>(raw.size()));
    lz_.compress(raw, au);
    out.push_back(std::move(au));
    frames_ = 0;
    group_.reserve_bytes(kFramesPerGroup * v2::kMaxFrameBytes);
  }
  v2::FrameTables tables_;
  core::BitWriter group_;
  LzfgCompressor lz_;
  std::uint8_t frames_ = 0;
};

class V3Decoder final : public Decoder {
 public:
  V3Decoder(StreamHeader h, v2::FrameTables t)
      : Decoder(std::move(h)), tables_(std::move(t)), max_frame_(max_frame_bytes(tables_.components)) {}
  core::Result<void> decode(core::ByteSpan au, std::vector<Frame>& out) override;

 private:
  core::Result<void> decode_frames(core::ByteSpan tokens, std::size_t count, std::vector<Frame>& frames);
  v2::FrameTables tables_;
  std::size_t max_frame_;
  std::vector<std::uint8_t> raw_;
};

core::Result<void> V3Decoder::decode(core::ByteSpan au, std::vector<Frame>& out) {
  if (au.size() < kGroupHeaderBytes)
    return Error(ErrorCode::Truncated, "V3Group is shorter than its 3-byte header",
                 Location::at_byte(au.size()));
  const std::size_t count = au[0];
  const std::size_t size = (std::size_t{au[1]} << 8) | au[2];
  if (count == 0 || count > kFramesPerGroup)
    return Error(ErrorCode::BadValue, "frame_count " + std::to_string(count) + " is not in 1..8",
                 Location::at_byte(0));
  if (size > count * max_frame_)
    return Error(ErrorCode::BadValue,
                 "group_bytes " + std::to_string(size) + " is more than " + std::to_string(count) +
                     " frames can hold (" + std::to_string(count * max_frame_) + ")",
                 Location::at_byte(1));
  const core::ByteSpan tokens = au.subspan(kGroupHeaderBytes);
  if (auto r = lzfg_decompress(tokens, size, raw_); !r)
    return Error(r.error().code, r.error().detail,
                 Location::at_byte(kGroupHeaderBytes + r.error().where.byte_offset));
  std::vector<Frame> frames;
  SIGNTS_RETURN_IF_ERROR(decode_frames(tokens, count, frames));
  for (Frame& f : frames) out.push_back(std::move(f));
  return {};
}

core::Result<void> V3Decoder::decode_frames(core::ByteSpan tokens, std::size_t count,
                                            std::vector<Frame>& frames) {
  core::BitReader r(raw_);
  auto token_at = [&](std::size_t raw_offset) {
    return Location::at_byte(kGroupHeaderBytes + lzfg_token_offset(tokens, raw_offset));
  };
  frames.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t start = r.bit_position() / 8;
    if (auto ok = v2::decode_frame(r, tables_, header_, frames[k]); !ok) {
      const std::size_t raw_offset = ok.error().where.byte_offset;
      return Error(ok.error().code,
                   "frame " + std::to_string(k) + " of the group (byte " +
                       std::to_string(raw_offset - start) + " of the frame): " + ok.error().detail,
                   token_at(raw_offset));
    }
  }
  if (r.bits_left() != 0)
    return Error(ErrorCode::BadCount,
                 "group_data holds " + std::to_string(r.bits_left() / 8) + " bytes after its " +
                     std::to_string(count) + " frames",
                 token_at(r.bit_position() / 8));
  return {};
}
}  // namespace

core::Result<std::unique_ptr<Encoder>> make_encoder(StreamHeader header, const Clip& clip,
                                                    const EncoderConfig& config) {
  header.codec = CodecId::V3;
  header.frames_per_au = kFramesPerGroup;
  SIGNTS_ASSIGN_OR_RETURN(v2::FrameTables t, v2::prepare_header(header, clip, config));
  return std::unique_ptr<Encoder>(std::make_unique<V3Encoder>(std::move(header), std::move(t)));
}

core::Result<std::unique_ptr<Decoder>> make_decoder(const StreamHeader& header) {
  if (header.frames_per_au != kFramesPerGroup)
    return Error(ErrorCode::BadValue, "v3 streams carry groups of 8 frames (frames_per_au is " +
                                          std::to_string(header.frames_per_au) + ")");
  SIGNTS_ASSIGN_OR_RETURN(v2::FrameTables t, v2::load_tables(header));
  return std::unique_ptr<Decoder>(std::make_unique<V3Decoder>(header, std::move(t)));
}

}  // namespace signts::codec::v3
