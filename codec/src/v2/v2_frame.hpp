// SPDX-License-Identifier: MIT
#pragma once
// Codec v2 frame (docs/format/v2.md §3): the seed document's post-filtered,
// "Huffman like" coded BodyAnimationFrame. Internal header: v3 groups v2 frames.
//
// READ ME FIRST: a v2 frame is bit-packed MSB first and padded with '0' bits to
// a byte boundary, so frames are byte-aligned and self-delimiting: with the
// stream's component table a reader knows where a frame ends. Components are
// canonical-sign (w >= 0) quaternion components in the order qx qy qz qw.
#include <array>
#include <cstddef>
#include <cstdint>

#include "signts/codec/clip.hpp"
#include "signts/codec/stream.hpp"
#include "signts/codec/v2_tables.hpp"
#include "signts/core/bit_reader.hpp"
#include "signts/core/bit_writer.hpp"
#include "signts/core/result.hpp"

namespace signts::codec::v2 {

/// The four code words of a transmitted component (§3.2): '1' + literal, '00'
/// (0.0), '010' (+1.0), '011' (-1.0).
enum class Symbol : std::uint8_t { Literal, Zero, PlusOne, MinusOne };

struct CodedComponent {
  Symbol symbol = Symbol::Zero;
  std::uint16_t code = 0;  ///< v1 code, for Symbol::Literal only
  bool operator==(const CodedComponent&) const = default;
};

/// One frame as the syntax carries it. Entries of untransmitted components are unused.
struct CodedFrame {
  std::array<std::array<CodedComponent, 4>, kBoneCount> quat{};
  std::array<std::array<std::uint16_t, 3>, kFaceBones> face_pos{};
  bool operator==(const CodedFrame&) const = default;
};

/// The stream's tables, parsed once per stream header.
struct FrameTables {
  V2Parameters parameters;
  V2ComponentTable components;
};

/// Largest frame: every component a literal (v1's 4000 bits + 312 literal marks).
inline constexpr std::size_t kMaxFrameBits = 4000 + 4 * kBoneCount;
inline constexpr std::size_t kMaxFrameBytes = (kMaxFrameBits + 7) / 8;  // 539

/// Canonical-sign quaternion of a bone's axes, as {qx, qy, qz, qw}.
std::array<float, 4> component_values(const Bone& bone);

/// Code word for one component value (intervals from `p`, literal width `bits`).
CodedComponent classify(float value, unsigned bits, const V2Parameters& p);
/// Codes a whole frame. Deterministic. Never produces a bone that decodes to
/// the zero quaternion (dead-zone components are then sent as literals).
CodedFrame code_frame(const Frame& frame, const FrameTables& t);

/// quat_component(): the writer asserts a literal code fits `bits`.
void write_component(core::BitWriter& w, const CodedComponent& c, unsigned bits);
/// Errors: CorruptPrefixCode (data ends inside the code word), BadValue (the
/// reserved literal 2^bits - 1); byte offset of the code word.
core::Result<CodedComponent> read_component(core::BitReader& r, unsigned bits);

/// V2Frame(), padding included (the writer ends byte-aligned).
void write_frame(core::BitWriter& w, const CodedFrame& f, const V2ComponentTable& t);
/// Reads one frame and its padding. Errors: those of read_component, Truncated
/// (inside a face position); offsets relative to the reader's span.
core::Result<CodedFrame> read_frame(core::BitReader& r, const V2ComponentTable& t);

/// Component values a decoder reconstructs, before renormalisation: literals
/// dequantised, '00' 0.0, '010'/'011' +-1.0, untransmitted ones their default.
std::array<std::array<float, 4>, kBoneCount> decoded_components(const CodedFrame& f,
                                                                const V2ComponentTable& t);
/// Bone values (renormalised rotations; lengths and body/hand positions from
/// the header). Errors: BadValue (a bone decodes to the zero quaternion).
core::Result<void> reconstruct(const CodedFrame& f, const V2ComponentTable& t, const StreamHeader& h,
                               Frame& out);

}  // namespace signts::codec::v2
