// SPDX-License-Identifier: MIT
#include "ts_io_options.hpp"

#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>

#include "cli.hpp"
#include "live_common.hpp"        // number_option
#include "signts/ts/bitrate.hpp"  // parse_rate_text

namespace signts::tools {

namespace {
std::atomic<bool> g_io_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void on_io_stop_signal(int) { g_io_stop.store(true); }

core::Error usage(const std::string& m) { return core::Error(core::ErrorCode::InvalidArgument, m); }

// A file or pipe input that ends (reads 0) once `stop` says so.
class StoppableSource final : public ts::ByteSource {
 public:
  StoppableSource(std::unique_ptr<ts::ByteSource> inner, std::function<bool()> stop)
      : inner_(std::move(inner)), stop_(std::move(stop)) {}
  core::Result<std::size_t> read(std::span<std::uint8_t> out) override {
    if (stopped_ || stop_()) {
      stopped_ = true;
      return std::size_t{0};
    }
    return inner_->read(out);
  }
  bool stopped() const { return stopped_; }

 private:
  std::unique_ptr<ts::ByteSource> inner_;
  std::function<bool()> stop_;
  bool stopped_ = false;
};

// "" when a CPU is idle (the 1-minute load average is below the CPUs less
// one), else why not, for `who` ("the writer thread").
std::string no_idle_cpu(const char* who, const char* option) {
  const long cpus = ::sysconf(_SC_NPROCESSORS_ONLN);
  double load = 0;
  if (cpus >= 2 && ::getloadavg(&load, 1) == 1 && load <= static_cast<double>(cpus) - 1) return "";
  char why[160];
  std::snprintf(why, sizeof why, "no idle CPU for %s (load %.2f on %ld CPUs; %s on)", who, load, cpus,
                option);
  return why;
}

void warn_ignored(const std::string& command, const ts::UdpUrl& u) {
  for (const std::string& k : u.ignored)
    warn(command, u.text + ": option '" + k + "' does not apply here, ignored");
}
}  // namespace

void install_io_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_io_stop_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);  // no SA_RESTART: a blocking poll() returns EINTR
  ::sigaction(SIGTERM, &sa, nullptr);
}

bool io_stop_requested() { return g_io_stop.load(); }
const std::atomic<bool>* io_stop_flag() { return &g_io_stop; }

void add_ts_input_options(ArgParser& args) {
  args.option("udp-timeout", 0, "S",
              "udp:// input: end after S seconds without a datagram (default 10; 0: wait for ever)")
      .option("duration", 0, "S", "stop reading the input after S seconds (a live input)");
}

void add_ts_output_options(ArgParser& args) {
  args.option("ttl", 0, "N", "udp:// output: IP TTL (multicast TTL for a group; default: the system's, 1)")
      .flag("realtime", 0, "pace the output by the PCR of the input, as a live playout")
      .option("realtime-rate", 0, "RATE", "--realtime without PCR: send at this TS rate (default 5M)")
      .option("realtime-fifo", 0, "PRIO",
              "--realtime: pace under SCHED_FIFO at PRIO 1..99 where permitted (else a warning)");
}

// The wall-clock time `seconds` from now (--duration).
std::chrono::steady_clock::time_point after_seconds(double seconds) {
  return std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                std::chrono::duration<double>(seconds));
}

core::Result<TsInput> open_ts_input(const std::string& spec, const ArgParser& args, bool duration_on_input) {
  TsInput in;
  in.name = spec;
  double duration = 0;
  if (args.get("duration") && !number_option(args, "duration", 0, 1e7, duration))
    return usage("--duration needs seconds > 0");
  if (!duration_on_input) duration = 0;
  double timeout = 10;
  if (auto t = args.get("udp-timeout")) {
    auto v = parse_double(*t);
    if (!v || *v < 0 || *v > 1e7) return usage("--udp-timeout needs seconds >= 0");
    timeout = *v;
  }
  std::function<bool()> stop = io_stop_requested;
  if (duration > 0) {
    const auto end = after_seconds(duration);
    stop = [end] { return io_stop_requested() || std::chrono::steady_clock::now() >= end; };
  }
  if (ts::is_udp_url(spec)) {
    SIGNTS_ASSIGN_OR_RETURN(const ts::UdpUrl url, ts::parse_udp_url(spec));
    warn_ignored(args.command(), url);
    ts::UdpInputOptions o;
    o.timeout_s = timeout;
    o.stop = stop;
    SIGNTS_ASSIGN_OR_RETURN(auto src, ts::UdpSource::open(url, o));
    in.udp = src.get();
    in.stopped = [u = src.get()] { return u->stats().stopped; };
    in.source = std::move(src);
    in.live = true;
  } else {
    SIGNTS_ASSIGN_OR_RETURN(auto src, ts::FileSource::open(spec));
    if (duration > 0 || args.has("realtime")) {  // a playout: a signal ends it cleanly
      auto s = std::make_unique<StoppableSource>(std::move(src), stop);
      const StoppableSource* raw = s.get();
      in.stopped = [raw] { return raw->stopped(); };
      in.source = std::move(s);
      in.live = true;
    } else {
      in.source = std::move(src);
    }
  }
  if (in.live) install_io_stop_signals();
  return in;
}

