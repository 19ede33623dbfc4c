// SPDX-License-Identifier: MIT
// signts send: clips -> live UDP stream (docs/format/udp.md, docs/tools/send.md).
#include <cerrno>
#include <cmath>
#include <cstring>
#include <set>
#include <thread>

#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "live_common.hpp"
#include "signts/live/endpoint.hpp"
#include "signts/live/transmitter.hpp"

namespace signts::tools {
namespace {

core::Result<live::TransmitterSettings> settings_from(const ArgParser& args) {
  using core::Error;
  using core::ErrorCode;
  live::TransmitterSettings s;
  SIGNTS_ASSIGN_OR_RETURN(s.compressed, codec_config_from(args));
  const auto to = args.get("to"), group = args.get("multicast");
  if (to && group) return Error(ErrorCode::InvalidArgument, "give --to or --multicast, not both");
  if (!to && !group) return Error(ErrorCode::InvalidArgument, "no destination: give --to HOST:PORT");
  SIGNTS_ASSIGN_OR_RETURN(const live::Endpoint e, live::parse_endpoint(to ? *to : *group));
  s.address = e.address;
  s.port = e.port;
  if (group) s.broadcast = live::BroadcastMode::Multicast;
  if (args.has("broadcast")) {
    if (group) return Error(ErrorCode::InvalidArgument, "--broadcast and --multicast exclude each other");
    s.broadcast = live::BroadcastMode::Subnet;
  }
  if (auto ttl = args.get("ttl")) {
    auto t = parse_int(*ttl);
    if (!t || *t < 1 || *t > 255) return Error(ErrorCode::InvalidArgument, "--ttl must be in 1..255");
    if (!group) return Error(ErrorCode::InvalidArgument, "--ttl applies to --multicast");
    s.ttl = static_cast<int>(*t);
  }
  if (auto fps = args.get("fps")) {  // as generate and import take it: 25, 12.5, 29.97 or 30000/1001
    const auto r = parse_frame_rate(*fps);
    if (!r)
      return Error(ErrorCode::InvalidArgument,
                   "--fps must be a rate of 0.01 to 1000 frames/s like 25, 12.5 or 30000/1001");
    s.frame_rate.num = r->num;
    s.frame_rate.den = r->den;
  }
  if (auto t = args.get("transition")) {
    auto n = parse_int(*t);
    if (!n || *n < 0 || *n > 100) return Error(ErrorCode::InvalidArgument, "--transition must be in 0..100");
    s.transition_frames = static_cast<int>(*n);
  }
  if (auto v = args.get("clock-rate")) {
    auto x = parse_double(*v);
    if (!x || !(*x > 0 && *x <= 1000))
      return Error(ErrorCode::InvalidArgument, "--clock-rate must be in (0, 1000]");
    s.clock_rate = *x;
  }
  SIGNTS_RETURN_IF_ERROR(s.validate());
  return s;
}

std::string status_text(const live::TransmitterStats& s, double seconds) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "send: %llu frames, %llu datagrams, %llu lost, %llu late, %.1f kbit/s",
                static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.datagrams),
                static_cast<unsigned long long>(s.send_errors),
                static_cast<unsigned long long>(s.late_frames),
                seconds > 0 ? static_cast<double>(s.bytes) * 8 / 1000 / seconds : 0.0);
  return buf;
}

void report(const live::Transmitter& tx, const live::TransmitterStats& s, double seconds) {
  Json j = json_report("send");
  j["codec"] = codec::codec_name(tx.settings().compressed->codec);
  j["fps"] = round_to(tx.settings().frame_rate.fps(), 3);
  j["to"] = tx.settings().address + ":" + std::to_string(tx.settings().port);
  j["frames"] = s.frames;
  j["clip_frames"] = s.clip_frames;
  j["clips_sent"] = s.clips_sent;
  j["datagrams"] = s.datagrams;
  j["bytes"] = s.bytes;
  j["headers"] = s.headers;
  j["access_units"] = s.access_units;
  j["late_frames"] = s.late_frames;
  j["send_errors"] = s.send_errors;
  j["max_datagram"] = s.max_datagram;
  j["seconds"] = round_to(seconds, 3);
  j["kbps"] = round_to(seconds > 0 ? static_cast<double>(s.bytes) * 8 / 1000 / seconds : 0.0, 2);
  print_json(j);
}

}  // namespace

