// SPDX-License-Identifier: MIT
// Codec factory and whole-stream helpers (.sgn files).
#include "signts/codec/codec.hpp"

#include <algorithm>
#include <cmath>

#include "signts/codec/v4_params.hpp"
#include "v1/v1_codec.hpp"
#include "v2/v2_codec.hpp"
#include "v3/v3_codec.hpp"
#include "v4/v4_codec.hpp"

namespace signts::codec {
namespace {
using core::Error;
using core::ErrorCode;
using core::Location;
}  // namespace

core::Result<void> EncoderConfig::validate() const {
  if (codec != CodecId::V1 && codec != CodecId::V2 && codec != CodecId::V3 && codec != CodecId::V4)
    return Error(ErrorCode::InvalidConfig, "unknown codec");
  if (!(max_error_mm >= 0.001f && max_error_mm <= 65.0f))
    return Error(ErrorCode::InvalidConfig, "max error must be in [0.001, 65] mm");
  if (!(target_kbps >= 0 && target_kbps <= 6500))
    return Error(ErrorCode::InvalidConfig, "rate target must be in (0, 6500] kbit/s");
  if (key_interval < 0 || key_interval > 255)
    return Error(ErrorCode::InvalidConfig, "key interval must be 1..255 frames");
  if (v4_revision != 0 && (v4_revision < kV4OldestRevision || v4_revision > kV4Revision))
    return Error(ErrorCode::InvalidConfig, "v4 syntax revision must be 3 or 4");
  if (!(stddev_threshold >= 0 && stddev_threshold <= 1))
    return Error(ErrorCode::InvalidConfig, "threshold must be in [0, 1]");
  if (!(zero_interval >= 0 && zero_interval < 1))
    return Error(ErrorCode::InvalidConfig, "zero interval must be in [0, 1)");
  if (!(one_interval > zero_interval && one_interval <= 1))
    return Error(ErrorCode::InvalidConfig, "one interval must be in (zero interval, 1]");
  return {};
}

core::Result<std::unique_ptr<Encoder>> create_encoder(const Clip& clip, const EncoderConfig& config) {
  SIGNTS_RETURN_IF_ERROR(config.validate());
  if (clip.skeleton.bones.size() != kBoneCount)
    return Error(ErrorCode::InvalidArgument, "the codecs need the 78-bone skeleton");
  StreamHeader h = StreamHeader::for_clip(clip, config.codec);
  switch (config.codec) {
    case CodecId::V1:
      return v1::make_encoder(std::move(h));
    case CodecId::V2:
      return v2::make_encoder(std::move(h), clip, config);
    case CodecId::V3:
      return v3::make_encoder(std::move(h), clip, config);
    case CodecId::V4:
      return v4::make_encoder(std::move(h), config);
    default:
      break;
  }
  return Error(ErrorCode::Unsupported,
               "codec " + codec_name(config.codec) + " is not available in this build");
}

core::Result<std::size_t> Decoder::check(core::ByteSpan au) {
  std::vector<Frame> frames;
  SIGNTS_RETURN_IF_ERROR(decode(au, frames));
  return frames.size();
}

core::Result<std::unique_ptr<Decoder>> create_decoder(const StreamHeader& header) {
  if (header.lengths.size() != kBoneCount || header.positions.size() != kBoneCount)
    return Error(ErrorCode::BadCount, "stream header does not hold 78 bone constants");
  switch (header.codec) {
    case CodecId::V1:
      if (header.frames_per_au != 1)
        return Error(ErrorCode::BadValue, "v1 streams carry one frame per access unit");
      return v1::make_decoder(header);
    case CodecId::V2:
      return v2::make_decoder(header);
    case CodecId::V3:
      return v3::make_decoder(header);
    case CodecId::V4:
      return v4::make_decoder(header);
    default:
      break;
  }
  return Error(ErrorCode::Unsupported,
               "codec " + codec_name(header.codec) + " is not available in this build");
}

std::size_t frames_in_access_unit(const StreamHeader& header, core::ByteSpan au) {
  if (header.codec == CodecId::V3)
    return au.empty() ? 0 : au[0];  // docs/format/v3.md: frame_count u(8) first
  return header.frames_per_au;
}

std::size_t header_interval_frames(const StreamHeader& header) {
  if (header.codec == CodecId::V4)
    if (auto p = v4_parameters(header)) return p->key_interval;
  return static_cast<std::size_t>(std::max(1.0, std::ceil(header.rate.fps())));
}

std::size_t stream_payload_bytes(const EncodedStream& s, std::size_t header_interval_frames) {
  const std::size_t header = write_stream_header(s.header).size();
  std::size_t bytes = header;  // the first header
  std::size_t next_header = header_interval_frames;
  for (std::size_t i = 0; i < s.units.size(); ++i) {
    if (header_interval_frames != 0 && i > 0 && s.first_frame[i] >= next_header) {
      bytes += header;
      while (next_header <= s.first_frame[i]) next_header += header_interval_frames;
    }
    bytes += s.units[i].size();
  }
  return bytes;
}

core::Result<EncodedStream> encode_clip(const Clip& clip, const EncoderConfig& requested) {
  SIGNTS_ASSIGN_OR_RETURN(const EncoderConfig config, resolve_rate_target(clip, requested));
  SIGNTS_ASSIGN_OR_RETURN(auto enc, create_encoder(clip, config));
  EncodedStream s;
  s.header = enc->header();
  std::size_t emitted_frames = 0;
  auto note = [&](std::size_t before) {
    for (std::size_t i = before; i < s.units.size(); ++i) {
      s.first_frame.push_back(emitted_frames);
      emitted_frames += s.header.frames_per_au;
    }
  };
  for (const Frame& f : clip.frames) {
    const std::size_t before = s.units.size();
    enc->encode(f, s.units);
    note(before);
  }
  const std::size_t before = s.units.size();
  enc->flush(s.units);
  note(before);
  return s;
}

std::vector<std::uint8_t> serialize_stream(const EncodedStream& s, std::size_t header_interval_frames) {
  const auto header = write_stream_header(s.header);
  std::vector<std::uint8_t> out;
  append_unit(out, UnitType::StreamHeader, header);
  std::size_t next_header = header_interval_frames;
  for (std::size_t i = 0; i < s.units.size(); ++i) {
    if (header_interval_frames != 0 && i > 0 && s.first_frame[i] >= next_header) {
      append_unit(out, UnitType::StreamHeader, header);
      while (next_header <= s.first_frame[i]) next_header += header_interval_frames;
    }
    append_unit(out, UnitType::AccessUnit, s.units[i]);
  }
  return out;
}

core::Result<DecodedStream> decode_stream(core::ByteSpan sgn) {
  SIGNTS_ASSIGN_OR_RETURN(const auto units, split_units(sgn));
  DecodedStream d;
  std::unique_ptr<Decoder> dec;
  std::vector<std::uint8_t> current_header;
  bool holding = false;  // the unit before was held (the same gap)
  for (const Unit& u : units) {
    const std::size_t payload_at = u.offset + kUnitHeaderSize;
    if (u.type == UnitType::StreamHeader) {
      ++d.headers;
      if (dec && std::equal(u.payload.begin(), u.payload.end(), current_header.begin(), current_header.end()))
        continue;
      auto h = parse_stream_header(u.payload);
      if (!h) {
        h.error().where.byte_offset += payload_at;
        return h.error();
      }
      auto made = create_decoder(*h);
      if (!made) {
        made.error().where = Location::at_byte(payload_at);
        return made.error();
      }
      if (dec && d.frames.size() > 0 && !(h->rate == d.header.rate))
        return Error(ErrorCode::Unsupported, "frame rate changes mid-stream", Location::at_byte(payload_at));
      dec = std::move(made).value();
      d.header = *h;
      current_header.assign(u.payload.begin(), u.payload.end());
      continue;
    }
    if (!dec) {
      ++d.skipped_before_header;
      continue;
    }
    const std::size_t held_before = dec->held_units();
    auto r = dec->decode(u.payload, d.frames);
    if (!r) {
      auto e = r.error();
      e.where.byte_offset = payload_at + (e.where.byte_offset == Location::kUnset ? 0 : e.where.byte_offset);
      e.detail = "access unit " + std::to_string(d.access_units) + ": " + e.detail;
      return e;
    }
    if (dec->held_units() > held_before) {
      if (!holding) {
        if (d.gaps++ == 0) d.first_held = d.access_units;
      }
      ++d.held_units;
      holding = true;
    } else {
      holding = false;
    }
    ++d.access_units;
    d.au_bytes += u.payload.size();
  }
  if (d.headers == 0) return Error(ErrorCode::NotFound, "no stream header in the data", Location::at_byte(0));
  return d;
}

Clip clip_from_stream(const DecodedStream& d) {
  Clip c;
  c.rate = d.header.rate;
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    c.skeleton.rest[b].length = d.header.lengths[b];
    c.skeleton.rest[b].position = d.header.positions[b];
  }
  c.set_meta("source", "decoded " + codec_name(d.header.codec) + " stream");
  c.frames = d.frames;
  return c;
}

}  // namespace signts::codec
