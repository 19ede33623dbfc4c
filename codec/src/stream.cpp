// SPDX-License-Identifier: MIT
// Stream header and unit syntax: docs/format/stream.md. The writer and the
// reader of each element sit side by side and follow the tables there.
#include "signts/codec/stream.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <string>

#include "signts/codec/version.hpp"
#include "signts/core/crc32.hpp"

namespace signts::codec {
namespace {
using core::ByteReader;
using core::Error;
using core::ErrorCode;
using core::Location;

Error at(ErrorCode c, std::size_t off, std::string what) {
  return Error(c, std::move(what), Location::at_byte(off));
}

}  // namespace

std::string codec_name(CodecId id) { return "v" + std::to_string(static_cast<int>(id)); }

std::optional<CodecId> parse_codec_id(const std::string& name) {
  if (name == "v1") return CodecId::V1;
  if (name == "v2") return CodecId::V2;
  if (name == "v3") return CodecId::V3;
  if (name == "v4") return CodecId::V4;
  return std::nullopt;
}

StreamHeader StreamHeader::for_clip(const Clip& clip, CodecId codec) {
  StreamHeader h;
  h.codec = codec;
  h.rate = clip.rate;
  for (const Bone& b : clip.skeleton.rest) {
    h.lengths.push_back(b.length);
    h.positions.push_back(b.position);
  }
  return h;
}

const CodecTable* StreamHeader::table(std::uint8_t tag) const {
  for (const auto& t : tables)
    if (t.tag == tag) return &t;
  return nullptr;
}

namespace {
// The four constants of a bone that skeleton_delta() can carry: length, position x, y, z.
std::array<float, 4> constants(float length, const glm::vec3& p) { return {length, p.x, p.y, p.z}; }
bool same_bits(float a, float b) {
  return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}
}  // namespace

// skeleton_delta()                              docs/format/stream.md §3.1
//   delta_count 8, { bone_index 8, delta_mask 8, delta_value[popcount(mask)] f32 } * delta_count
void append_skeleton_delta(std::vector<std::uint8_t>& out, const StreamHeader& h) {
  SIGNTS_ASSERT(h.lengths.size() == kBoneCount && h.positions.size() == kBoneCount, "78 bone constants");
  const Skeleton& std_skel = Skeleton::standard();
  std::vector<std::uint8_t> entries;
  std::size_t count = 0;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    const auto want = constants(h.lengths[b], h.positions[b]);
    const auto def = constants(std_skel.rest[b].length, std_skel.rest[b].position);
    std::uint8_t mask = 0;
    for (std::size_t i = 0; i < 4; ++i)
      if (!same_bits(want[i], def[i])) mask = static_cast<std::uint8_t>(mask | (1u << i));
    if (mask == 0) continue;
    ++count;
    core::put_u8(entries, static_cast<std::uint8_t>(b));
    core::put_u8(entries, mask);
    for (std::size_t i = 0; i < 4; ++i)
      if (mask & (1u << i)) core::put_f32(entries, want[i]);
  }
  core::put_u8(out, static_cast<std::uint8_t>(count));
  out.insert(out.end(), entries.begin(), entries.end());
}

// stream_header()                               docs/format/stream.md §3
//   magic 'SGNT' 32, format_version 8, codec_id 8, header_flags 8,
//   fps_num 16, fps_den 16, frames_per_au 8, skeleton_id 8, bone_count 8,
//   bone_length[bone_count] f32, bone_position[bone_count] 3 x f32,
//   table_count 8, { table_tag 8, table_length 16, table_data } * table_count,
//   crc32 32
std::vector<std::uint8_t> write_stream_header(const StreamHeader& h) {
  SIGNTS_ASSERT(h.lengths.size() == h.positions.size() && h.lengths.size() <= 255, "bone constants");
  std::vector<std::uint8_t> b;
  core::put_tag(b, kStreamMagic);
  core::put_u8(b, h.format_version);
  core::put_u8(b, static_cast<std::uint8_t>(h.codec));
  core::put_u8(b, h.flags);
  core::put_u16(b, static_cast<std::uint16_t>(h.rate.num));
  core::put_u16(b, static_cast<std::uint16_t>(h.rate.den));
  core::put_u8(b, h.frames_per_au);
  core::put_u8(b, h.skeleton_id);
  if (h.codec == CodecId::V4) {
    append_skeleton_delta(b, h);
  } else {
    core::put_u8(b, static_cast<std::uint8_t>(h.lengths.size()));
    for (float l : h.lengths) core::put_f32(b, l);
    for (const auto& p : h.positions) {
      core::put_f32(b, p.x);
      core::put_f32(b, p.y);
      core::put_f32(b, p.z);
    }
  }
  append_table_list(b, h.tables);
  core::put_u32(b, core::crc32_mpeg2(b));
  return b;
}

