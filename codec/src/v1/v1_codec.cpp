// SPDX-License-Identifier: MIT
// Codec v1 encoder and decoder: one 500-byte BodyAnimationFrame per access unit.
#include "v1_codec.hpp"

#include "v1_frame.hpp"

namespace signts::codec::v1 {
namespace {
using core::Error;
using core::ErrorCode;
using core::Location;

class V1Encoder final : public Encoder {
 public:
  explicit V1Encoder(StreamHeader h) : Encoder(std::move(h)) {}
  void encode(const Frame& frame, std::vector<AccessUnit>& out) override {
    core::BitWriter w;
    w.reserve_bytes(kFrameBytes);
    write_frame(w, quantize_frame(frame));
    out.push_back(w.finish());
  }
};

class V1Decoder final : public Decoder {
 public:
  explicit V1Decoder(StreamHeader h) : Decoder(std::move(h)) {}
  core::Result<void> decode(core::ByteSpan au, std::vector<Frame>& out) override {
    SIGNTS_ASSIGN_OR_RETURN(const QuantFrame q, read(au));
    Frame f;
    SIGNTS_RETURN_IF_ERROR(dequantize_frame(q, header_, f));
    out.push_back(std::move(f));
    return {};
  }
  // Every frame is on its own: the syntax and the code ranges say all that
  // decode() could find, at a third of its cost (no quaternion to matrix).
  core::Result<std::size_t> check(core::ByteSpan au) override {
    SIGNTS_ASSIGN_OR_RETURN(const QuantFrame q, read(au));
    SIGNTS_RETURN_IF_ERROR(check_frame(q));
    return std::size_t{1};
  }

 private:
  static core::Result<QuantFrame> read(core::ByteSpan au) {
    if (au.size() != kFrameBytes)
      return Error(ErrorCode::BadCount,
                   "v1 access unit is " + std::to_string(au.size()) + " bytes, expected 500",
                   Location::at_byte(0));
    core::BitReader r(au);
    return read_frame(r);
  }
};
}  // namespace

std::unique_ptr<Encoder> make_encoder(StreamHeader header) {
  header.codec = CodecId::V1;
  header.frames_per_au = 1;
  return std::make_unique<V1Encoder>(std::move(header));
}

std::unique_ptr<Decoder> make_decoder(const StreamHeader& header) {
  return std::make_unique<V1Decoder>(header);
}

}  // namespace signts::codec::v1
