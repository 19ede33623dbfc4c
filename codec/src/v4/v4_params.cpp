// SPDX-License-Identifier: MIT
// v4_parameters() table: docs/format/v4.md §2.2.
#include "signts/codec/v4_params.hpp"

#include <cstdio>

namespace signts::codec {
namespace {
using core::Error;
using core::ErrorCode;
using core::Location;
}  // namespace

// v4_parameters() {
//   max_error_um 16, key_interval 8, body_scale 8, face_scale 8, hand_scale 8,
//   face_position_scale 8, target_kbps_x10 16, v4_flags 8, v4_revision 8,
//   root_position_scale 8                                  (revision 3; 4 is the same table)
// }
CodecTable make_v4_table(const V4Parameters& p) {
  CodecTable t;
  t.tag = kTableV4Parameters;
  core::put_u16(t.data, p.max_error_um);
  core::put_u8(t.data, p.key_interval);
  core::put_u8(t.data, p.body_scale);
  core::put_u8(t.data, p.face_scale);
  core::put_u8(t.data, p.hand_scale);
  core::put_u8(t.data, p.face_position_scale);
  core::put_u16(t.data, p.target_kbps_x10);
  core::put_u8(t.data, p.flags);
  core::put_u8(t.data, p.revision);
  core::put_u8(t.data, p.root_position_scale);
  return t;
}

core::Result<V4Parameters> parse_v4_parameters(const CodecTable& t) {
  if (t.data.size() == kV4ParametersBytes - 2 || t.data.size() == kV4ParametersBytes - 1)
    return Error(ErrorCode::UnsupportedVersion,
                 "v4_parameters of " + std::to_string(t.data.size()) +
                     " bytes: a v4 stream of syntax revision " + std::to_string(t.data.size() - 9) +
                     ", not supported (revisions 3 and 4 are)",
                 Location::at_byte(0));
  if (t.data.size() != kV4ParametersBytes)
    return Error(ErrorCode::BadCount,
                 "v4_parameters is " + std::to_string(t.data.size()) + " bytes, expected 12",
                 Location::at_byte(0));
  core::ByteReader r(t.data);
  V4Parameters p;
  p.max_error_um = r.u16();
  p.key_interval = r.u8();
  p.body_scale = r.u8();
  p.face_scale = r.u8();
  p.hand_scale = r.u8();
  p.face_position_scale = r.u8();
  p.target_kbps_x10 = r.u16();
  p.flags = r.u8();
  p.revision = r.u8();
  p.root_position_scale = r.u8();
  if (p.revision < kV4OldestRevision || p.revision > kV4Revision)
    return Error(
        ErrorCode::UnsupportedVersion,
        "v4 syntax revision " + std::to_string(p.revision) + " is not supported (revisions 3 and 4 are)",
        Location::at_byte(10));
  if (p.max_error_um == 0) return Error(ErrorCode::BadValue, "v4 max_error_um is 0", Location::at_byte(0));
  if (p.key_interval == 0) return Error(ErrorCode::BadValue, "v4 key_interval is 0", Location::at_byte(2));
  if (p.body_scale == 0 || p.face_scale == 0 || p.hand_scale == 0 || p.face_position_scale == 0)
    return Error(ErrorCode::BadValue, "a v4 step scale is 0", Location::at_byte(3));
  if (p.root_position_scale == 0)
    return Error(ErrorCode::BadValue, "v4 root_position_scale is 0", Location::at_byte(11));
  if (p.flags != 0) return Error(ErrorCode::BadValue, "reserved v4_flags are set", Location::at_byte(9));
  return p;
}

core::Result<V4Parameters> v4_parameters(const StreamHeader& h) {
  const CodecTable* t = h.table(kTableV4Parameters);
  if (!t) return Error(ErrorCode::NotFound, "stream header lacks the v4_parameters (0x40) table");
  auto p = parse_v4_parameters(*t);
  if (!p) return Error(p.error().code, "v4_parameters: " + p.error().detail);
  return p;
}

std::string describe_v4_parameters(const V4Parameters& p) {
  char buf[200];
  std::snprintf(
      buf, sizeof buf,
      "v4 (revision %u): tolerance %.3f mm, key frame every %u frames, step scales body %u face %u hand %u "
      "face-position %u root-position %u (/32)%s",
      static_cast<unsigned>(p.revision), p.max_error_mm(), p.key_interval, p.body_scale, p.face_scale,
      p.hand_scale, p.face_position_scale, p.root_position_scale,
      p.target_kbps_x10
          ? (", rate target " + std::to_string(p.target_kbps()).substr(0, 6) + " kbit/s").c_str()
          : ", error-bounded");
  return buf;
}

}  // namespace signts::codec
