// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace signts::core {

/// Kinds of failure. Values are stable (they may appear in JSON reports) and
/// never renumbered. Ranges: 1-99 general, 100-199 motion codec and files,
/// 200-299 transport stream. See docs/design/error-handling.md.
enum class ErrorCode : std::uint16_t {
  Ok = 0,
  Io = 1,                   ///< cannot open, read or write a file
  InvalidArgument = 2,      ///< a caller or user supplied value out of range
  InvalidConfig = 3,        ///< a configuration failed validate()
  Unsupported = 4,          ///< valid input using a feature we do not implement
  Truncated = 10,           ///< input ended inside a syntax element
  BadMagic = 11,            ///< file or unit does not start with the expected tag
  UnsupportedVersion = 12,  ///< known format, unknown version
  BadCount = 13,            ///< a count or length field is impossible
  BadValue = 14,            ///< a field holds a value outside its legal range
  CrcMismatch = 15,         ///< checksum does not match the data
  Syntax = 16,              ///< text file does not follow its grammar
  CorruptPrefixCode = 100,  ///< entropy-coded data does not decode
  BadMatch = 101,           ///< LZ match outside the window or past the group
  BadSyncByte = 200,        ///< TS packet does not start with 0x47
  BadAdaptationField = 201,
  BadSection = 202,
  BadPes = 203,
  NotFound = 204,  ///< programme, PID or stream not present
  NoRoom = 205,    ///< not enough capacity (null packets) to carry the data
  PidInUse = 206,
  NotTransportStream = 207,  ///< no run of TS sync bytes at a packet spacing we know
  NoPcr = 208,               ///< the clock reference needed for timing is absent or unusable
  SectionTooLong = 209,      ///< a PSI table would not fit one 1024-byte section
  ContinuityError = 210,     ///< continuity_counter jump without discontinuity_indicator
  Timing = 211,              ///< a timestamp cannot be met (PES after its PTS, PTS out of order)
};

/// Stable lower-case name of an error code ("truncated", "bad_magic", ...).
std::string_view to_string(ErrorCode code);

/// Where in the input an error was found. Zero/unset fields are not shown.
struct Location {
  std::uint64_t byte_offset = kUnset;   ///< byte offset from the start of the input
  std::uint64_t packet_index = kUnset;  ///< TS packet index (0-based)
  std::uint32_t line = 0;               ///< 1-based text line, 0 = unset
  std::uint32_t column = 0;             ///< 1-based text column, 0 = unset
  static constexpr std::uint64_t kUnset = ~std::uint64_t{0};

  static Location at_byte(std::uint64_t off) {
    Location l;
    l.byte_offset = off;
    return l;
  }
  static Location at_line(std::uint32_t line, std::uint32_t col = 0) {
    Location l;
    l.line = line;
    l.column = col;
    return l;
  }
  static Location at_packet(std::uint64_t index, std::uint64_t off) {
    Location l;
    l.packet_index = index;
    l.byte_offset = off;
    return l;
  }
  bool empty() const { return byte_offset == kUnset && packet_index == kUnset && line == 0; }
};

/// A failure caused by data or environment (never by a bug in our code).
struct Error {
  ErrorCode code = ErrorCode::Ok;
  std::string detail;  ///< human text, no trailing period, no file name
  Location where;
  std::string file;  ///< set by whoever knows the file name (usually the reader)
  int os_errno = 0;  ///< an Io error's errno (ENOENT, EACCES, ...), 0 when none is known

  Error() = default;
  Error(ErrorCode c, std::string d, Location w = {}) : code(c), detail(std::move(d)), where(w) {}

  /// "file:12:5: detail", "file: byte 1234: detail", "file: packet 7 (byte 1316): detail".
  std::string message() const;
  /// Returns a copy with `file` set if it was empty.
  Error in_file(std::string_view path) const;
};

}  // namespace signts::core
