// SPDX-License-Identifier: MIT
#include "signts/render/frame_sink.hpp"

#include <charconv>

#include "png_sinks.hpp"
#include "video_sink.hpp"

namespace signts::render {
namespace {

using core::Error;
using core::ErrorCode;

bool ends_with_png(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png";
}

/// One parsed "%[0][width]d" conversion.
struct Conversion {
  std::size_t begin = 0, end = 0;  // [begin, end) in the pattern
  bool zero_pad = false;
  int width = 0;
};

/// Finds the single integer conversion; '%%' is a literal '%'.
core::Result<Conversion> find_conversion(const std::string& pattern) {
  std::optional<Conversion> found;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') continue;
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      ++i;
      continue;
    }
    Conversion c{i, i + 1, false, 0};
    if (c.end < pattern.size() && pattern[c.end] == '0') {
      c.zero_pad = true;
      ++c.end;
    }
    while (c.end < pattern.size() && pattern[c.end] >= '0' && pattern[c.end] <= '9' && c.width < 100)
      c.width = c.width * 10 + (pattern[c.end++] - '0');
    if (c.end >= pattern.size() || pattern[c.end] != 'd' || c.width > 20)
      return Error(ErrorCode::InvalidArgument,
                   "frame pattern: only %d, %Nd or %0Nd (N <= 20) and %% are allowed");
    if (found) return Error(ErrorCode::InvalidArgument, "frame pattern: more than one %d");
    ++c.end;
    found = c;
    i = c.end - 1;
  }
  if (!found) return Error(ErrorCode::InvalidArgument, "frame pattern has no %d");
  return *found;
}

std::string unescape(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    out += s[i];
    if (s[i] == '%' && i + 1 < s.size() && s[i + 1] == '%') ++i;
  }
  return out;
}

bool has_conversion(const std::string& path) {
  for (std::size_t i = 0; i < path.size(); ++i)
    if (path[i] == '%') {
      if (i + 1 < path.size() && path[i + 1] == '%') {
        ++i;
        continue;
      }
      return true;
    }
  return false;
}

}  // namespace

SinkKind sink_kind(const std::string& path) {
  if (has_conversion(path)) return SinkKind::PngSequence;
  return ends_with_png(path) ? SinkKind::SinglePng : SinkKind::Video;
}

SinkKind sink_kind(const std::string& path, const std::string& format) {
  if (format.empty()) return sink_kind(path);
  if (format != "png") return SinkKind::Video;
  return has_conversion(path) ? SinkKind::PngSequence : SinkKind::SinglePng;
}

core::Result<std::string> format_frame_path(const std::string& pattern, std::uint64_t number) {
  SIGNTS_ASSIGN_OR_RETURN(const Conversion c, find_conversion(pattern));
  char digits[24];
  auto [end, ec] = std::to_chars(digits, digits + sizeof digits, number);
  (void)ec;  // 24 chars always hold a uint64
  std::string num(digits, end);
  if (static_cast<int>(num.size()) < c.width)
    num.insert(0, static_cast<std::size_t>(c.width) - num.size(), c.zero_pad ? '0' : ' ');
  return unescape(std::string_view(pattern).substr(0, c.begin)) + num +
         unescape(std::string_view(pattern).substr(c.end));
}

core::Result<std::unique_ptr<FrameSink>> open_frame_sink(const std::string& path,
                                                         const SinkOptions& options) {
  if (path.empty() || (path == "-" && options.format.empty()))
    return Error(ErrorCode::InvalidArgument, "the output must be a file name (or give a format for '-')");
  if (!options.rate.valid()) return Error(ErrorCode::InvalidArgument, "frame rate must be positive");
  if (options.crf < 0 || options.crf > 51) return Error(ErrorCode::InvalidArgument, "crf must be 0..51");
  switch (sink_kind(path, options.format)) {
    case SinkKind::PngSequence: {
      if (!ends_with_png(path) && options.format.empty())
        return Error(ErrorCode::InvalidArgument, "frame sequences are PNG: end the pattern in .png");
      SIGNTS_RETURN_IF_ERROR(format_frame_path(path, 0));
      return std::unique_ptr<FrameSink>(
          std::make_unique<PngSequenceSink>(path, options.first_number, options.rate.fps()));
    }
    case SinkKind::SinglePng:
      return std::unique_ptr<FrameSink>(std::make_unique<SinglePngSink>(path));
    case SinkKind::Video:
      break;
  }
  SIGNTS_RETURN_IF_ERROR(check_video_path(path, options.format));
  return make_video_sink(path, options);
}

}  // namespace signts::render
