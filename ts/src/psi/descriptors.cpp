// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>

#include "signts/ts/psi_tables.hpp"

namespace signts::ts {

const PmtStream* PmtTable::find_stream(std::uint16_t pid) const {
  for (const PmtStream& es : streams)
    if (es.pid == pid) return &es;
  return nullptr;
}

Descriptor make_registration_descriptor(std::uint32_t id) {
  // registration_descriptor, §2.6.8: format_identifier 32 bits
  return Descriptor{kRegistrationTag,
                    {static_cast<std::uint8_t>(id >> 24), static_cast<std::uint8_t>(id >> 16),
                     static_cast<std::uint8_t>(id >> 8), static_cast<std::uint8_t>(id)}};
}

Descriptor make_max_bitrate_descriptor(double bitrate_bps) {
  // maximum_bitrate_descriptor, §2.6.26: reserved '11' 2, maximum_bitrate 22 (units of 50 bytes/s)
  const double units = std::ceil(std::max(0.0, bitrate_bps) / 400.0);
  const auto v = static_cast<std::uint32_t>(std::min(units, double{0x3FFFFF}));
  return Descriptor{kMaxBitrateTag,
                    {static_cast<std::uint8_t>(0xC0 | (v >> 16)), static_cast<std::uint8_t>(v >> 8),
                     static_cast<std::uint8_t>(v)}};
}

std::optional<std::uint32_t> registration_format(const std::vector<Descriptor>& list) {
  for (const Descriptor& d : list)
    if (d.tag == kRegistrationTag && d.data.size() >= 4)
      return (std::uint32_t{d.data[0]} << 24) | (std::uint32_t{d.data[1]} << 16) |
             (std::uint32_t{d.data[2]} << 8) | d.data[3];
  return std::nullopt;
}

std::optional<double> max_bitrate_bps(const std::vector<Descriptor>& list) {
  for (const Descriptor& d : list)
    if (d.tag == kMaxBitrateTag && d.data.size() >= 3)
      return 400.0 * static_cast<double>(((d.data[0] & 0x3F) << 16) | (d.data[1] << 8) | d.data[2]);
  return std::nullopt;
}

namespace {
bool has_tag(const PmtStream& es, std::initializer_list<std::uint8_t> tags) {
  return std::any_of(es.descriptors.begin(), es.descriptors.end(), [&](const Descriptor& d) {
    return std::find(tags.begin(), tags.end(), d.tag) != tags.end();
  });
}

constexpr std::uint32_t fourcc(const char (&s)[5]) {
  return (std::uint32_t(std::uint8_t(s[0])) << 24) | (std::uint32_t(std::uint8_t(s[1])) << 16) |
         (std::uint32_t(std::uint8_t(s[2])) << 8) | std::uint32_t(std::uint8_t(s[3]));
}

// stream_type 0x06 is a container: DVB descriptors (EN 300 468) say what is inside.
StreamKind classify_private_pes(const PmtStream& es) {
  if (has_tag(es, {0x6A, 0x7A, 0x7B, 0x7C, 0x7F})) return StreamKind::Audio;  // AC-3, E-AC-3, DTS, AAC, ext
  if (has_tag(es, {0x56, 0x59, 0x46})) return StreamKind::Subtitle;           // teletext, subtitling, VBI
  const auto reg = registration_format(es.descriptors);
  if (reg == fourcc("AC-3") || reg == fourcc("EAC3") || reg == fourcc("Opus") || reg == fourcc("DTS1") ||
      reg == fourcc("DTS2") || reg == fourcc("DTS3") || reg == fourcc("BSSD"))
    return StreamKind::Audio;
  if (reg == fourcc("HEVC")) return StreamKind::Video;
  return StreamKind::Data;
}
}  // namespace

StreamKind classify_stream(const PmtStream& es) {
  if (registration_format(es.descriptors) == kMotionFormatId) return StreamKind::Motion;
  switch (es.stream_type) {
    case 0x01:
    case 0x02:
    case 0x10:
    case 0x1B:
    case 0x1F:
    case 0x20:
    case 0x24:
    case 0x25:
    case 0x33:
    case 0x42:
    case 0xD1:
    case 0xEA:
      return StreamKind::Video;
    case 0x03:
    case 0x04:
    case 0x0F:
    case 0x11:
    case 0x1C:
    case 0x2D:
    case 0x2E:
    case 0x81:
    case 0x82:
    case 0x83:
    case 0x84:
    case 0x85:
    case 0x87:
      return StreamKind::Audio;
    case 0x06:
      return classify_private_pes(es);
    case 0x05:
    case 0x0A:
    case 0x0B:
    case 0x0C:
    case 0x0D:
    case 0x13:
    case 0x15:
    case 0x16:
    case 0x86:
      return StreamKind::Data;
    default:
      return StreamKind::Other;
  }
}

std::string_view to_string(StreamKind kind) {
  switch (kind) {
    case StreamKind::Video:
      return "video";
    case StreamKind::Audio:
      return "audio";
    case StreamKind::Subtitle:
      return "subtitle";
    case StreamKind::Data:
      return "data";
    case StreamKind::Motion:
      return "motion";
    case StreamKind::Other:
      return "other";
  }
  return "other";
}

}  // namespace signts::ts