void add_read_ahead_option(ArgParser& args) {
  args.option("read-ahead", 0, "MODE",
              "a file input: on reads it in a second thread (1 MiB blocks parsed in place), off in the "
              "main thread, auto (default) takes on with 2 CPUs or more (mux: unless --copy-path on)");
}

std::string read_ahead_mode(const ArgParser& args, std::string& mode) {
  mode = args.get("read-ahead").value_or("auto");
  if (mode != "auto" && mode != "on" && mode != "off") return "--read-ahead must be auto, on or off";
  return "";
}

void enable_read_ahead(TsInput& in, const std::string& mode, const std::string& second_cpu_taken,
                       const ts::ReadAheadOptions& options) {
  if (mode == "off") {
    in.read_ahead_refused = "--read-ahead off";
    return;
  }
  auto* file = dynamic_cast<ts::FileSource*>(in.source.get());
  if (file == nullptr) {  // udp://, or a playout (--realtime, --duration)
    in.read_ahead_refused = in.live ? "a live input" : "the input is not a file";
    return;
  }
  if (mode == "auto") {  // whatever the load: decision 0015
    if (::sysconf(_SC_NPROCESSORS_ONLN) < 2) {
      in.read_ahead_refused = "one CPU (--read-ahead on)";
      return;
    }
    if (!second_cpu_taken.empty()) {
      in.read_ahead_refused = second_cpu_taken + " (--read-ahead on)";
      return;
    }
  }
  in.read_ahead_refused = file->read_ahead(options);
}

bool copy_path_planned(const std::string& out, const ArgParser& args, const std::string& mode) {
  if (mode == "off" || out == "-" || ts::is_udp_url(out) || args.has("realtime")) return false;
  return mode == "on" || no_idle_cpu("", "").empty();
}

std::vector<std::string> TsInput::warnings() const {
  std::vector<std::string> w;
  if (udp == nullptr) return w;
  const ts::UdpInputStats& s = udp->stats();
  if (s.cc_errors > 0)
    w.push_back(name + ": " + std::to_string(s.cc_errors) + " continuity errors in " +
                std::to_string(s.packets) + " packets (datagrams lost or reordered)");
  if (s.foreign > 0)
    w.push_back(name + ": " + std::to_string(s.foreign) + " datagrams from other senders than " +
                udp->url().source + " dropped");
  if (s.odd_datagrams > 0)
    w.push_back(name + ": " + std::to_string(s.odd_datagrams) +
                " datagrams were not whole 188-byte packets (" + std::to_string(s.odd_dropped) +
                " dropped: a first one)");
  if (const std::string r = udp->end_reason(); !r.empty() && s.datagrams > 0) w.push_back(r);
  return w;
}

void TsInput::report(const std::string& command, int verbosity) const {
  if (verbosity >= 1 && !read_ahead_refused.empty())
    note(command, name + ": read-ahead off: " + read_ahead_refused);
  if (verbosity < 0) return;
  for (const std::string& w : warnings()) warn(command, w);
}

core::Error TsInput::explain(const core::Error& e) const {
  if (udp != nullptr && udp->stats().datagrams == 0 && !udp->end_reason().empty())
    return core::Error(core::ErrorCode::Io, udp->end_reason());
  return e.in_file(name);
}

Json TsInput::json() const {
  if (udp == nullptr) return Json(nullptr);
  const ts::UdpInputStats& s = udp->stats();
  Json j;
  j["url"] = name;
  j["datagrams"] = s.datagrams;
  j["bytes"] = s.bytes;
  j["packets"] = s.packets;
  j["cc_errors"] = s.cc_errors;
  j["duplicates"] = s.duplicates;
  j["foreign"] = s.foreign;
  j["rtp"] = s.rtp;
  j["odd_datagrams"] = s.odd_datagrams;
  j["odd_dropped"] = s.odd_dropped;
  j["max_datagram"] = s.max_datagram;
  j["longest_gap_s"] = round_to(s.longest_gap_s, 6);
  j["ended"] = s.timed_out ? "timeout" : (s.stopped ? "stopped" : "open");
  return j;
}

