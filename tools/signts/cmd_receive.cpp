// SPDX-License-Identifier: MIT
// signts receive: live UDP stream -> BAF, .sgn or video (docs/tools/receive.md).
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "live_common.hpp"
#include "sibling.hpp"
#include "signts/codec/baf.hpp"
#include "signts/core/file.hpp"
#include "signts/import/pose_export.hpp"
#include "signts/live/endpoint.hpp"
#include "signts/live/receiver.hpp"

namespace signts::tools {
namespace {

/// What the receiving thread hands to the command (guarded by `mu`).
struct Collected {
  std::mutex mu;
  std::vector<live::DecodedPose> poses;
  std::vector<std::uint8_t> es;  ///< .sgn bytes: units in arrival order, from the first header on
  bool have_header = false;
  // One clip, one .sgn: one frame rate and one skeleton, the first stream's.
  // A later session (a sender restarted) with another is left out of both.
  std::optional<codec::StreamHeader> first;
  bool es_on = true;                  ///< the current stream fits the first
  std::uint64_t frames_left_out = 0;  ///< decoded frames of a stream that does not
};

// Whether a stream of header `h` can join a clip of the first one's.
bool fits(const codec::StreamHeader& first, const codec::StreamHeader& h) {
  return first.rate == h.rate && first.lengths == h.lengths && first.positions == h.positions;
}

std::string status_text(const live::ReceiverStats& s, double seconds) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "receive: %llu frames, %llu datagrams, %llu lost, %llu late, %.1f kbit/s",
                static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.datagrams),
                static_cast<unsigned long long>(s.datagrams_lost),
                static_cast<unsigned long long>(s.late_frames + s.late_datagrams),
                seconds > 0 ? static_cast<double>(s.bytes) * 8 / 1000 / seconds : 0.0);
  return buf;
}

/// The decoded frames as a clip; frames lost within a session hold the last pose.
codec::Clip clip_of(const std::vector<live::DecodedPose>& poses, const codec::StreamHeader& h,
                    std::size_t max_frames, std::uint64_t& held) {
  codec::Clip c;
  c.rate = h.rate;
  for (std::size_t b = 0; b < codec::kBoneCount; ++b) {
    c.skeleton.rest[b].length = h.lengths[b];
    c.skeleton.rest[b].position = h.positions[b];
  }
  c.set_meta("source", "received " + codec::codec_name(h.codec) + " stream");
  // A later session numbers its frames from 0 again: its PTS go on from the
  // frame after the last one written (they went back to 0).
  const auto frame_pts = [&](std::int64_t n) {
    return static_cast<std::int64_t>(static_cast<double>(n) * 90000.0 * h.rate.den / h.rate.num + 0.5);
  };
  std::int64_t base = 0;
  for (std::size_t i = 0; i < poses.size() && c.frames.size() < max_frames; ++i) {
    if (i > 0 && poses[i].session == poses[i - 1].session) {
      for (auto n = poses[i - 1].frame_number + 1; n < poses[i].frame_number && c.frames.size() < max_frames;
           ++n) {
        codec::Frame f = c.frames.back();
        f.pts_90k = base + frame_pts(n);
        c.frames.push_back(std::move(f));
        ++held;
      }
    } else if (i > 0 && c.frames.back().pts_90k) {
      base = *c.frames.back().pts_90k + frame_pts(1) - frame_pts(poses[i].frame_number);
    }
    if (c.frames.size() < max_frames) {
      codec::Frame f = poses[i].frame;
      if (f.pts_90k) f.pts_90k = *f.pts_90k + base;
      c.frames.push_back(std::move(f));
    }
  }
  return c;
}