int cmd_send(int argc, char** argv) {
  ArgParser args("send", "CLIP... --to HOST:PORT [options]",
                 "Send motion clips live over UDP, one access unit per datagram of at most 512 bytes.");
  args.option("to", 0, "HOST:PORT", "receiver (or subnet broadcast address with --broadcast)")
      .flag("broadcast", 0, "send to a subnet broadcast address (SO_BROADCAST)")
      .option("multicast", 0, "GROUP:PORT", "send to an IPv4 multicast group instead of --to")
      .option("ttl", 0, "N", "multicast TTL (default 1)")
      .option("fps", 0, "RATE", "frames per second: 25, 12.5, 29.97 or 30000/1001 (default 25)")
      .option("speed", 0, "X", "play the clips X times as fast (default 1; 1 sends their frames unchanged)")
      .option("transition", 0, "N", "eased frames between clips and the rest pose (default 4)")
      .flag("loop", 0, "queue the clips again whenever they have all been sent")
      .option("duration", 0, "S", "stop after S seconds (default: when the clips are sent)")
      .option("clock-rate", 0, "X", "run the stream clock X times as fast as real time (tests; default 1)")
      .flag("json", 0, "print a JSON report on stdout at the end");
  add_codec_options(args);
  args.epilog(
      "The rest pose is sent before, between and after the clips. Ctrl-C stops cleanly.\n"
      "Example:\n  signts send clip.baf --to 127.0.0.1:5000 --codec v2 --loop");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().empty()) return fail("send", "give at least one clip", kExitUsage);
  auto settings = settings_from(args);
  if (!settings) return fail("send", settings.error().detail, kExitUsage);
  double speed = 1.0, duration = 0;
  if (!number_option(args, "speed", 0.01, 100, speed))
    return fail("send", "--speed must be in (0.01, 100]", kExitUsage);
  if (!number_option(args, "duration", 0, 1e9, duration))
    return fail("send", "--duration must be a positive number of seconds", kExitUsage);
  const bool loop = args.has("loop");

  // What the importer says (a picture turned upright, a Z-up world turned),
  // once a clip, not again on every --loop.
  const bool quiet = args.verbosity() < 0;
  std::set<std::string> told;
  live::Transmitter tx;
  tx.set_clip_loader(
      [quiet, &told](const std::string& p) { return load_clip(p, "send", quiet || !told.insert(p).second); });
  if (auto r = tx.set_settings(*settings); !r) return fail("send", r.error().detail, kExitUsage);
  for (const auto& path : args.positionals())
    if (auto r = tx.play_animation(path, speed); !r) return fail("send", r.error(), kExitBadInput);
  std::atomic<bool> requeue{false};
  tx.on_animation_sent([&](std::size_t remaining) {
    if (loop && remaining == 0) requeue = true;
  });
  install_stop_signals();
  if (auto r = tx.start(); !r) return fail("send", r.error(), exit_code_for(r.error()));

  StatusLine status(args.verbosity() >= 0);
  const auto t_start = std::chrono::steady_clock::now();
  const std::size_t clips = args.positionals().size();
  std::uint64_t done_at_frame = 0;
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    const auto s = tx.stats();
    status.show(status_text(s, elapsed));
    if (stop_requested() || (duration > 0 && elapsed >= duration)) break;
    if (requeue.exchange(false))
      for (const auto& path : args.positionals()) (void)tx.play_animation(path, speed);
    // Without --loop or --duration: stop once every clip and the easing back to rest went out.
    if (!loop && duration == 0 && s.clips_sent >= clips) {
      if (done_at_frame == 0) done_at_frame = s.frames;
      if (s.frames >= done_at_frame + static_cast<std::uint64_t>(tx.settings().transition_frames) + 1) break;
    }
  }
  tx.stop();
  status.done();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const auto s = tx.stats();
  if (args.has("json")) report(tx, s, seconds);
  if (s.send_errors > 0) {
    // The kernel refuses a broadcast address without SO_BROADCAST with EACCES.
    const bool denied = s.first_problem.find(std::strerror(EACCES)) != std::string::npos;
    return fail("send",
                s.first_problem + (denied && !args.has("broadcast") && !args.has("multicast")
                                       ? " (a broadcast address: give --broadcast)"
                                       : ""),
                kExitOutput);
  }
  return kExitOk;
}

}  // namespace signts::tools