core::Result<TsOutputChain> open_ts_output(const std::string& spec, const ArgParser& args,
                                           ts::PacketFormat format) {
  TsOutputChain c;
  c.name = spec;
  std::optional<int> ttl;
  if (auto t = args.get("ttl")) {
    auto v = parse_int(*t);
    if (!v || *v < 0 || *v > 255) return usage("--ttl must be 0..255");
    ttl = static_cast<int>(*v);
  }
  if (ts::is_udp_url(spec)) {
    SIGNTS_ASSIGN_OR_RETURN(const ts::UdpUrl url, ts::parse_udp_url(spec));
    warn_ignored(args.command(), url);
    ts::UdpOutputOptions o;
    o.ttl = ttl;
    o.format = format;
    SIGNTS_ASSIGN_OR_RETURN(auto out, ts::UdpOutput::open(url, o));
    c.udp = out.get();
    c.base = std::move(out);
  } else {
    if (ttl) return usage("--ttl applies to a udp:// output");
    SIGNTS_ASSIGN_OR_RETURN(auto out, ts::FileOutput::create(spec));
    c.base = std::move(out);
  }
  if (args.has("realtime")) {
    ts::PacingOptions p;
    p.format = format;
    if (auto r = args.get("realtime-rate")) {
      auto v = ts::parse_rate_text(*r);
      if (!v || *v <= 0) return usage("--realtime-rate needs a rate like 5M");
      p.fallback_bps = *v;
    }
    if (auto f = args.get("realtime-fifo")) {
      auto v = parse_double(*f);
      if (!v || *v < 1 || *v > 99 || *v != std::floor(*v))
        return usage("--realtime-fifo needs a priority 1..99");
      p.fifo_priority = static_cast<int>(*v);
    }
    double duration = 0;  // the playout ends after it (the input's read stops too; it runs ahead)
    if (args.get("duration") && number_option(args, "duration", 0, 1e7, duration) && duration > 0)
      p.stop_at = after_seconds(duration);
    c.paced = std::make_unique<ts::PacedOutput>(*c.base, p);
  } else if (args.get("realtime-rate") || args.get("realtime-fifo")) {
    return usage("--realtime-rate and --realtime-fifo go with --realtime");
  }
  return c;
}

std::vector<std::string> TsOutputChain::warnings() const {
  std::vector<std::string> w;
  if (paced)
    for (const std::string& x : paced->warnings()) w.push_back(name + ": --realtime: " + x);
  return w;
}

void TsOutputChain::report(const std::string& command, int verbosity) const {
  if (verbosity < 0) return;
  for (const std::string& w : warnings()) warn(command, w);
}

Json TsOutputChain::json() const {
  if (udp == nullptr) return Json(nullptr);
  Json j;
  j["url"] = name;
  j["datagrams"] = udp->stats().datagrams;
  j["packets"] = udp->stats().packets;
  j["short_datagrams"] = udp->stats().short_datagrams;
  return j;
}

Json TsOutputChain::realtime_json() const {
  if (!paced) return Json(nullptr);
  const ts::PacingStats& p = paced->stats();
  Json j;
  j["pcr_pid"] = p.pcr_pid;
  j["pcrs"] = p.pcrs;
  j["discontinuities"] = p.discontinuities;
  j["pcr_outliers"] = p.pcr_outliers;
  j["fallback_packets"] = p.fallback_packets;
  j["late_groups"] = p.late_groups;
  j["max_late_s"] = round_to(p.max_late_s, 6);
  j["paced_s"] = round_to(p.paced_s, 6);
  j["catchup_groups"] = p.catchup_groups;
  j["scheduling"] = p.scheduling;
  j["stopped"] = p.stopped;
  j["packets_sent"] = p.packets_sent;
  return j;
}

