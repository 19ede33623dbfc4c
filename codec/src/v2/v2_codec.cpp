// SPDX-License-Identifier: MIT
// Codec v2 encoder and decoder: one byte-aligned V2Frame per access unit.
#include "v2_codec.hpp"

#include <string>

namespace signts::codec::v2 {
namespace {
using core::Error;
using core::ErrorCode;
using core::Location;

const CodecTable* find_table(const std::vector<CodecTable>& tables, std::uint8_t tag) {
  for (const auto& t : tables)
    if (t.tag == tag) return &t;
  return nullptr;
}

Error config_error(const Error& e, const char* table) {
  return Error(ErrorCode::InvalidConfig, std::string("EncoderConfig::tables: ") + table + ": " + e.message());
}

/// The component table and default source for an encoder (prepare_header()).
core::Result<void> choose_components(const Clip& clip, const EncoderConfig& config, FrameTables& t) {
  if (config.tables.empty()) {  // mean defaults: docs/format/v2.md §4.4
    V2StatisticsBuilder builder(clip.skeleton);
    builder.add(clip);
    t.parameters.defaults = DefaultSource::Mean;
    t.components = derive_components(builder.finish(DefaultSource::Mean), config.stddev_threshold);
    return {};
  }
  if (const CodecTable* s = find_table(config.tables, kTableV2Statistics)) {
    auto stats = parse_v2_statistics(*s);
    if (!stats) return config_error(stats.error(), "v2_statistics");
    t.parameters.defaults = stats->defaults;
    t.components = derive_components(*stats, config.stddev_threshold);
    return {};
  }
  const CodecTable* c = find_table(config.tables, kTableV2Components);
  if (!c)
    return Error(ErrorCode::InvalidConfig,
                 "EncoderConfig::tables holds no v2_statistics or v2_components table");
  auto comps = parse_v2_components(*c);
  if (!comps) return config_error(comps.error(), "v2_components");
  t.components = *comps;
  t.parameters.defaults = DefaultSource::RestPose;  // unknown: say what the document does
  if (const CodecTable* p = find_table(config.tables, kTableV2Parameters)) {
    auto params = parse_v2_parameters(*p);
    if (!params) return config_error(params.error(), "v2_parameters");
    t.parameters.defaults = params->defaults;
  }
  return {};
}

class V2Encoder final : public Encoder {
 public:
  V2Encoder(StreamHeader h, FrameTables t) : Encoder(std::move(h)), tables_(std::move(t)) {}
  void encode(const Frame& frame, std::vector<AccessUnit>& out) override {
    core::BitWriter w;
    w.reserve_bytes(kMaxFrameBytes);
    encode_frame(frame, tables_, w);
    out.push_back(w.finish());
  }

 private:
  FrameTables tables_;
};

class V2Decoder final : public Decoder {
 public:
  V2Decoder(StreamHeader h, FrameTables t) : Decoder(std::move(h)), tables_(std::move(t)) {}
  core::Result<void> decode(core::ByteSpan au, std::vector<Frame>& out) override {
    core::BitReader r(au);
    Frame f;
    SIGNTS_RETURN_IF_ERROR(decode_frame(r, tables_, header_, f));
    if (r.bits_left() != 0)
      return Error(ErrorCode::BadCount,
                   std::to_string(r.bits_left() / 8) + " bytes after the end of the V2Frame",
                   Location::at_byte(r.bit_position() / 8));
    out.push_back(std::move(f));
    return {};
  }

 private:
  FrameTables tables_;
};
}  // namespace

core::Result<FrameTables> prepare_header(StreamHeader& h, const Clip& clip, const EncoderConfig& config) {
  FrameTables t;
  t.parameters.stddev_threshold = config.stddev_threshold;
  t.parameters.zero_interval = config.zero_interval;
  t.parameters.one_interval = config.one_interval;
  SIGNTS_RETURN_IF_ERROR(choose_components(clip, config, t));
  h.tables = {make_table(t.parameters), make_table(t.components)};
  if (config.tables_trained) h.flags = static_cast<std::uint8_t>(h.flags | kHeaderTablesTrained);
  return t;
}

core::Result<FrameTables> load_tables(const StreamHeader& h) {
  const CodecTable* p = h.table(kTableV2Parameters);
  const CodecTable* c = h.table(kTableV2Components);
  if (!p || !c)
    return Error(ErrorCode::NotFound,
                 "stream header lacks the v2_parameters (0x20) or v2_components (0x21) table");
  FrameTables t;
  auto params = parse_v2_parameters(*p);
  if (!params) return Error(params.error().code, "v2_parameters: " + params.error().message());
  t.parameters = *params;
  auto comps = parse_v2_components(*c);
  if (!comps) return Error(comps.error().code, "v2_components: " + comps.error().message());
  t.components = *comps;
  return t;
}

void encode_frame(const Frame& frame, const FrameTables& t, core::BitWriter& w) {
  write_frame(w, code_frame(frame, t), t.components);
}

core::Result<void> decode_frame(core::BitReader& r, const FrameTables& t, const StreamHeader& h, Frame& out) {
  const std::size_t start = r.bit_position() / 8;
  SIGNTS_ASSIGN_OR_RETURN(const CodedFrame f, read_frame(r, t.components));
  auto ok = reconstruct(f, t.components, h, out);
  if (!ok) return Error(ok.error().code, ok.error().detail, Location::at_byte(start));
  return {};
}

core::Result<std::unique_ptr<Encoder>> make_encoder(StreamHeader header, const Clip& clip,
                                                    const EncoderConfig& config) {
  header.codec = CodecId::V2;
  header.frames_per_au = 1;
  SIGNTS_ASSIGN_OR_RETURN(FrameTables t, prepare_header(header, clip, config));
  return std::unique_ptr<Encoder>(std::make_unique<V2Encoder>(std::move(header), std::move(t)));
}

core::Result<std::unique_ptr<Decoder>> make_decoder(const StreamHeader& header) {
  if (header.frames_per_au != 1)
    return Error(ErrorCode::BadValue, "v2 streams carry one frame per access unit");
  SIGNTS_ASSIGN_OR_RETURN(FrameTables t, load_tables(header));
  return std::unique_ptr<Decoder>(std::make_unique<V2Decoder>(header, std::move(t)));
}

}  // namespace signts::codec::v2
