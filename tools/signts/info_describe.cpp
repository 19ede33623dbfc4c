// SPDX-License-Identifier: MIT
#include "info_describe.hpp"

#include <cstdio>
#include <map>
#include <string_view>

#include "signts/codec/baf.hpp"
#include "signts/codec/codec.hpp"
#include "signts/codec/evaluate.hpp"
#include "signts/codec/v2_tables.hpp"
#include "signts/codec/v4_params.hpp"
#include "signts/import/importer.hpp"
#include "signts/ts/bitrate.hpp"
#include "signts/ts/packet_reader.hpp"
#include "signts/ts/program_map.hpp"
#include "ts_io_options.hpp"
#include "v4_report.hpp"

namespace signts::tools {
namespace {
using core::Error;
using core::ErrorCode;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Three human lines about a v2/v3 header's tables, from the codec's summary.
std::vector<std::string> describe_tables(const codec::StreamHeader& header) {
  auto s = codec::summarize_tables(header);
  if (!s) return {"v2 tables unreadable: " + s.error().message()};
  const codec::V2Parameters& p = s->parameters;
  std::vector<std::string> lines;
  lines.push_back(std::string("tables: ") +
                  (s->trained ? "trained on other clips" : "computed from the clip itself") +
                  ", defaults from the " + (p.defaults == codec::DefaultSource::Mean ? "mean" : "rest pose"));
  lines.push_back("coding: stddev threshold " + fmt("%g", p.stddev_threshold) + ", zero interval " +
                  fmt("%g", p.zero_interval) + ", one interval " + fmt("%g", p.one_interval));
  std::string out = "transmitted components:";
  std::size_t sent = 0, all = 0;
  for (std::size_t g = 0; g < codec::kGroupCount; ++g) {
    out += std::string(g ? ", " : " ") + std::string(codec::group_name(static_cast<codec::Group>(g))) + " " +
           std::to_string(s->transmitted[g]) + "/" + std::to_string(s->components[g]);
    sent += s->transmitted[g];
    all += s->components[g];
  }
  lines.push_back(out + " (total " + std::to_string(sent) + "/" + std::to_string(all) + ")");
  return lines;
}

core::Result<Description> describe_baf(std::string_view text) {
  SIGNTS_ASSIGN_OR_RETURN(const codec::Clip clip, codec::parse_baf(text));
  Description d;
  const std::string rate = std::to_string(clip.rate.num) + "/" + std::to_string(clip.rate.den);
  d.summary = "BAF clip, " + std::to_string(clip.frames.size()) + " frames at " + rate + " fps (" +
              fmt("%.3f", clip.duration_s()) + " s)";
  d.json["type"] = "baf";
  d.json["frames"] = clip.frames.size();
  d.json["fps"] = round_to(clip.rate.fps(), 3);
  d.json["duration_s"] = round_to(clip.duration_s(), 3);
  d.json["skeleton"] = clip.skeleton.name;
  d.json["bones"] = clip.skeleton.bones.size();
  d.details.push_back("skeleton " + clip.skeleton.name + ", " + std::to_string(clip.skeleton.bones.size()) +
                      " bones");
  Json valid;
  for (std::size_t g = 0; g < codec::kGroupCount; ++g) {
    std::size_t n = 0;
    for (const auto& f : clip.frames) n += f.group_valid(static_cast<codec::Group>(g));
    const double share =
        clip.frames.empty() ? 0 : 100.0 * static_cast<double>(n) / static_cast<double>(clip.frames.size());
    const std::string name(codec::group_name(static_cast<codec::Group>(g)));
    valid[name] = round_to(share, 2);
    d.details.push_back(name + ": valid in " + fmt("%.1f", share) + " % of frames");
  }
  d.json["valid_percent"] = valid;
  Json meta = Json::object();
  for (const auto& [k, v] : clip.meta) {
    meta[k] = v;
    d.details.push_back(k + ": " + v);
  }
  if (clip.meta_value("smoothing").empty()) d.details.push_back("smoothing: none");
  d.json["meta"] = meta;
  return d;
}

core::Result<Description> describe_sgn(const std::vector<std::uint8_t>& bytes) {
  SIGNTS_ASSIGN_OR_RETURN(const auto units, codec::split_units(bytes));
  const codec::Unit* first_header = nullptr;
  for (const auto& u : units)
    if (u.type == codec::UnitType::StreamHeader) {
      first_header = &u;
      break;
    }
  if (!first_header) return Error(ErrorCode::NotFound, "signts stream without a stream header");
  auto h = codec::parse_stream_header(first_header->payload);
  if (!h) {
    h.error().where.byte_offset += first_header->offset + codec::kUnitHeaderSize;
    return h.error();
  }
  std::size_t headers = 0, aus = 0, au_bytes = 0, frames = 0, header_bytes = 0;
  for (const auto& u : units) {
    if (u.type == codec::UnitType::StreamHeader) {
      ++headers;
      header_bytes += u.payload.size();
    } else {
      ++aus;
      au_bytes += u.payload.size();
      frames += codec::frames_in_access_unit(*h, u.payload);
    }
  }
  Description d;
  const double seconds = static_cast<double>(frames) / h->rate.fps();
  const double kbps = seconds > 0 ? static_cast<double>(au_bytes) * 8 / seconds / 1000 : 0;
  d.summary = "signts motion stream, codec " + codec::codec_name(h->codec) + ", " + std::to_string(aus) +
              " access units (" + std::to_string(frames) + " frames, " + fmt("%.3f", seconds) + " s)";
  d.details.push_back("stream format version " + std::to_string(h->format_version) + ", frame rate " +
                      std::to_string(h->rate.num) + "/" + std::to_string(h->rate.den));
  d.details.push_back("frames per access unit " + std::to_string(h->frames_per_au) + " (delay " +
                      std::to_string(h->frames_per_au - 1) + " frames)");
  d.details.push_back(std::to_string(headers) + " stream headers of " +
                      std::to_string(first_header->payload.size()) + " bytes; " +
                      std::to_string(h->tables.size()) + " codec tables (" +
                      ((h->flags & codec::kHeaderTablesTrained) ? "trained" : "from the clip") + ")");
  const double total_kbps =
      seconds > 0 ? static_cast<double>(au_bytes + header_bytes) * 8 / seconds / 1000 : 0;
  d.details.push_back("elementary stream " + fmt("%.3f", kbps) + " kbit/s (access units only), " +
                      fmt("%.3f", total_kbps) + " kbit/s with the stream headers");
  if (h->codec == codec::CodecId::V4) {
    auto p = codec::v4_parameters(*h);
    if (!p) return p.error();
    d.details.push_back(codec::describe_v4_parameters(*p));
    d.json["v4"] = v4_parameters_json(*p);
    // Where the bits go (as `signts eval` says it): decode the access units
    // with the decoder of the first header and count each group's bits.
    d.json["es_kbps_split"] = nullptr;
    auto dec = codec::create_decoder(*h);
    codec::BitAccount account;
    if (dec && seconds > 0 && (*dec)->account_bits(&account)) {
      std::vector<codec::Frame> out;
      bool ok = true;
      for (const auto& u : units) {
        if (u.type == codec::UnitType::StreamHeader) continue;
        out.clear();
        if (!(*dec)->decode(u.payload, out)) {
          ok = false;  // a damaged unit: the split would miss what it holds
          break;
        }
      }
      if (ok) {
        d.json["es_kbps_split"] = bit_split_json(account, seconds, static_cast<double>(header_bytes) * 8);
        d.details.push_back(bit_split_line(d.json["es_kbps_split"]));
      } else {
        d.details.push_back("where the bits go: not told (an access unit does not decode)");
      }
    }
  } else if (h->codec != codec::CodecId::V1) {
    for (std::string& line : describe_tables(*h)) d.details.push_back(std::move(line));
    if (auto sum = codec::summarize_tables(*h)) {
      Json tj;
      tj["threshold"] = round_to(sum->parameters.stddev_threshold, 6);
      tj["zero_interval"] = round_to(sum->parameters.zero_interval, 6);
      tj["one_interval"] = round_to(sum->parameters.one_interval, 6);
      tj["defaults"] = sum->parameters.defaults == codec::DefaultSource::Mean ? "mean" : "rest_pose";
      for (std::size_t g = 0; g < codec::kGroupCount; ++g)
        tj["transmitted"][std::string(codec::group_name(static_cast<codec::Group>(g)))] =
            std::to_string(sum->transmitted[g]) + "/" + std::to_string(sum->components[g]);
      d.json["v2_tables"] = tj;
    }
  }
  d.json["type"] = "sgn";
  d.json["format_version"] = h->format_version;
  d.json["codec"] = codec::codec_name(h->codec);
  d.json["fps"] = round_to(h->rate.fps(), 3);
  d.json["frames_per_au"] = h->frames_per_au;
  d.json["delay_frames"] = h->frames_per_au - 1;
  d.json["stream_headers"] = headers;
  d.json["header_bytes"] = first_header->payload.size();
  d.json["tables"] = h->tables.size();
  d.json["tables_source"] =
      h->tables.empty() ? "none" : ((h->flags & codec::kHeaderTablesTrained) ? "trained" : "clip");
  d.json["access_units"] = aus;
  d.json["frames"] = frames;
  d.json["es_kbps_mean"] = round_to(kbps, 3);
  d.json["es_kbps_total_mean"] = round_to(total_kbps, 3);
  return d;
}

core::Result<Description> describe_tables_file(const std::vector<std::uint8_t>& bytes) {
  SIGNTS_ASSIGN_OR_RETURN(const auto tables, codec::parse_tables_file(bytes));
  Description d;
  d.summary = "signts v2/v3 tables file, " + std::to_string(tables.size()) + " tables";
  d.json["type"] = "tables";
  Json list = Json::array();
  for (const auto& t : tables) {
    char tag[8];
    std::snprintf(tag, sizeof tag, "0x%02X", static_cast<unsigned>(t.tag));
    d.details.push_back(std::string("table ") + tag + ", " + std::to_string(t.data.size()) + " bytes");
    list.push_back({{"tag", t.tag}, {"bytes", t.data.size()}});
  }
  for (const auto& t : tables)
    if (auto s = codec::parse_v2_statistics(t)) {
      d.details.push_back("statistics over " + std::to_string(s->frames) + " frames, defaults " +
                          (s->defaults == codec::DefaultSource::Mean ? "mean" : "rest pose"));
      d.json["frames"] = s->frames;
    }
  d.json["tables"] = list;
  return d;
}

core::Result<Description> describe_motion(const std::string& path) {
  SIGNTS_ASSIGN_OR_RETURN(const auto info, import::probe_motion_file(path));
  Description d;
  const std::string fmt_name =
      info.layout.empty() ? std::string(import::format_name(info.format)) : info.layout;
  d.summary =
      fmt_name + " motion file, " + std::to_string(info.frames) + " frames" +
      (info.fps > 0 ? " at " + fmt("%.3f", info.fps) + " fps" : std::string(" (no frame rate stored)"));
  const std::string text = import::describe_motion_file(info);
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    if (end > start) d.details.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  d.json["type"] = fmt_name;
  if (!info.version.empty()) d.json["version"] = info.version;
  d.json["frames"] = info.frames;
  d.json["fps"] = round_to(info.fps, 3);
  // BVH has joints; keypoint files (.pose, JSON) have points, as the text says.
  d.json[info.format == import::MotionFormat::Bvh ? "joints" : "points"] = info.joints;
  if (info.channels) d.json["channels"] = info.channels;
  d.json["components"] = info.components;
  if (!info.rig.empty()) d.json["rig"] = info.rig;
  return d;
}

core::Result<Description> describe_ts(const std::vector<std::uint8_t>& bytes) {
  ts::MemorySource src(bytes);
  SIGNTS_ASSIGN_OR_RETURN(auto reader, ts::PacketReader::open(src));
  SIGNTS_ASSIGN_OR_RETURN(const auto report, ts::analyze_bitrate(reader, ts::BitrateConfig{}));
  Description d;
  const bool timed = report.time_base == ts::TimeBase::Pcr;
  const std::size_t record = reader.format().record_size;
  d.summary = "MPEG-2 transport stream, " + std::to_string(report.packets) +
              (report.packets == 1 ? " packet" : " packets") +
              (record == 188 ? std::string() : " of " + std::to_string(record) + " bytes") +
              (timed ? ", " + fmt("%.3f", report.duration_s) + " s at " + fmt("%.1f", report.ts_bps / 1000) +
                           " kbit/s"
                     : std::string(", no usable PCR (no rate)"));
  Json pids = Json::array();
  std::size_t motion = 0;
  for (const auto& p : report.pids) {
    char line[160];
    std::snprintf(line, sizeof line, "PID 0x%04X %-12s programme %-5u %8llu packets %6.2f %%", p.pid,
                  std::string(ts::to_string(p.kind)).c_str(), p.program,
                  static_cast<unsigned long long>(p.packets), 100 * p.share);
    d.details.push_back(line);
    motion += p.kind == ts::PidKind::Motion;
    pids.push_back({{"pid", p.pid},
                    {"kind", ts::to_string(p.kind)},
                    {"program", p.program},
                    {"packets", p.packets},
                    {"kbps_avg", timed ? Json(round_to(p.avg_bps / 1000, 3)) : Json(nullptr)}});
  }
  d.details.push_back(motion ? "signts motion PIDs: " + std::to_string(motion) : "no signts motion PID");
  // What bitrate says of the file too: junk skipped, a cut last packet, PSI
  // rebuilt, a sparse PCR (info said nothing of damage a file had).
  std::vector<std::string> warnings = reader_notes(report.reader, "not read");
  warnings.insert(warnings.end(), report.warnings.begin(), report.warnings.end());
  for (const std::string& w : warnings) d.details.push_back("warning: " + w);
  d.json["type"] = "ts";
  d.json["packets"] = report.packets;
  d.json["packet_size"] = record;
  d.json["time_base"] = timed ? "pcr" : "none";
  d.json["duration_s"] = timed ? Json(round_to(report.duration_s, 3)) : Json(nullptr);
  d.json["ts_kbps"] = timed ? Json(round_to(report.ts_bps / 1000, 3)) : Json(nullptr);
  d.json["motion_pids"] = motion;
  d.json["pids"] = pids;
  d.json["warnings"] = warnings;
  return d;
}

bool looks_like_ts(const std::vector<std::uint8_t>& b) {
  ts::MemorySource src(b);
  return ts::PacketReader::open(src).ok();
}

bool looks_like_sgn(const std::vector<std::uint8_t>& b) { return codec::looks_like_stream(b); }

}  // namespace

core::Result<Description> describe_file(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  (void)path;
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (codec::looks_like_baf(text)) return describe_baf(text);
  if (looks_like_sgn(bytes)) return describe_sgn(bytes);
  if (text.substr(0, 4) == "SGTB") return describe_tables_file(bytes);
  // A motion file by its signature first: a .pose without frames is a short
  // header of floats, and the TS reader found "2 packets of 192 bytes" in one.
  if (import::detect_format(path) != import::MotionFormat::Unknown) return describe_motion(path);
  if (looks_like_ts(bytes)) return describe_ts(bytes);
  // more file types are described below by their owners
  std::string head;
  for (std::size_t i = 0; i < std::min<std::size_t>(4, bytes.size()); ++i) {
    char hex[4];
    std::snprintf(hex, sizeof hex, "%02x", static_cast<unsigned>(bytes[i]));
    head += hex;
  }
  return Error(ErrorCode::Unsupported, "unknown file type (first bytes " +
                                           (head.empty() ? std::string("none: empty file") : head) + ")");
}

}  // namespace signts::tools
