// SPDX-License-Identifier: MIT
// v2 table syntax (docs/format/v2.md §4) and tables files (§5). The writer and
// the reader of each table sit side by side under a copy of its syntax table.
#include "signts/codec/v2_tables.hpp"

#include <cmath>
#include <string>

#include "signts/codec/quantize.hpp"
#include "signts/core/crc32.hpp"
#include "signts/core/file.hpp"
#include "v1/v1_frame.hpp"

namespace signts::codec {
namespace {
using core::ByteReader;
using core::Error;
using core::ErrorCode;
using core::Location;

inline constexpr std::uint8_t kTableVersion = 1;
inline constexpr char kTablesFileMagic[5] = "SGTB";
inline constexpr std::uint8_t kTablesFileVersion = 1;

Error at(ErrorCode c, std::size_t off, std::string what) {
  return Error(c, std::move(what), Location::at_byte(off));
}

core::Result<void> check_version(ByteReader& r, const char* table) {
  const std::uint8_t v = r.u8();
  if (r.error()) return at(ErrorCode::Truncated, 0, std::string(table) + " is empty");
  if (v != kTableVersion)
    return at(ErrorCode::UnsupportedVersion, 0,
              std::string(table) + " version " + std::to_string(v) + " (this decoder knows 1)");
  return {};
}

core::Result<void> check_bone_count(ByteReader& r, const char* table) {
  const std::size_t off = r.position();
  const std::uint8_t n = r.u8();
  if (r.error()) return at(ErrorCode::Truncated, off, std::string(table) + " ends before bone_count");
  if (n != kBoneCount)
    return at(ErrorCode::BadCount, off,
              std::string(table) + " bone_count is " + std::to_string(n) + ", expected 78");
  return {};
}

core::Result<void> check_end(const ByteReader& r, const char* table) {
  if (r.error()) return at(ErrorCode::Truncated, r.position(), std::string(table) + " is cut short");
  if (r.remaining() != 0)
    return at(ErrorCode::BadCount, r.position(),
              std::to_string(r.remaining()) + " unexpected bytes after " + table);
  return {};
}

core::Result<DefaultSource> read_default_source(ByteReader& r) {
  const std::size_t off = r.position();
  const std::uint8_t s = r.u8();
  if (r.error()) return at(ErrorCode::Truncated, off, "table ends before default_source");
  if (s > 1) return at(ErrorCode::BadValue, off, "default_source " + std::to_string(s) + " is reserved");
  return static_cast<DefaultSource>(s);
}

core::Result<std::uint16_t> read_default_code(ByteReader& r, std::size_t bone) {
  const std::size_t off = r.position();
  const std::uint16_t code = r.u16();
  if (!r.error() && code > quat_max_code(v1::quat_bits(bone)))
    return at(ErrorCode::BadValue, off,
              "bone " + std::to_string(bone) + ": default_code " + std::to_string(code) +
                  " is above the largest legal code " + std::to_string(quat_max_code(v1::quat_bits(bone))));
  return code;
}

bool is_zero_code(std::uint16_t code, std::size_t bone) { return code == quat_scale(v1::quat_bits(bone)); }
}  // namespace

std::string default_source_name(DefaultSource s) { return s == DefaultSource::Mean ? "mean" : "rest_pose"; }

core::Result<DefaultSource> parse_default_source(const std::string& name) {
  if (name == "rest_pose" || name == "rest") return DefaultSource::RestPose;
  if (name == "mean") return DefaultSource::Mean;
  return Error(ErrorCode::InvalidArgument,
               "default source must be 'rest_pose' or 'mean', not '" + name + "'");
}

std::size_t V2ComponentTable::transmitted_count(Group g) const {
  const GroupRange r = group_range(g);
  std::size_t n = 0;
  for (std::size_t b = r.first; b < r.first + r.count; ++b)
    for (bool t : transmitted[b]) n += t ? 1 : 0;
  return n;
}

std::size_t V2ComponentTable::transmitted_count() const {
  std::size_t n = 0;
  for (std::size_t g = 0; g < kGroupCount; ++g) n += transmitted_count(static_cast<Group>(g));
  return n;
}

// v2_parameters() {                             docs/format/v2.md §4.1, tag 0x20
//   table_version     8   = 1
//   stddev_threshold  32  IEEE 754 binary32, big-endian, in [0, 1]
//   zero_interval     32  binary32, in [0, 1)
//   one_interval      32  binary32, in (zero_interval, 1]
//   default_source    8   0 = rest pose, 1 = mean
// }
CodecTable make_table(const V2Parameters& p) {
  CodecTable t{kTableV2Parameters, {}};
  core::put_u8(t.data, kTableVersion);
  core::put_f32(t.data, p.stddev_threshold);
  core::put_f32(t.data, p.zero_interval);
  core::put_f32(t.data, p.one_interval);
  core::put_u8(t.data, static_cast<std::uint8_t>(p.defaults));
  return t;
}

core::Result<V2Parameters> parse_v2_parameters(const CodecTable& t) {
  ByteReader r(t.data);
  SIGNTS_RETURN_IF_ERROR(check_version(r, "v2_parameters"));
  V2Parameters p;
  p.stddev_threshold = r.f32();
  p.zero_interval = r.f32();
  p.one_interval = r.f32();
  if (r.error()) return at(ErrorCode::Truncated, r.position(), "v2_parameters ends inside the intervals");
  if (!(p.stddev_threshold >= 0 && p.stddev_threshold <= 1))
    return at(ErrorCode::BadValue, 1, "stddev_threshold is not in [0, 1]");
  if (!(p.zero_interval >= 0 && p.zero_interval < 1))
    return at(ErrorCode::BadValue, 5, "zero_interval is not in [0, 1)");
  if (!(p.one_interval > p.zero_interval && p.one_interval <= 1))
    return at(ErrorCode::BadValue, 9, "one_interval is not in (zero_interval, 1]");
  SIGNTS_ASSIGN_OR_RETURN(p.defaults, read_default_source(r));
  SIGNTS_RETURN_IF_ERROR(check_end(r, "v2_parameters"));
  return p;
}

// v2_components() {                             docs/format/v2.md §4.2, tag 0x21
//   table_version  8  = 1
//   bone_count     8  = 78
//   for (b = 0; b < bone_count; b++) {
//     reserved        4  = 0
//     transmitted[4]  1 each, qx qy qz qw (MSB first)
//     for (c = 0; c < 4; c++)
//       if (!transmitted[c]) default_code 16   // v1 code, <= 2^(quat_bits(b)) - 2
//   }
// }
CodecTable make_table(const V2ComponentTable& table) {
  CodecTable t{kTableV2Components, {}};
  core::put_u8(t.data, kTableVersion);
  core::put_u8(t.data, static_cast<std::uint8_t>(kBoneCount));
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    std::uint8_t mask = 0;
    for (std::size_t c = 0; c < 4; ++c)
      mask = static_cast<std::uint8_t>(mask | (table.transmitted[b][c] ? 8u >> c : 0u));
    core::put_u8(t.data, mask);
    for (std::size_t c = 0; c < 4; ++c)
      if (!table.transmitted[b][c]) core::put_u16(t.data, table.default_code[b][c]);
  }
  return t;
}