void append_table_list(std::vector<std::uint8_t>& out, const std::vector<CodecTable>& tables) {
  SIGNTS_ASSERT(tables.size() <= 255, "table count");
  core::put_u8(out, static_cast<std::uint8_t>(tables.size()));
  for (const auto& t : tables) {
    SIGNTS_ASSERT(t.data.size() <= 0xFFFF, "table too large");
    core::put_u8(out, t.tag);
    core::put_u16(out, static_cast<std::uint16_t>(t.data.size()));
    out.insert(out.end(), t.data.begin(), t.data.end());
  }
}

namespace {
core::Result<void> parse_fixed_part(ByteReader& r, StreamHeader& h) {
  const auto magic = r.bytes(4);
  if (r.error()) return at(ErrorCode::Truncated, r.position(), "stream header ends inside the magic");
  if (std::string(magic.begin(), magic.end()) != kStreamMagic)
    return at(ErrorCode::BadMagic, 0, "not a signts stream header (magic is not 'SGNT')");
  h.format_version = r.u8();
  if (!r.error() && h.format_version != kStreamFormatVersion)
    return at(
        ErrorCode::UnsupportedVersion, 4,
        "unsupported stream format version " + std::to_string(h.format_version) + " (this decoder knows 1)");
  const std::uint8_t codec = r.u8();
  h.flags = r.u8();
  h.rate.num = r.u16();
  h.rate.den = r.u16();
  h.frames_per_au = r.u8();
  h.skeleton_id = r.u8();
  if (r.error()) return at(ErrorCode::Truncated, r.position(), "stream header ends inside its fixed fields");
  if (codec < 1 || codec > 4) return at(ErrorCode::BadValue, 5, "unknown codec_id " + std::to_string(codec));
  h.codec = static_cast<CodecId>(codec);
  if (!h.rate.valid() || h.rate.fps() > 1000)
    return at(
        ErrorCode::BadValue, 7,
        "frame rate " + std::to_string(h.rate.num) + "/" + std::to_string(h.rate.den) + " is not valid");
  if (h.frames_per_au == 0 || h.frames_per_au > 64)
    return at(ErrorCode::BadValue, 11, "frames_per_au must be 1..64");
  if (h.skeleton_id != 1)
    return at(ErrorCode::BadValue, 12, "unknown skeleton_id " + std::to_string(h.skeleton_id));
  return {};
}

core::Result<void> parse_bones(ByteReader& r, StreamHeader& h) {
  const std::size_t count_at = r.position();
  const std::uint8_t n = r.u8();
  if (r.error()) return at(ErrorCode::Truncated, count_at, "stream header ends before bone_count");
  if (n != kBoneCount)
    return at(ErrorCode::BadCount, count_at, "bone_count is " + std::to_string(n) + ", expected 78");
  h.lengths.resize(n);
  h.positions.resize(n);
  for (auto& l : h.lengths) l = r.f32();
  for (auto& p : h.positions) p = {r.f32(), r.f32(), r.f32()};
  if (r.error())
    return at(ErrorCode::Truncated, r.position(), "stream header ends inside the bone constants");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(h.lengths[i]) || h.lengths[i] < 0 ||
        !std::isfinite(h.positions[i].x + h.positions[i].y + h.positions[i].z))
      return at(ErrorCode::BadValue, count_at + 1 + 4 * i,
                "bone " + std::to_string(i) + " has a non-finite or negative constant");
  return {};
}

