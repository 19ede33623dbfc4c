// SPDX-License-Identifier: MIT
#pragma once
// Codec v4 parameters carried in the stream header (docs/format/v4.md §2.2):
// the object-space tolerance, the key-frame interval, the quantiser step scales
// and the rate target the tolerance was searched for.
#include <cstdint>
#include <string>

#include "signts/codec/stream.hpp"
#include "signts/core/result.hpp"

namespace signts::codec {

inline constexpr std::uint8_t kTableV4Parameters = 0x40;
inline constexpr std::size_t kV4ParametersBytes = 12;
/// The v4 syntax revision this code writes (docs/format/v4.md §2.2): 4, trained
/// initial context probabilities. It reads revisions 3 and 4. Revisions 1 (a
/// 10-byte table) and 2 (11 bytes, no root position) were never released.
inline constexpr std::uint8_t kV4Revision = 4;
/// The oldest revision a decoder reads: 3 (every context starts at 1/2).
inline constexpr std::uint8_t kV4OldestRevision = 3;

struct V4Parameters {
  std::uint16_t max_error_um = 1000;  ///< object-space tolerance T, micrometres (1..65535)
  std::uint8_t key_interval = 25;     ///< frames from one key frame to the next (1..255)
  /// Quantiser step scales in 1/32 (docs/format/v4.md §5): rotation steps of
  /// body, face and hand bones, and the face-point position step.
  std::uint8_t body_scale = 22;
  std::uint8_t face_scale = 22;
  std::uint8_t hand_scale = 22;
  std::uint8_t face_position_scale = 22;
  std::uint16_t target_kbps_x10 = 0;    ///< 0: error-bounded; else the --kbps target x 10 (informative)
  std::uint8_t flags = 0;               ///< reserved, 0
  std::uint8_t revision = kV4Revision;  ///< v4 syntax revision
  /// Step of the root bone's position in 1/32 of T (revision 3, docs/format/v4.md §5.3): T / 4.
  std::uint8_t root_position_scale = 8;

  double max_error_mm() const { return max_error_um / 1000.0; }
  double target_kbps() const { return target_kbps_x10 / 10.0; }
  bool operator==(const V4Parameters&) const = default;
};

CodecTable make_v4_table(const V4Parameters& p);
/// Errors: BadCount (length), BadValue (a zero tolerance, interval or scale; flags set),
/// UnsupportedVersion (a syntax revision other than 3 and 4, or the 10- and 11-byte tables of revisions 1 and
/// 2).
core::Result<V4Parameters> parse_v4_parameters(const CodecTable& t);
/// The parameters of a v4 stream header. Errors: NotFound, and those above.
core::Result<V4Parameters> v4_parameters(const StreamHeader& h);
/// One line for `signts info`.
std::string describe_v4_parameters(const V4Parameters& p);

}  // namespace signts::codec