core::Result<V2ComponentTable> parse_v2_components(const CodecTable& t) {
  ByteReader r(t.data);
  SIGNTS_RETURN_IF_ERROR(check_version(r, "v2_components"));
  SIGNTS_RETURN_IF_ERROR(check_bone_count(r, "v2_components"));
  V2ComponentTable table;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const std::size_t bone_at = r.position();
    const std::uint8_t mask = r.u8();
    if (r.error())
      return at(ErrorCode::Truncated, bone_at, "v2_components ends before bone " + std::to_string(b));
    if (mask & 0xF0)
      return at(ErrorCode::BadValue, bone_at, "bone " + std::to_string(b) + ": reserved bits are set");
    bool all_zero = mask == 0;
    for (std::size_t c = 0; c < 4; ++c) {
      table.transmitted[b][c] = (mask & (8u >> c)) != 0;
      table.default_code[b][c] = static_cast<std::uint16_t>(quat_scale(v1::quat_bits(b)));  // 0.0 when sent
      if (table.transmitted[b][c]) continue;
      SIGNTS_ASSIGN_OR_RETURN(table.default_code[b][c], read_default_code(r, b));
      all_zero = all_zero && is_zero_code(table.default_code[b][c], b);
    }
    if (r.error())
      return at(ErrorCode::Truncated, r.position(), "v2_components ends inside bone " + std::to_string(b));
    if (all_zero)
      return at(ErrorCode::BadValue, bone_at,
                "bone " + std::to_string(b) + ": no component sent and all defaults are 0");
  }
  SIGNTS_RETURN_IF_ERROR(check_end(r, "v2_components"));
  return table;
}

// v2_statistics() {                             docs/format/v2.md §4.3, tag 0x22 (tables files)
//   table_version   8   = 1
//   default_source  8   0 = rest pose, 1 = mean
//   frame_count     32
//   bone_count      8   = 78
//   for (b = 0; b < bone_count; b++)
//     for (c = 0; c < 4; c++) { stddev 32 (binary32, >= 0); default_code 16 }
// }
CodecTable make_table(const V2Statistics& s) {
  CodecTable t{kTableV2Statistics, {}};
  core::put_u8(t.data, kTableVersion);
  core::put_u8(t.data, static_cast<std::uint8_t>(s.defaults));
  core::put_u32(t.data, s.frames);
  core::put_u8(t.data, static_cast<std::uint8_t>(kBoneCount));
  for (std::size_t b = 0; b < kBoneCount; ++b)
    for (std::size_t c = 0; c < 4; ++c) {
      core::put_f32(t.data, s.stddev[b][c]);
      core::put_u16(t.data, s.default_code[b][c]);
    }
  return t;
}