void enable_copy_path(TsInput& in, TsOutputChain& out, const std::string& mode,
                      const std::string& second_cpu_taken) {
  auto* file_out = dynamic_cast<ts::FileOutput*>(out.base.get());
  if (file_out == nullptr) return;  // udp://
  if (mode == "off") {
    out.copy_refused = "--copy-path off";
    return;
  }
  if (mode == "auto") {
    if (!second_cpu_taken.empty()) {
      out.copy_refused = second_cpu_taken + " (--copy-path on)";
      return;
    }
    out.copy_refused = no_idle_cpu("the writer thread", "--copy-path");
    if (!out.copy_refused.empty()) return;
  }
  if (out.paced) {
    out.copy_refused = "--realtime paces the output";
    return;
  }
  auto* file_in = dynamic_cast<ts::FileSource*>(in.source.get());
  if (file_in == nullptr) {
    out.copy_refused = "the input is not a file";
    return;
  }
  file_out->copy_from(file_in->fd(), file_in->start_offset());
}

ts::CopyPathStats TsOutputChain::copy_path() const {
  if (const auto* f = dynamic_cast<const ts::FileOutput*>(base.get()); f != nullptr && copy_refused.empty())
    return f->copy_stats();
  ts::CopyPathStats s;
  s.fallback = copy_refused.empty() ? "the output is not a file" : copy_refused;
  return s;
}

Json TsOutputChain::copy_path_json() const {
  const ts::CopyPathStats s = copy_path();
  Json j;
  j["on"] = s.on;
  j["copied_bytes"] = s.copied_bytes;
  j["literal_bytes"] = s.literal_bytes;
  j["extents"] = s.extents;
  j["patches"] = s.patches;
  j["fallback"] = s.fallback.empty() ? Json(nullptr) : Json(s.fallback);
  return j;
}

int ts_io_exit_code(const core::Error& e, int otherwise) {
  return e.code == core::ErrorCode::InvalidArgument ? kExitUsage : otherwise;
}

void add_io_json(Json& j, const TsInput& in, const TsOutputChain& out) {
  j["udp_input"] = in.json();
  j["udp_output"] = out.json();
  j["realtime"] = out.realtime_json();
}

std::string pid_hex(std::uint16_t pid) { return ts::hex_pid(pid); }

std::string full_speed_udp_warning(const std::string& in, const std::string& out, const ArgParser& args) {
  if (!ts::is_udp_url(out) || ts::is_udp_url(in) || args.has("realtime")) return {};
  return (in == "-" ? std::string("standard input") : in) + " goes to " + out +
         " as fast as it is read, not at its own rate: a receiver loses what it cannot take (--realtime "
         "plays it out by its PCR)";
}

std::vector<std::string> pid_switch_notes(const ts::DemuxStats& s) {
  std::vector<std::string> w;
  for (const ts::DemuxStats::PidSwitch& x : s.pid_switches)
    w.push_back("packet " + std::to_string(x.packet_index) + ": the PSI no longer lists motion PID " +
                pid_hex(x.from) + " (recordings joined?): following " + pid_hex(x.to) + " (" + x.found_by +
                ")");
  if (s.pid_switch_count > s.pid_switches.size())
    w.push_back(std::to_string(s.pid_switch_count - s.pid_switches.size()) + " more PID switches not listed");
  return w;
}

std::vector<std::string> reader_notes(const ts::ReaderStats& r, const std::string& fate) {
  std::vector<std::string> out;
  if (r.bytes_skipped > 0)
    out.push_back(std::to_string(r.bytes_skipped) + " bytes skipped to find the packets" +
                  (r.sync_losses > 0
                       ? " at " + std::to_string(r.sync_losses) + " sync loss" +
                             (r.sync_losses > 1 ? "es" : "") + " (damaged or cut packets" +
                             (r.first_loss_byte ? std::string(r.sync_losses > 1 ? "; the first" : "") +
                                                      " at packet " + std::to_string(r.first_loss_packet) +
                                                      " (byte " + std::to_string(*r.first_loss_byte) + ")"
                                                : std::string()) +
                             ")"
                       : " (before the first packet)") +
                  ": " + fate);
  if (r.trailing_bytes > 0)
    out.push_back("the input ends in a cut packet: its " + std::to_string(r.trailing_bytes) + " bytes are " +
                  fate);
  return out;
}

void say_replaced_motion(const std::string& in, const ts::MuxStats& s) {
  for (std::uint16_t p : s.replaced_pids)
    std::fprintf(stderr, "signts mux: %s: the motion stream on PID %s of programme %u taken out%s\n",
                 in.c_str(), pid_hex(p).c_str(), s.program,
                 p == s.pid ? "; the new one goes on its PID" : "");
}

void add_replaced_motion_json(Json& j, const ts::MuxStats& s) {
  j["replaced_pids"] = Json(std::vector<Json>(s.replaced_pids.begin(), s.replaced_pids.end()));
  j["replaced_packets"] = s.replaced_packets;
}

}  // namespace signts::tools
