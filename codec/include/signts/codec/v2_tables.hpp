// SPDX-License-Identifier: MIT
#pragma once
// Codec v2/v3 tables (docs/format/v2.md §4, normative): which quaternion
// components are transmitted, the default value of the others, the coding
// intervals, and the training statistics they are derived from.
//
// READ ME FIRST: statistics are taken over canonical-sign quaternions (w >= 0,
// rotation.hpp canonical()), per bone and per component in bitstream order
// qx qy qz qw, as population standard deviations (divide by N). A component
// whose standard deviation is below the threshold is not transmitted; the
// decoder inserts its default value. The default is a v1 code (quat_bits(bone)
// wide) taken from the mean over the training frames (our default: tables travel
// in the header, so the best value costs nothing) or from the rest pose ("values
// of the initial Avatar position", the seed document's choice); docs/format/v2.md §4.4.
// The stream header carries v2_parameters (0x20) and v2_components (0x21), so a
// decoder needs nothing else; v2_statistics (0x22) travels only in tables files.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "signts/codec/clip.hpp"
#include "signts/codec/stream.hpp"
#include "signts/core/bytes.hpp"
#include "signts/core/result.hpp"

namespace signts::codec {

/// Table tags (docs/format/v2.md §4). Never renumbered.
inline constexpr std::uint8_t kTableV2Parameters = 0x20;  ///< stream header: intervals, threshold
inline constexpr std::uint8_t kTableV2Components = 0x21;  ///< stream header: transmitted flags, defaults
inline constexpr std::uint8_t kTableV2Statistics = 0x22;  ///< tables files: stddev and default per component

/// Where the default value of an untransmitted component comes from. Serialised.
enum class DefaultSource : std::uint8_t { RestPose = 0, Mean = 1 };
/// "rest_pose", "mean"; parse_default_source() is the inverse.
std::string default_source_name(DefaultSource s);
core::Result<DefaultSource> parse_default_source(const std::string& name);

/// v2_parameters(): the coding choices of the encoder. Informative for the
/// decoder (it needs only the code words), carried so that a stream says how it
/// was made and `signts info` can show it.
struct V2Parameters {
  float stddev_threshold = 0.02f;
  float zero_interval = 0.1f;  ///< |value| < zero_interval is sent as '00' (0.0)
  float one_interval = 0.9f;   ///< value > one_interval '010' (+1.0), < -one_interval '011' (-1.0)
  DefaultSource defaults = DefaultSource::Mean;
  bool operator==(const V2Parameters&) const = default;
};

using ComponentFlags = std::array<std::array<bool, 4>, kBoneCount>;
using ComponentCodes = std::array<std::array<std::uint16_t, 4>, kBoneCount>;

/// v2_components(): per bone, per component (qx qy qz qw) whether it is sent,
/// and the default code (v1 code, quat_bits(bone) wide) inserted when it is not.
struct V2ComponentTable {
  ComponentFlags transmitted{};
  ComponentCodes default_code{};
  /// Transmitted components of a bone group (out of 4 x the group's bone count).
  std::size_t transmitted_count(Group g) const;
  std::size_t transmitted_count() const;
  bool operator==(const V2ComponentTable&) const = default;
};

/// v2_statistics(): what training measured. Derive a component table with
/// derive_components() for any threshold.
struct V2Statistics {
  DefaultSource defaults = DefaultSource::Mean;
  std::uint32_t frames = 0;  ///< frames the statistics were taken over
  std::array<std::array<float, 4>, kBoneCount> stddev{};
  ComponentCodes default_code{};
  bool operator==(const V2Statistics&) const = default;
};

/// Accumulates per-component sums over frames (double precision, in frame
/// order, so results are deterministic). Frames flagged invalid count too:
/// the receiver animates their held values (docs/format/v2.md §4.4).
class V2StatisticsBuilder {
 public:
  /// `skeleton` supplies the rest pose (DefaultSource::RestPose); it is copied.
  explicit V2StatisticsBuilder(const Skeleton& skeleton);
  void add(const Frame& frame);
  void add(const Clip& clip);
  std::uint32_t frames() const { return frames_; }
  /// Statistics so far. A bone never seen gets stddev 0 and its rest-pose default.
  V2Statistics finish(DefaultSource defaults) const;

 private:
  std::array<std::array<double, 4>, kBoneCount> sum_{};
  std::array<std::array<double, 4>, kBoneCount> sum_sq_{};
  std::array<std::uint32_t, kBoneCount> count_{};
  ComponentCodes rest_code_{};
  std::uint32_t frames_ = 0;
};

/// Statistics over several clips (in the given order).
V2Statistics train_statistics(const std::vector<Clip>& clips, DefaultSource defaults);
/// Transmitted = stddev >= threshold; defaults copied from the statistics.
V2ComponentTable derive_components(const V2Statistics& stats, float stddev_threshold);

/// Table (de)serialisation, docs/format/v2.md §4. The parsers check every
/// field: Truncated, BadCount (length, bone_count), BadValue (version, ranges,
/// reserved bits, codes above the largest legal code, a bone with no component
/// and all-zero defaults), UnsupportedVersion; offsets are within the table data.
CodecTable make_table(const V2Parameters& p);
CodecTable make_table(const V2ComponentTable& t);
CodecTable make_table(const V2Statistics& s);
core::Result<V2Parameters> parse_v2_parameters(const CodecTable& t);
core::Result<V2ComponentTable> parse_v2_components(const CodecTable& t);
core::Result<V2Statistics> parse_v2_statistics(const CodecTable& t);

/// Tables files (`signts train -o FILE`), docs/format/v2.md §5: magic 'SGTB',
/// version, tables, crc32. Errors: Truncated, BadMagic, UnsupportedVersion,
/// BadCount, CrcMismatch (offsets in the file); Io for the file itself.
std::vector<std::uint8_t> serialize_tables_file(const std::vector<CodecTable>& tables);
core::Result<std::vector<CodecTable>> parse_tables_file(core::ByteSpan bytes);
core::Result<void> write_tables_file(const std::string& path, const std::vector<CodecTable>& tables);
core::Result<std::vector<CodecTable>> read_tables_file(const std::string& path);

/// What a v2/v3 stream header says about its tables (`signts info` formats it).
struct V2TablesSummary {
  bool trained = false;  ///< header_flags kHeaderTablesTrained
  V2Parameters parameters;
  std::array<std::size_t, kGroupCount> transmitted{};  ///< per group
  std::array<std::size_t, kGroupCount> components{};   ///< 4 x bones per group
};
/// Errors: NotFound (a table is missing), and the table parsers' errors.
core::Result<V2TablesSummary> summarize_tables(const StreamHeader& header);

}  // namespace signts::codec