core::Result<V2Statistics> parse_v2_statistics(const CodecTable& t) {
  ByteReader r(t.data);
  SIGNTS_RETURN_IF_ERROR(check_version(r, "v2_statistics"));
  V2Statistics s;
  SIGNTS_ASSIGN_OR_RETURN(s.defaults, read_default_source(r));
  s.frames = r.u32();
  SIGNTS_RETURN_IF_ERROR(check_bone_count(r, "v2_statistics"));
  for (std::size_t b = 0; b < kBoneCount; ++b)
    for (std::size_t c = 0; c < 4; ++c) {
      const std::size_t off = r.position();
      s.stddev[b][c] = r.f32();
      if (!r.error() && !(std::isfinite(s.stddev[b][c]) && s.stddev[b][c] >= 0))
        return at(ErrorCode::BadValue, off,
                  "bone " + std::to_string(b) + ": stddev is negative or not finite");
      SIGNTS_ASSIGN_OR_RETURN(s.default_code[b][c], read_default_code(r, b));
    }
  SIGNTS_RETURN_IF_ERROR(check_end(r, "v2_statistics"));
  return s;
}

// tables_file() {                               docs/format/v2.md §5
//   magic 'SGTB' 32, file_version 8 = 1, table_count 8,
//   { table_tag 8, table_length 16, table_data[table_length] } * table_count,
//   crc32 32                                    // CRC-32/MPEG-2 of all bytes before it
// }
std::vector<std::uint8_t> serialize_tables_file(const std::vector<CodecTable>& tables) {
  std::vector<std::uint8_t> b;
  core::put_tag(b, kTablesFileMagic);
  core::put_u8(b, kTablesFileVersion);
  append_table_list(b, tables);
  core::put_u32(b, core::crc32_mpeg2(b));
  return b;
}

core::Result<std::vector<CodecTable>> parse_tables_file(core::ByteSpan bytes) {
  ByteReader r(bytes);
  const auto magic = r.bytes(4);
  if (r.error()) return at(ErrorCode::Truncated, 0, "tables file is shorter than its magic");
  if (std::string(magic.begin(), magic.end()) != kTablesFileMagic)
    return at(ErrorCode::BadMagic, 0, "not a signts tables file (magic is not 'SGTB')");
  const std::uint8_t version = r.u8();
  const std::uint8_t count = r.u8();
  if (r.error()) return at(ErrorCode::Truncated, r.position(), "tables file ends inside its fixed fields");
  if (version != kTablesFileVersion)
    return at(ErrorCode::UnsupportedVersion, 4,
              "tables file version " + std::to_string(version) + " (this reader knows 1)");
  std::vector<CodecTable> tables;
  for (std::uint8_t i = 0; i < count; ++i) {
    const std::size_t table_at = r.position();
    CodecTable t{r.u8(), {}};
    const std::uint16_t len = r.u16();
    if (r.error())
      return at(ErrorCode::Truncated, table_at, "tables file ends inside table " + std::to_string(i));
    const auto data = r.bytes(len);
    if (r.error())
      return at(ErrorCode::BadCount, table_at + 1,
                "table " + std::to_string(i) + " runs past the end of the file");
    t.data.assign(data.begin(), data.end());
    tables.push_back(std::move(t));
  }
  const std::size_t crc_at = r.position();
  const std::uint32_t crc = r.u32();
  if (r.error()) return at(ErrorCode::Truncated, crc_at, "tables file ends inside crc32");
  if (r.remaining() != 0) return at(ErrorCode::BadCount, r.position(), "unexpected bytes after crc32");
  if (crc != core::crc32_mpeg2(bytes.first(crc_at)))
    return at(ErrorCode::CrcMismatch, crc_at, "tables file crc32 mismatch");
  return tables;
}

core::Result<void> write_tables_file(const std::string& path, const std::vector<CodecTable>& tables) {
  return core::write_file_atomic(path, serialize_tables_file(tables));
}

core::Result<std::vector<CodecTable>> read_tables_file(const std::string& path) {
  SIGNTS_ASSIGN_OR_RETURN(const auto bytes, core::read_file(path));
  auto tables = parse_tables_file(bytes);
  if (!tables) return tables.error().in_file(path);
  return tables;
}

}  // namespace signts::codec