void report(const live::ReceiverStats& s, double seconds, std::uint64_t written, std::uint64_t held,
            const std::optional<codec::StreamHeader>& h) {
  Json j = json_report("receive");
  j["codec"] = h ? codec::codec_name(h->codec) : "";
  j["fps"] = h ? round_to(h->rate.fps(), 3) : 0.0;
  j["frames"] = s.frames;
  j["frames_written"] = written;
  j["held_frames"] = held;
  j["datagrams"] = s.datagrams;
  j["bytes"] = s.bytes;
  j["datagrams_lost"] = s.datagrams_lost;
  j["frames_lost"] = s.frames_lost;
  j["late_frames"] = s.late_frames;
  j["late_datagrams"] = s.late_datagrams;
  j["duplicates"] = s.duplicates;
  j["incomplete_units"] = s.incomplete_units;
  j["bad"] = s.bad;
  j["oversize"] = s.oversize;
  j["foreign"] = s.foreign;
  j["stray"] = s.stray;
  Json others = Json::array();
  for (const auto& o : s.other_senders)
    others.push_back({{"endpoint", o.endpoint}, {"datagrams", o.datagrams}});
  j["other_senders"] = others;
  j["sessions"] = s.sessions;
  j["headers"] = s.headers;
  j["access_units"] = s.access_units;
  j["skipped_units"] = s.skipped_units;
  j["damaged_units"] = s.damaged_units;
  j["max_datagram"] = s.max_datagram;
  j["seconds"] = round_to(seconds, 3);
  j["kbps"] = round_to(seconds > 0 ? static_cast<double>(s.bytes) * 8 / 1000 / seconds : 0.0, 2);
  if (!s.first_problem.empty()) j["first_problem"] = s.first_problem;
  print_json(j);
}

core::Result<live::ReceiverSettings> settings_from(const ArgParser& args) {
  live::ReceiverSettings s;
  SIGNTS_ASSIGN_OR_RETURN(const live::Endpoint e, live::parse_endpoint(args.get_or("listen", ":5000")));
  s.port = e.port;
  if (live::is_multicast(e.address))
    s.group = e.address;
  else
    s.bind_address = e.address;
  if (auto from = args.get("from")) SIGNTS_RETURN_IF_ERROR(s.accept_only(*from));
  SIGNTS_RETURN_IF_ERROR(s.validate());
  return s;
}

int write_outputs(const ArgParser& args, Collected& c, const codec::StreamHeader& h, std::size_t max_frames,
                  std::uint64_t& written, std::uint64_t& held) {
  const auto baf = args.get("output"), es = args.get("es"), render = args.get("render");
  if (es)
    if (auto r = core::write_file_atomic(*es, c.es); !r) return fail("receive", r.error(), kExitOutput);
  if (!baf && !render) return kExitOk;
  const codec::Clip clip = clip_of(c.poses, h, max_frames, held);
  written = clip.frames.size();
  const bool as_pose = baf && names_pose_file(*baf);
  if (baf)
    if (auto r = as_pose ? import::export_pose(clip, *baf) : codec::write_baf(*baf, clip); !r)
      return fail("receive", r.error(), kExitOutput);
  if (!render) return kExitOk;
  const std::string tmp = *render + ".receive.baf";
  if (auto r = codec::write_baf(tmp, clip); !r) return fail("receive", r.error(), kExitOutput);
  std::vector<std::string> a = {tmp, "-o", *render};
  if (args.verbosity() < 0) a.push_back("-q");
  const int rc = run_sibling("signts-render", a);
  std::filesystem::remove(tmp);
  if (rc != kExitOk)
    return fail("receive", "rendering " + *render + " failed (signts-render exit " + std::to_string(rc) + ")",
                rc);
  return kExitOk;
}

/// Warnings for what the receiver ignored: other senders, stray sessions.
void warn_ignored(const live::ReceiverStats& s) {
  for (const auto& o : s.other_senders)
    warn("receive", "datagrams from " + o.endpoint + " ignored: another sender (" +
                        std::to_string(o.datagrams) + " datagrams)");
  if (s.stray > 0)
    warn("receive",
         std::to_string(s.stray) +
             " datagrams of another session ignored: it never continued (docs/format/udp.md §1.6)");
}

