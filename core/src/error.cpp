// SPDX-License-Identifier: MIT
#include "signts/core/error.hpp"

#include <string>

namespace signts::core {

std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::Ok:
      return "ok";
    case ErrorCode::Io:
      return "io";
    case ErrorCode::InvalidArgument:
      return "invalid_argument";
    case ErrorCode::InvalidConfig:
      return "invalid_config";
    case ErrorCode::Unsupported:
      return "unsupported";
    case ErrorCode::Truncated:
      return "truncated";
    case ErrorCode::BadMagic:
      return "bad_magic";
    case ErrorCode::UnsupportedVersion:
      return "unsupported_version";
    case ErrorCode::BadCount:
      return "bad_count";
    case ErrorCode::BadValue:
      return "bad_value";
    case ErrorCode::CrcMismatch:
      return "crc_mismatch";
    case ErrorCode::Syntax:
      return "syntax";
    case ErrorCode::CorruptPrefixCode:
      return "corrupt_prefix_code";
    case ErrorCode::BadMatch:
      return "bad_match";
    case ErrorCode::BadSyncByte:
      return "bad_sync_byte";
    case ErrorCode::BadAdaptationField:
      return "bad_adaptation_field";
    case ErrorCode::BadSection:
      return "bad_section";
    case ErrorCode::BadPes:
      return "bad_pes";
    case ErrorCode::NotFound:
      return "not_found";
    case ErrorCode::NoRoom:
      return "no_room";
    case ErrorCode::PidInUse:
      return "pid_in_use";
    case ErrorCode::NotTransportStream:
      return "not_transport_stream";
    case ErrorCode::NoPcr:
      return "no_pcr";
    case ErrorCode::SectionTooLong:
      return "section_too_long";
    case ErrorCode::ContinuityError:
      return "continuity_error";
    case ErrorCode::Timing:
      return "timing";
  }
  return "unknown";
}

std::string Error::message() const {
  std::string out = file;
  if (where.line != 0) {
    out.append(":").append(std::to_string(where.line));
    if (where.column != 0) out.append(":").append(std::to_string(where.column));
  }
  if (!out.empty()) out.append(": ");
  if (where.packet_index != Location::kUnset) {
    out.append("packet ").append(std::to_string(where.packet_index));
    if (where.byte_offset != Location::kUnset)
      out.append(" (byte ").append(std::to_string(where.byte_offset)).append(")");
    out.append(": ");
  } else if (where.byte_offset != Location::kUnset) {
    out.append("byte ").append(std::to_string(where.byte_offset)).append(": ");
  }
  out.append(detail);
  return out;
}

Error Error::in_file(std::string_view path) const {
  Error e = *this;
  if (e.file.empty()) e.file = std::string(path);
  return e;
}

}  // namespace signts::core