core::Result<void> parse_skeleton_delta(ByteReader& r, StreamHeader& h) {
  const Skeleton& std_skel = Skeleton::standard();
  for (const Bone& b : std_skel.rest) {
    h.lengths.push_back(b.length);
    h.positions.push_back(b.position);
  }
  const std::size_t count_at = r.position();
  const std::uint8_t n = r.u8();
  if (r.error()) return at(ErrorCode::Truncated, count_at, "stream header ends before delta_count");
  if (n > kBoneCount)
    return at(ErrorCode::BadCount, count_at, "delta_count is " + std::to_string(n) + ", at most 78");
  int last = -1;
  for (std::uint8_t i = 0; i < n; ++i) {
    const std::size_t entry_at = r.position();
    const std::uint8_t bone = r.u8();
    const std::uint8_t mask = r.u8();
    if (r.error())
      return at(ErrorCode::Truncated, entry_at,
                "stream header ends inside skeleton delta " + std::to_string(i));
    if (bone >= kBoneCount || static_cast<int>(bone) <= last)
      return at(ErrorCode::BadValue, entry_at,
                "skeleton delta " + std::to_string(i) + ": bone_index " + std::to_string(bone) +
                    " is out of order or past 77");
    if (mask == 0 || (mask & 0xF0) != 0)
      return at(
          ErrorCode::BadValue, entry_at + 1,
          "skeleton delta " + std::to_string(i) + ": delta_mask " + std::to_string(mask) + " is not 1..15");
    last = bone;
    float v[4] = {h.lengths[bone], h.positions[bone].x, h.positions[bone].y, h.positions[bone].z};
    for (std::size_t k = 0; k < 4; ++k)
      if (mask & (1u << k)) v[k] = r.f32();
    if (r.error())
      return at(ErrorCode::Truncated, entry_at + 2,
                "stream header ends inside skeleton delta " + std::to_string(i));
    if (!std::isfinite(v[0]) || v[0] < 0 || !std::isfinite(v[1] + v[2] + v[3]))
      return at(ErrorCode::BadValue, entry_at + 2,
                "bone " + std::to_string(bone) + " has a non-finite or negative constant");
    h.lengths[bone] = v[0];
    h.positions[bone] = {v[1], v[2], v[3]};
  }
  return {};
}

core::Result<void> parse_tables(ByteReader& r, StreamHeader& h) {
  const std::size_t count_at = r.position();
  const std::uint8_t n = r.u8();
  if (r.error()) return at(ErrorCode::Truncated, count_at, "stream header ends before table_count");
  for (std::uint8_t i = 0; i < n; ++i) {
    const std::size_t table_at = r.position();
    CodecTable t;
    t.tag = r.u8();
    const std::uint16_t len = r.u16();
    if (r.error())
      return at(ErrorCode::Truncated, table_at, "stream header ends inside table " + std::to_string(i));
    if (len > r.remaining())
      return at(ErrorCode::BadCount, table_at + 1,
                "table " + std::to_string(i) + " length " + std::to_string(len) + " runs past the header");
    const auto data = r.bytes(len);
    t.data.assign(data.begin(), data.end());
    h.tables.push_back(std::move(t));
  }
  return {};
}
}  // namespace

core::Result<StreamHeader> parse_stream_header(core::ByteSpan payload) {
  ByteReader r(payload);
  StreamHeader h;
  SIGNTS_RETURN_IF_ERROR(parse_fixed_part(r, h));
  if (h.codec == CodecId::V4)
    SIGNTS_RETURN_IF_ERROR(parse_skeleton_delta(r, h));
  else
    SIGNTS_RETURN_IF_ERROR(parse_bones(r, h));
  SIGNTS_RETURN_IF_ERROR(parse_tables(r, h));
  const std::size_t crc_at = r.position();
  const std::uint32_t crc = r.u32();
  if (r.error()) return at(ErrorCode::Truncated, crc_at, "stream header ends inside crc32");
  if (r.remaining() != 0)
    return at(ErrorCode::BadCount, r.position(),
              std::to_string(r.remaining()) + " unexpected bytes after crc32");
  const std::uint32_t want = core::crc32_mpeg2(payload.first(crc_at));
  if (crc != want) return at(ErrorCode::CrcMismatch, crc_at, "stream header crc32 mismatch");
  return h;
}

void append_unit(std::vector<std::uint8_t>& out, UnitType type, core::ByteSpan payload) {
  SIGNTS_ASSERT(payload.size() <= kMaxUnitPayload, "unit payload too large");
  core::put_u8(out, static_cast<std::uint8_t>(type));
  core::put_u16(out, static_cast<std::uint16_t>(payload.size()));
  out.insert(out.end(), payload.begin(), payload.end());
}

// unit()                                        docs/format/stream.md §2
//   unit_type 8, unit_length 16, unit_payload[unit_length]
core::Result<std::vector<Unit>> split_units(core::ByteSpan data) {
  std::vector<Unit> units;
  std::size_t off = 0;
  while (off < data.size()) {
    if (data.size() - off < kUnitHeaderSize) return at(ErrorCode::Truncated, off, "unit header cut short");
    const std::uint8_t type = data[off];
    const std::size_t len = (static_cast<std::size_t>(data[off + 1]) << 8) | data[off + 2];
    if (type != 1 && type != 2)
      return at(ErrorCode::BadValue, off, "unknown unit_type " + std::to_string(type));
    if (len > data.size() - off - kUnitHeaderSize)
      return at(ErrorCode::Truncated, off,
                "unit of " + std::to_string(len) + " bytes runs past the end of the data");
    units.push_back(Unit{static_cast<UnitType>(type), data.subspan(off + kUnitHeaderSize, len), off});
    off += kUnitHeaderSize + len;
  }
  return units;
}

}  // namespace signts::codec