/// Why nothing decodable came, for the error line.
std::string nothing_received(const live::ReceiverStats& s, std::uint16_t port) {
  std::string why = "no decodable motion received on port " + std::to_string(port) + " (" +
                    std::to_string(s.datagrams) + " datagrams";
  if (s.datagrams > 0 && s.foreign == s.datagrams) {
    why += ", all from other senders than --from:";
    for (const auto& o : s.other_senders) why += " " + o.endpoint;
  } else if (!s.first_problem.empty()) {
    why += "; first problem: " + s.first_problem;
  }
  return why + ")";
}

/// Fails at once (as ffmpeg does) when an output cannot be created: its
/// temporary is made and removed again, so a missing directory, a directory
/// given as the file or a read-only place is found before anything is received.
core::Result<void> check_output(const std::string& path) {
  if (path.find('%') != std::string::npos) {  // a frame pattern: its directory must exist
    const auto dir = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
      return core::Error(core::ErrorCode::Io, path + ": cannot create: no directory " + dir.string());
    return {};
  }
  SIGNTS_ASSIGN_OR_RETURN(auto probe, core::AtomicFile::create(path));
  (void)probe;  // never committed: the destructor removes the temporary
  return {};
}

core::Result<void> check_outputs(const ArgParser& args) {
  for (const char* name : {"output", "es", "render"})
    if (auto path = args.get(name); path && *path != "-") SIGNTS_RETURN_IF_ERROR(check_output(*path));
  if (auto render = args.get("render")) SIGNTS_RETURN_IF_ERROR(check_output(*render + ".receive.baf"));
  return {};
}

/// --view: the window is signts-view's (it has the receiver inside); one socket, so no files too.
int view_instead(const ArgParser& args, bool files) {
  if (files) return fail("receive", "--view cannot be combined with -o, --es or --render", kExitUsage);
  std::vector<std::string> a = {"udp://" + args.get_or("listen", ":5000")};
  if (auto from = args.get("from")) a.insert(a.end(), {"--from", *from});
  if (auto n = args.get("frames")) a.insert(a.end(), {"--frames", *n});
  if (args.has("json")) a.push_back("--json");
  if (args.has("duration"))
    return fail("receive", "--view stops on --frames N or when the window closes", kExitUsage);
  return exec_sibling("signts-view", a);
}

}  // namespace

