// SPDX-License-Identifier: MIT
// signts view: the signing avatar in a window (GLFW), from a clip, a .sgn, a
// TS or a live UDP stream (docs/tools/view.md). In signts-view, which links
// libGL and no OSMesa (render/CMakeLists.txt).
#include <cmath>
#include <thread>

#include "cli.hpp"
#include "codec_options.hpp"
#include "commands.hpp"
#include "json_out.hpp"
#include "signts/codec/stream_decoder.hpp"
#include "signts/core/file.hpp"
#include "signts/live/endpoint.hpp"
#include "signts/live/receiver.hpp"
#include "signts/ts/demux.hpp"
#include "signts/ts/io.hpp"
#include "view_window.hpp"

namespace signts::tools {
namespace {
constexpr const char* kCmd = "view";

/// A transport stream's motion, decoded (the viewer holds the whole clip).
core::Result<codec::Clip> load_ts(const std::string& path) {
  SIGNTS_ASSIGN_OR_RETURN(auto src, ts::FileSource::open(path));
  SIGNTS_ASSIGN_OR_RETURN(auto reader, ts::PacketReader::open(*src));
  codec::StreamDecoder decoder;
  codec::Clip clip;
  auto stats = ts::demux_motion(reader, {}, [&](ts::DemuxedUnit&& u) -> core::Result<void> {
    if (!u.has_pts)  // timed on from the last access unit
      decoder.push_continued(u.payload, clip.frames);
    else
      decoder.push(u.payload, u.pts.ticks, clip.frames);
    return {};
  });
  if (!stats) return stats.error().file.empty() ? stats.error().in_file(path) : stats.error();
  if (!decoder.header() || clip.frames.empty())
    return core::Error(core::ErrorCode::NotFound, "no decodable motion frames").in_file(path);
  clip.rate = decoder.header()->rate;
  for (std::size_t b = 0; b < codec::kBoneCount; ++b) {
    clip.skeleton.rest[b].length = decoder.header()->lengths[b];
    clip.skeleton.rest[b].position = decoder.header()->positions[b];
  }
  return clip;
}

bool is_ts(const std::string& path) {
  auto src = ts::FileSource::open(path);
  return src && ts::PacketReader::open(**src).ok();
}

std::string invalid_groups(const codec::Frame& f) {
  std::string s;
  const char* names[] = {"BODY", "FACE", "LEFT HAND", "RIGHT HAND"};
  for (unsigned g = 0; g < codec::kGroupCount; ++g)
    if (!f.group_valid(static_cast<codec::Group>(g)))
      s += std::string(s.empty() ? "  INVALID: " : " ") + names[g];
  return s;
}

Json vec(glm::vec3 v) { return Json::array({round_to(v.x, 4), round_to(v.y, 4), round_to(v.z, 4)}); }

struct Playback {
  std::optional<codec::Clip> clip;        // file input
  std::unique_ptr<live::Receiver> live_;  // udp input
  bool playing = true;
  std::int64_t index = 0;  // clip: the frame shown next
  std::int64_t shown_index = -1;
  codec::Frame frame;
  std::string label;

  double fps() const {
    if (clip) return clip->rate.fps();
    auto h = live_->header();
    return h ? h->rate.fps() : 25.0;
  }
  const codec::Skeleton& skeleton() const { return clip ? clip->skeleton : codec::Skeleton::standard(); }
  void advance(bool step) {  // picks the frame to show now
    if (clip) {
      const auto n = static_cast<std::int64_t>(clip->frames.size());
      shown_index = std::min(index, n - 1);
      frame = clip->frames[static_cast<std::size_t>(shown_index)];
      if (playing || step) index = std::min(index + 1, n - 1 + 1);
      label = "FRAME " + std::to_string(shown_index) + "/" + std::to_string(n) + invalid_groups(frame);
      return;
    }
    auto p = live_->latest();
    frame = p ? p->frame : codec::rest_frame(codec::Skeleton::standard());
    shown_index = p ? p->frame_number : -1;
    const auto s = live_->stats();
    label = "FRAME " + (p ? std::to_string(p->frame_number) : std::string("-")) + "  LOST " +
            std::to_string(s.frames_lost) + invalid_groups(frame);
  }
};

int open_source(const std::string& in, const ArgParser& args, Playback& pb) {
  if (in.rfind("udp://", 0) == 0) {
    auto e = live::parse_endpoint(in.substr(6));
    if (!e) return fail(kCmd, e.error().detail, kExitUsage);
    live::ReceiverSettings s;
    s.port = e->port;
    if (live::is_multicast(e->address))
      s.group = e->address;
    else
      s.bind_address = e->address;
    if (auto from = args.get("from"))  // ADDR or ADDR:PORT, as receive takes it
      if (auto r = s.accept_only(*from); !r) return fail(kCmd, "--from: " + r.error().detail, kExitUsage);
    pb.live_ = std::make_unique<live::Receiver>();
    if (auto r = pb.live_->set_settings(s); !r) return fail(kCmd, r.error().detail, kExitUsage);
    if (auto r = pb.live_->start(); !r) return fail(kCmd, r.error(), kExitOutput);
    return kExitOk;
  }
  auto clip = is_ts(in) ? load_ts(in) : load_clip(in, kCmd, args.verbosity() < 0);
  if (!clip) return fail(kCmd, clip.error(), kExitBadInput);
  if (clip->frames.empty()) return fail(kCmd, in + ": the clip has no frames", kExitBadInput);
  pb.clip = std::move(clip).value();
  return kExitOk;
}

struct ViewRun {
  std::int64_t max_frames = -1;
  std::optional<std::string> shot;
  std::int64_t shown = 0;
  std::uint64_t keys = 0;
};

/// The window loop: a frame each period while playing, redraws on input.
int run_window(ViewWindow& w, Playback& pb, ViewRun& run) {
  bool redraw = true, step = false;
  w.on_key([&](ViewKey k) {
    ++run.keys;
    if (k == ViewKey::PlayPause) pb.playing = !pb.playing;
    if (k == ViewKey::Step) step = true;
    if (k == ViewKey::Restart) pb.index = 0, redraw = true;
    if (k == ViewKey::Quit) w.close();
  });
  w.on_mouse([&](const live::MouseEvent& e) {
    redraw = true;
    if (pb.live_) pb.live_->mouse(e);
  });
  const render::Scene scene = render::Scene::standard();
  auto due = std::chrono::steady_clock::now();
  while (!w.should_close()) {
    const auto now = std::chrono::steady_clock::now();
    const bool tick = pb.playing && now >= due;
    if (tick || step || redraw) {
      if (tick || step || pb.shown_index < 0) pb.advance(step);
      if (tick || step) ++run.shown;
      step = redraw = false;
      if (auto r = w.draw(codec::BoneSet(pb.skeleton(), pb.frame.bones), scene, pb.label); !r)
        return fail(kCmd, r.error(), kExitInternal);
      if (run.shot && run.shown == run.max_frames)
        if (auto r = render::write_png(*run.shot, w.read_pixels()); !r)
          return fail(kCmd, r.error(), kExitOutput);
      w.present();
      if (run.shown == run.max_frames) break;
      if (tick) due += std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / pb.fps()));
      if (due < now) due = now;  // after a pause, or a slow draw: no burst to catch up
    }
    w.wait_events(std::chrono::duration<double>(due - std::chrono::steady_clock::now()).count());
  }
  return kExitOk;
}

