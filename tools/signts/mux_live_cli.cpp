// SPDX-License-Identifier: MIT
// signts mux IN --motion udp://[@][ADDRESS]:PORT: live signing into a live
// multiplex (issue 13 item 6). The live Receiver (docs/format/udp.md) feeds
// ts::mux_live through live::ReceiverUnitSource; the TS comes from a file, a
// pipe or udp:// (see ts_io_options.hpp), the output goes anywhere a TS can.
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <vector>

#include "cli.hpp"
#include "json_out.hpp"
#include "signts/live/receiver.hpp"
#include "signts/live/unit_source.hpp"
#include "signts/ts/carriage.hpp"
#include "signts/ts/mux.hpp"
#include "ts_io_options.hpp"

namespace signts::tools {

namespace {
// The live budget when --budget is not given: v1 at 25 fps peaks at about
// 126 kbit/s of TS (the largest codec; `signts bitrate --stream` measures a
// clip), so 256 kbit/s leaves room for 50 fps v1 or header repeats.
constexpr double kDefaultLiveBudget = 256'000;

// Standard input as a live source: read(2) hands on what the pipe holds
// (fread would wait for a whole buffer, a burst of up to 1 MiB). A signal
// (EINTR with the stop flag raised) ends it.
class PipeSource final : public ts::ByteSource {
 public:
  core::Result<std::size_t> read(std::span<std::uint8_t> out) override {
    for (;;) {
      const ssize_t n = ::read(STDIN_FILENO, out.data(), out.size());
      if (n >= 0) return static_cast<std::size_t>(n);
      if (errno == EINTR && io_stop_requested()) {
        stopped_ = true;
        return std::size_t{0};
      }
      if (errno != EINTR)
        return core::Error(core::ErrorCode::Io, std::string("read failed: ") + std::strerror(errno));
    }
  }
  bool stopped() const { return stopped_; }

 private:
  bool stopped_ = false;
};

// The head of a live input, for the packet format without the 64 KB that
// PacketReader::open() reads first (0.44 s of a 1.2 Mbit/s stream, which
// then went out in one burst): the format is detected on the first reads
// (at least kLiveDetectBytes, or all there is), and those bytes are handed on first.
constexpr std::size_t kLiveDetectBytes = 1316;  // one datagram of 7 x 188 (more than 5 records of 204)

class HeadSource final : public ts::ByteSource {
 public:
  explicit HeadSource(ts::ByteSource& inner) : inner_(inner) {}
  core::Result<ts::PacketFormat> detect() {
    std::vector<std::uint8_t> chunk(64 * 1024);
    while (head_.size() < kLiveDetectBytes) {
      SIGNTS_ASSIGN_OR_RETURN(const std::size_t n, inner_.read(chunk));
      if (n == 0) break;
      head_.insert(head_.end(), chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(n));
    }
    SIGNTS_ASSIGN_OR_RETURN(const ts::DetectedFormat d, ts::detect_packet_format(head_));
    pos_ = d.first_record;
    return d.format;
  }
  core::Result<std::size_t> read(std::span<std::uint8_t> out) override {
    if (pos_ < head_.size()) {
      const std::size_t n = std::min(out.size(), head_.size() - pos_);
      std::memcpy(out.data(), head_.data() + pos_, n);
      pos_ += n;
      return n;
    }
    return inner_.read(out);
  }

 private:
  ts::ByteSource& inner_;
  std::vector<std::uint8_t> head_;
  std::size_t pos_ = 0;
};

// With --realtime the PacedOutput releases by the PCR; the engine's flush
// after each block (live: "the input paused") would release what it holds
// at the rate estimate instead. The run's end still flushes (finish()).
class PacedSink final : public ts::PacketSink {
 public:
  explicit PacedSink(ts::PacketSink& inner) : inner_(inner) {}
  core::Result<void> write(std::span<const std::uint8_t> records) override { return inner_.write(records); }

