// SPDX-License-Identifier: MIT
#pragma once
// Codec v1 (docs/format/v1.md): BodyAnimationFrame of the seed document.
// Internal header: v2 reuses the quantised frame and the per-bone widths.
#include <array>
#include <cstdint>

#include "signts/codec/clip.hpp"
#include "signts/codec/stream.hpp"
#include "signts/core/bit_reader.hpp"
#include "signts/core/bit_writer.hpp"
#include "signts/core/result.hpp"

namespace signts::codec::v1 {

inline constexpr unsigned kBodyQuatBits = 10;
inline constexpr unsigned kFaceQuatBits = 12;
inline constexpr unsigned kHandQuatBits = 10;
inline constexpr std::size_t kFrameBits = 4000;
inline constexpr std::size_t kFrameBytes = kFrameBits / 8;  // 500

/// Codes of one frame, in bitstream order: per bone qx qy qz qw; per face point px py pz.
struct QuantFrame {
  std::array<std::array<std::uint16_t, 4>, kBoneCount> quat{};
  std::array<std::array<std::uint16_t, 3>, kFaceBones> face_pos{};
};

/// Width in bits of each quaternion component of `bone` (10 body/hands, 12 face).
unsigned quat_bits(std::size_t bone);

/// Quaternion of every bone (robust matrix conversion, canonical sign) and
/// face positions, quantised.
QuantFrame quantize_frame(const Frame& frame);
/// Codes back to bone values; lengths and untransmitted positions from the header.
/// Errors: BadValue for the reserved top code or an all-zero quaternion.
core::Result<void> dequantize_frame(const QuantFrame& q, const StreamHeader& h, Frame& out);
/// The checks of dequantize_frame() and reconstruct_frame(), with the same
/// errors, without building the frame: reserved codes, all-zero quaternions.
core::Result<void> check_frame(const QuantFrame& q);

/// Quaternion components (qx qy qz qw) of every bone, after dequantisation.
using ComponentValues = std::array<std::array<float, 4>, kBoneCount>;
/// Bone values from dequantised components and face-position codes; lengths and
/// untransmitted positions from the header. Shared by v1 and v2.
/// Errors: BadValue for an all-zero quaternion.
core::Result<void> reconstruct_frame(const ComponentValues& v,
                                     const std::array<std::array<std::uint16_t, 3>, kFaceBones>& face_pos,
                                     const StreamHeader& h, Frame& out);

/// BodyAnimationFrame() writer/reader: 4000 bits, MSB first.
void write_frame(core::BitWriter& w, const QuantFrame& q);
core::Result<QuantFrame> read_frame(core::BitReader& r);

}  // namespace signts::codec::v1