void report(const ArgParser& args, ViewWindow& w, const Playback& pb, const ViewRun& run) {
  const render::Camera c = w.orbit().camera();
  Json j = json_report(kCmd);
  j["input"] = args.positionals()[0];
  j["width"] = w.width();
  j["height"] = w.height();
  j["frames_shown"] = run.shown;
  j["frame_index"] = pb.shown_index;
  j["mouse_events"] = w.mouse_events();
  j["keys"] = run.keys;
  j["camera"] = {{"location", vec(c.location)}, {"direction", vec(c.direction)}, {"up", vec(c.up)}};
  print_json(j);
}

}  // namespace

int cmd_view(int argc, char** argv) {
  ArgParser args(kCmd, "FILE|IN.ts|udp://[ADDR]:PORT [options]",
                 "Play the signing avatar in a window at the stream's frame rate.");
  args.option("size", 0, "WxH", "window size (default 640x480)")
      .option("from", 0, "ADDR[:PORT]", "udp: accept this sender only")
      .option("frames", 0, "N", "close after N frames")
      .option("screenshot", 0, "FILE.png", "with --frames: write what the window showed last")
      .flag("json", 0, "print a JSON summary on stdout at the end")
      .epilog(
          "Mouse: left drag orbits, right (or shift-left) drag pans, the wheel zooms.\n"
          "Keys: space play/pause, right arrow or S step, R restart, Esc or Q quit.\n"
          "Example:\n  signts view clip.baf\n  signts view udp://:5000");
  if (!args.parse(argc, argv)) return args.help_requested() ? kExitOk : usage_error(args);
  if (args.positionals().size() != 1) return fail(kCmd, "give one input", kExitUsage);
  int width = 640, height = 480;
  if (auto v = args.get("size"); v && std::sscanf(v->c_str(), "%dx%d", &width, &height) != 2)
    return fail(kCmd, "--size must be WxH", kExitUsage);
  if (width < 64 || height < 64 || width > 4096 || height > 4096)
    return fail(kCmd, "--size must be 64..4096 each way", kExitUsage);
  std::int64_t max_frames = -1;
  if (auto v = args.get("frames")) {
    auto n = parse_int(*v);
    if (!n || *n < 1) return fail(kCmd, "--frames must be a positive count", kExitUsage);
    max_frames = *n;
  }
  const auto shot = args.get("screenshot");
  if (shot && max_frames < 0) return fail(kCmd, "--screenshot needs --frames N", kExitUsage);
  if (shot && !ts::is_udp_url(args.positionals()[0]))  // the PNG would replace the clip
    if (auto r = core::check_output_is_not_input(*shot, args.positionals()[0], "--screenshot"); !r)
      return fail(kCmd, r.error(), kExitUsage);
  Playback pb;
  if (const int rc = open_source(args.positionals()[0], args, pb); rc != kExitOk) return rc;
  auto win = ViewWindow::open(width, height, "signts view");
  if (!win) return fail(kCmd, win.error(), kExitOutput);
  ViewRun run;
  run.max_frames = max_frames;
  run.shot = shot;
  const int rc = run_window(**win, pb, run);
  if (pb.live_) pb.live_->stop();
  if (rc != kExitOk) return rc;
  if (args.has("json")) report(args, **win, pb, run);
  return kExitOk;
}

}  // namespace signts::tools