int cmd_receive(int argc, char** argv) {
  ArgParser args("receive",
                 "--listen [ADDR]:PORT (-o OUT.baf | --es OUT.sgn | --render OUT.mp4 | --view) [options]",
                 "Receive a live motion stream over UDP (docs/format/udp.md) and save or render it.");
  args.option("listen", 'l', "[ADDR]:PORT",
              "port (and local or multicast address) to listen on (default :5000)")
      .option("from", 0, "ADDR[:PORT]",
              "accept datagrams from this sender only (default: the first sender heard)")
      .option("output", 'o', "FILE",
              "write the decoded frames as a BAF clip, or CLIP.pose keypoints (lost frames hold the pose)")
      .option("es", 0, "FILE", "write the received stream units as a .sgn stream")
      .option("render", 0, "FILE", "render the received signer (.mp4 or frames/%05d.png)")
      .flag("view", 0, "show the stream in a window instead (runs `signts view udp://ADDR:PORT`)")
      .option("duration", 0, "S", "stop after S seconds")
      .option("frames", 0, "N", "stop after N decoded frames")
      .flag("json", 0, "print a JSON report on stdout at the end")
      .epilog(
          "Ctrl-C or SIGTERM stops and finalizes the outputs.\n"
          "Example:\n  signts receive --listen :5000 -o received.baf --frames 250");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (!args.positionals().empty()) return fail("receive", "no positional arguments expected", kExitUsage);
  const bool files = args.has("output") || args.has("es") || args.has("render");
  if (args.has("view")) return view_instead(args, files);
  if (!files) return fail("receive", "give -o OUT.baf, --es OUT.sgn, --render OUT.mp4 or --view", kExitUsage);
  double duration = 0;
  std::size_t max_frames = SIZE_MAX;
  if (!number_option(args, "duration", 0, 1e9, duration))
    return fail("receive", "--duration must be a positive number of seconds", kExitUsage);
  if (auto v = args.get("frames")) {
    auto n = parse_int(*v);
    if (!n || *n < 1) return fail("receive", "--frames must be a positive count", kExitUsage);
    max_frames = static_cast<std::size_t>(*n);
  }
  auto settings = settings_from(args);
  if (!settings) return fail("receive", settings.error().detail, kExitUsage);

  if (auto r = core::check_outputs_differ({{"-o", args.get_or("output", "")},
                                           {"--es", args.get_or("es", "")},
                                           {"--render", args.get_or("render", "")}});
      !r)
    return fail("receive", r.error(), kExitUsage);
  if (auto r = check_outputs(args); !r) return fail("receive", r.error(), kExitOutput);

  live::Receiver rx;
  (void)rx.set_settings(*settings);
  Collected c;
  const bool keep_poses = args.has("output") || args.has("render");
  rx.on_frame([&](const live::DecodedPose& p) {
    if (!keep_poses) return;
    const auto h = rx.header();
    std::lock_guard l(c.mu);
    if (h && !c.first) c.first = *h;
    if (h && !fits(*c.first, *h)) {
      ++c.frames_left_out;
      return;
    }
    if (c.poses.size() < max_frames) c.poses.push_back(p);
  });
  rx.on_unit([&](const live::ReceivedUnit& u) {
    std::lock_guard l(c.mu);
    if (u.type == codec::UnitType::StreamHeader) {
      c.have_header = true;
      if (auto h = codec::parse_stream_header(u.payload)) {
        if (!c.first) c.first = *h;
        c.es_on = fits(*c.first, *h);
      }
    }
    if (c.have_header && c.es_on && args.has("es")) codec::append_unit(c.es, u.type, u.payload);
  });
  install_stop_signals();
  if (auto r = rx.start(); !r) return fail("receive", r.error(), kExitOutput);
  StatusLine status(args.verbosity() >= 0);
  const auto t_start = std::chrono::steady_clock::now();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    const auto s = rx.stats();
    status.show(status_text(s, elapsed));
    if (stop_requested() || (duration > 0 && elapsed >= duration) || s.frames >= max_frames) break;
  }
  rx.stop();
  status.done();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const auto s = rx.stats();
  const auto header = rx.header();
  std::uint64_t written = 0, held = 0;
  if (!header || s.frames == 0) {
    if (args.has("json")) report(s, seconds, 0, 0, header);
    return fail("receive", nothing_received(s, settings->port), kExitBadInput);
  }
  if (args.verbosity() >= 0) warn_ignored(s);
  std::lock_guard l(c.mu);
  if (c.frames_left_out > 0 && args.verbosity() >= 0)
    warn("receive",
         std::to_string(c.frames_left_out) +
             " frames of a later stream with another frame rate or skeleton are left out of the clip "
             "and of --es (one clip has one rate and skeleton: the first stream's)");
  if (const int rc = write_outputs(args, c, c.first.value_or(*header), max_frames, written, held);
      rc != kExitOk)
    return rc;
  held += s.held_frames;  // repeated by the decoder (v4 §7), already among the decoded frames
  if (held > 0 && args.verbosity() >= 0)
    warn("receive", std::to_string(held) + " of " + std::to_string(written > 0 ? written : s.frames) +
                        " frames hold the last pose (" + std::to_string(s.frames_lost) + " frames lost" +
                        (s.held_frames > 0 ? "; v4 holds until the next key frame" : "") + ")");
  if (args.has("json")) report(s, seconds, written, held, header);
  return kExitOk;
}

}  // namespace signts::tools