 private:
  ts::PacketSink& inner_;
};

core::Result<live::ReceiverSettings> receiver_settings(const std::string& url_text) {
  SIGNTS_ASSIGN_OR_RETURN(const ts::UdpUrl url, ts::parse_udp_url(url_text));
  live::ReceiverSettings s;
  s.port = url.port;
  if (url.multicast()) {
    s.group = url.address;
  } else {
    s.bind_address = url.address;
  }
  if (!url.source.empty()) s.address = url.source;
  if (!url.localaddr.empty() && !url.multicast()) s.bind_address = url.localaddr;
  for (const std::string& k : url.ignored)
    warn("mux", url_text + ": option '" + k + "' does not apply to the motion input, ignored");
  return s;
}
}  // namespace

void add_mux_live_options(ArgParser& args) {
  args.option("delay", 0, "MS",
              "--motion udp://: PTS = programme clock at arrival + MS (default 800, 350..990)");
  // --pack-ms (v4 packing) is the file mux's option; the live path reads it too.
}

int mux_live_command(const ArgParser& args, const std::string& in, const std::string& out,
                     const std::string& motion, ts::MuxConfig cfg) {
  ts::LiveConfig lc;
  if (auto d = args.get("delay")) {
    auto v = parse_double(*d);
    if (!v) return fail("mux", "--delay needs milliseconds", kExitUsage);
    lc.delay_s = *v / 1000;
  }
  if (auto d = args.get("duration")) {
    auto v = parse_double(*d);
    if (!v || !(*v > 0)) return fail("mux", "--duration needs seconds > 0", kExitUsage);
    lc.duration_s = *v;
  }
  if (auto d = args.get("pack-ms")) {
    auto v = parse_double(*d);
    if (!v || *v < 0 || *v > 1000) return fail("mux", "--pack-ms needs a delay 0..1000 ms", kExitUsage);
    lc.pack_ms = *v;
  }
  if (auto m = args.get("pack-mode")) {
    const auto mode = ts::parse_pack_mode(*m);
    if (!mode) return fail("mux", "--pack-mode is split or whole, not '" + *m + "'", kExitUsage);
    lc.pack_mode = *mode;
  }
  if (auto v = lc.validate(); !v) return fail("mux", v.error().detail, kExitUsage);
  lc.stop = io_stop_flag();
  if (cfg.max_bitrate_bps == 0) cfg.max_bitrate_bps = kDefaultLiveBudget;
  if (out == "-" && args.has("json"))
    return fail("mux", "--json and -o - would both write standard output", kExitUsage);
  // An output file that cannot be made fails now, as receive's do, not once
  // the TS and the motion have started to arrive.
  if (out != "-" && !ts::is_udp_url(out))
    if (auto probe = core::AtomicFile::create(out); !probe) return fail("mux", probe.error(), kExitOutput);
  auto rs = receiver_settings(motion);
  if (!rs) return fail("mux", rs.error(), kExitUsage);
  live::Receiver rx;
  if (auto r = rx.set_settings(*rs); !r) return fail("mux", motion + ": " + r.error().detail, kExitUsage);
  live::ReceiverUnitSource units(rx);
  if (auto r = rx.start(); !r) return fail("mux", motion + ": " + r.error().detail, kExitBadInput);

  auto src = open_ts_input(in, args, false);  // --duration: programme time, in the engine
  if (!src) return fail("mux", src.error().in_file(in), ts_io_exit_code(src.error(), kExitBadInput));
  install_io_stop_signals();
  // Said at once (the run may be long), and again in the JSON's warnings.
  std::string full_speed;
  if (src->udp == nullptr && in != "-" && !args.has("realtime")) {
    full_speed = in +
                 ": a file is read at full speed, so live motion is carried only while it lasts; "
                 "--realtime plays it out in real time";
    if (args.verbosity() >= 0) warn("mux", full_speed);
  }
  // A live input starts at once: the format from its first datagram(s), and
  // standard input read as it comes (not in whole buffers).
  PipeSource pipe;
  const bool from_pipe = in == "-" && !args.has("realtime");
  if (from_pipe) src->stopped = [&pipe] { return pipe.stopped(); };
  HeadSource head(from_pipe ? static_cast<ts::ByteSource&>(pipe) : *src->source);
  auto format = head.detect();
  if (!format) return fail("mux", src->explain(format.error()), kExitBadInput);
  auto reader = ts::PacketReader::open(head, *format);
  if (!reader) return fail("mux", src->explain(reader.error()), kExitBadInput);
  auto output = open_ts_output(out, args, reader->format());
  if (!output) return fail("mux", output.error(), ts_io_exit_code(output.error(), kExitOutput));
  PacedSink paced(output->sink());
  ts::PacketSink& sink = output->paced ? static_cast<ts::PacketSink&>(paced) : output->sink();
  auto stats = ts::mux_live(*reader, units, sink, cfg, lc);
  rx.stop();
  units.close();
  if (!stats) return fail("mux", stats.error().in_file(in), exit_code_for(stats.error()));
  if (auto r = output->sink().finish(); !r) return fail("mux", r.error(), kExitOutput);
  const live::ReceiverStats rxs = rx.stats();
  if (stats->ended_by == "input_end" && src->stopped())
    stats->ended_by = "stop";  // the signal reached the input first
  // Every warning, one line each, on stderr and in the JSON's "warnings" (the
  // full-speed note first: it was said at the start).
  std::vector<std::string> warnings;
  if (!full_speed.empty()) warnings.push_back(full_speed);
  const std::size_t said = warnings.size();
  for (const std::string& w : stats->warnings) warnings.push_back(in + ": " + w);
  for (std::string& w : src->warnings()) warnings.push_back(std::move(w));
  for (std::string& w : output->warnings()) warnings.push_back(std::move(w));
  if (stats->ended_by == "input_end" && (src->udp == nullptr || src->udp->end_reason().empty()))
    warnings.push_back("the TS source stopped: " + in + " ended");
  if (rxs.datagrams == 0) warnings.push_back(motion + ": no motion datagram arrived");
  if (rxs.datagrams_lost > 0 || units.dropped() > 0 || stats->units_dropped > 0 || stats->units_left > 0)
    warnings.push_back(motion + ": " + std::to_string(rxs.datagrams_lost) + " motion datagrams lost, " +
                       std::to_string(units.dropped() + stats->units_dropped + stats->units_left) +
                       " units not carried (" + std::to_string(stats->units_left) +
                       " of them left at the end)");
  if (args.verbosity() >= 0) {
    for (std::size_t k = said; k < warnings.size(); ++k) warn("mux", warnings[k]);
    say_replaced_motion(in, *stats);
  }
  if (args.has("json")) {
    Json j = json_report("mux");
    j["input"] = in;
    j["output"] = out;
    j["motion"] = motion;
    j["live"] = true;
    j["ended_by"] = stats->ended_by;
    j["program"] = stats->program;
    j["pid"] = stats->pid;
    j["pmt_pid"] = stats->pmt_pid;
    j["pcr_pid"] = stats->pcr_pid;
    j["delay_ms"] = round_to(lc.delay_s * 1000, 3);
    j["max_bitrate_kbps"] = round_to(cfg.max_bitrate_bps / 1000, 3);
    j["packets_in"] = stats->packets_in;
    j["packets_written"] = stats->packets_out;
    j["motion_packets"] = stats->motion_packets;
    j["pes_count"] = stats->pes_count;
    j["live_units"] = stats->live_units;
    j["header_repeats"] = stats->header_repeats;
    j["units_dropped"] = stats->units_dropped + units.dropped();
    j["units_late"] = stats->units_late;
    j["passed_before_pmt"] = stats->live_passed;
    j["pack_ms"] = round_to(stats->live_pack_ms, 3);
    j["pack_mode"] = ts::pack_mode_name(lc.pack_mode);
    j["packed_pes"] = stats->live_packs;
    j["units_left"] = stats->units_left;
    j["first_pts"] = stats->first_pts ? Json(stats->first_pts->ticks) : Json(nullptr);
    j["last_pts"] = stats->last_pts ? Json(stats->last_pts->ticks) : Json(nullptr);
    j["receiver"] = Json{{"datagrams", rxs.datagrams},
                         {"datagrams_lost", rxs.datagrams_lost},
                         {"headers", rxs.headers},
                         {"access_units", rxs.access_units},
                         {"frames", rxs.frames}};
    j["warnings"] = Json(warnings);
    add_replaced_motion_json(j, *stats);
    add_io_json(j, *src, *output);
    print_json(j);
  }
  return kExitOk;
}

}  // namespace signts::tools
