// SPDX-License-Identifier: MIT
#include "signts/live/transmitter.hpp"

#include <arpa/inet.h>

#include <cmath>
#include <random>

#include "frame_source.hpp"
#include "signts/codec/baf.hpp"
#include "signts/core/file.hpp"
#include "signts/live/datagram.hpp"
#include "signts/live/endpoint.hpp"
#include "udp_socket.hpp"

namespace signts::live {
namespace {
using core::Error;
using core::ErrorCode;

std::uint8_t new_session_id() {
  static std::atomic<unsigned> last{0x100};  // never a valid id, so the first one always differs
  std::random_device rd;
  unsigned id = rd() & 0xFF;
  if (id == last.load()) id = (id + 1) & 0xFF;
  last = id;
  return static_cast<std::uint8_t>(id);
}

core::Result<codec::Clip> default_loader(const std::string& path) {
  SIGNTS_ASSIGN_OR_RETURN(auto bytes, core::read_file(path));
  if (bytes.size() >= 7 && bytes[0] == 1 &&
      std::equal(bytes.begin() + 3, bytes.begin() + 7, codec::kStreamMagic)) {
    auto d = codec::decode_stream(bytes);
    if (!d) return d.error().in_file(path);
    return codec::clip_from_stream(*d);
  }
  return codec::read_baf(path);
}

core::Result<void> check_clip(const codec::Clip& c) {
  if (c.frames.empty()) return Error(ErrorCode::InvalidArgument, "the clip has no frames");
  if (c.skeleton.bones.size() != codec::kBoneCount || !c.rate.valid())
    return Error(ErrorCode::InvalidArgument, "the clip is not a 78-bone clip with a frame rate");
  for (const auto& f : c.frames)
    if (f.bones.size() != codec::kBoneCount)
      return Error(ErrorCode::InvalidArgument, "a frame does not hold 78 bones");
  return {};
}
}  // namespace

std::int64_t frame_deadline_ns(std::int64_t n, const codec::FrameRate& rate) {
  // n × den × 1e9 / num without overflow for any n below 2^63 / (den × 1e9) × num.
  const std::int64_t per = static_cast<std::int64_t>(rate.den) * 1'000'000'000;
  const std::int64_t num = rate.num;
  return (n / num) * per + ((n % num) * per) / num;
}

core::Result<void> TransmitterSettings::validate() const {
  if (!frame_rate.valid() || frame_rate.fps() > 1000)
    return Error(ErrorCode::InvalidConfig, "frame rate must be in (0, 1000] frames per second");
  if (ttl < 1 || ttl > 255) return Error(ErrorCode::InvalidConfig, "TTL must be in 1..255");
  if (transition_frames < 0 || transition_frames > 100)
    return Error(ErrorCode::InvalidConfig, "transition frames must be in 0..100");
  if (!(clock_rate > 0 && clock_rate <= 1000))
    return Error(ErrorCode::InvalidConfig, "clock rate out of range");
  if (port == 0) return Error(ErrorCode::InvalidConfig, "destination port 0: give a port 1..65535");
  if (avatar != codec::Skeleton::standard().name)
    return Error(ErrorCode::Unsupported, "avatar '" + avatar + "': only " + codec::Skeleton::standard().name);
  SIGNTS_RETURN_IF_ERROR(parse_ipv4(address));
  if (broadcast == BroadcastMode::Multicast && !is_multicast(address))
    return Error(ErrorCode::InvalidConfig, address + " is not a multicast group (224.0.0.0/4)");
  if (!compressed)
    return Error(ErrorCode::Unsupported,
                 "uncompressed streaming: the stream format has no raw codec, and 78 x 13 floats "
                 "(4056 bytes) do not fit a 512-byte datagram");
  return compressed->validate();
}

struct Transmitter::Impl {
  mutable std::mutex mu;
  std::condition_variable cv;
  bool stop_requested = false;
  detail::FrameSource source{codec::rest_frame(codec::Skeleton::standard()), {25, 1}, 4};
  std::unique_ptr<codec::Encoder> encoder;
  std::vector<std::uint8_t> header_unit;
  detail::UdpSocket socket;
  sockaddr_in to{};
  std::uint8_t session = 0;
  std::uint16_t sequence = 0;
  std::int64_t next_au_frame = 0;
  std::chrono::steady_clock::time_point t0{};
  TransmitterStats stats;

  void send_unit(const std::vector<std::uint8_t>& unit, std::int64_t frame_number);
};

void Transmitter::Impl::send_unit(const std::vector<std::uint8_t>& unit, std::int64_t frame_number) {
  const auto datagrams =
      packetize_unit(unit, session, sequence, static_cast<std::uint16_t>(frame_number & 0xFFFF));
  sequence = static_cast<std::uint16_t>(sequence + datagrams.size());
  for (const auto& d : datagrams) {
    auto r = socket.send_to(d, to);
    std::lock_guard lock(mu);
    if (!r) {
      ++stats.send_errors;
      if (stats.first_problem.empty()) stats.first_problem = r.error().message();
      continue;
    }
    ++stats.datagrams;
    stats.bytes += d.size();
    stats.max_datagram = std::max(stats.max_datagram, d.size());
  }
}

Transmitter::Transmitter() : loader_(default_loader), impl_(std::make_unique<Impl>()) {}

Transmitter::~Transmitter() { stop(); }

core::Result<void> Transmitter::set_settings(const TransmitterSettings& s) {
  if (streaming()) return Error(ErrorCode::InvalidArgument, "settings are fixed while streaming");
  SIGNTS_RETURN_IF_ERROR(s.validate());
  settings_ = s;
  return {};
}

core::Result<void> Transmitter::play_animation(const std::string& path, double speed) {
  if (!loader_) return Error(ErrorCode::Unsupported, "no clip loader");
  SIGNTS_ASSIGN_OR_RETURN(auto clip, loader_(path));
  auto r = play_animation(std::move(clip), speed);
  if (!r) return r.error().in_file(path);
  return r;
}

core::Result<void> Transmitter::play_animation(codec::Clip clip, double speed) {
  if (!(speed > 0.01 && speed <= 100))
    return Error(ErrorCode::InvalidArgument, "speed must be in (0.01, 100]");
  SIGNTS_RETURN_IF_ERROR(check_clip(clip));
  std::lock_guard lock(impl_->mu);
  impl_->source.enqueue({std::move(clip), speed});
  return {};
}

void Transmitter::stop_all() {
  std::lock_guard lock(impl_->mu);
  impl_->source.clear();
}

std::size_t Transmitter::queued() const {
  std::lock_guard lock(impl_->mu);
  return impl_->source.queued();
}

TransmitterStats Transmitter::stats() const {
  std::lock_guard lock(impl_->mu);
  return impl_->stats;
}

std::optional<codec::StreamHeader> Transmitter::header() const {
  std::lock_guard lock(impl_->mu);
  if (!impl_->encoder) return std::nullopt;
  return impl_->encoder->header();
}

std::chrono::steady_clock::time_point Transmitter::t0() const {
  std::lock_guard lock(impl_->mu);
  return impl_->t0;
}

std::chrono::steady_clock::time_point Transmitter::deadline(std::int64_t n) const {
  const double ns = static_cast<double>(frame_deadline_ns(n, settings_.frame_rate)) / settings_.clock_rate;
  return t0() + std::chrono::nanoseconds(static_cast<std::int64_t>(ns));
}

core::Result<void> Transmitter::start() {
  if (streaming()) return Error(ErrorCode::InvalidArgument, "already streaming");
  SIGNTS_RETURN_IF_ERROR(settings_.validate());
  Impl& m = *impl_;
  // The encoder's skeleton constants and (v2/v3 without trained tables) its
  // tables come from the clips queued now.
  codec::Clip training;
  {
    std::lock_guard lock(m.mu);
    const auto& q = m.source.queue();
    if (!q.empty()) training.skeleton = q.front().clip.skeleton;
    for (const auto& c : q)
      training.frames.insert(training.frames.end(), c.clip.frames.begin(), c.clip.frames.end());
  }
  training.rate = settings_.frame_rate;
  const codec::EncoderConfig& config = *settings_.compressed;
  if (training.frames.empty()) {
    if ((config.codec == codec::CodecId::V2 || config.codec == codec::CodecId::V3) && config.tables.empty())
      return Error(ErrorCode::InvalidConfig,
                   codec::codec_name(config.codec) +
                       " needs tables: give trained tables or queue a clip before start()");
    training.frames.push_back(codec::rest_frame(training.skeleton));
  }
  SIGNTS_ASSIGN_OR_RETURN(auto encoder, codec::create_encoder(training, config));
  SIGNTS_ASSIGN_OR_RETURN(auto socket, detail::UdpSocket::open());
  if (settings_.broadcast == BroadcastMode::Subnet) SIGNTS_RETURN_IF_ERROR(socket.enable_broadcast());
  if (settings_.broadcast == BroadcastMode::Multicast)
    SIGNTS_RETURN_IF_ERROR(socket.set_multicast_ttl(settings_.ttl));
  SIGNTS_ASSIGN_OR_RETURN(const std::uint32_t addr, parse_ipv4(settings_.address));
  {
    std::lock_guard lock(m.mu);
    m.header_unit.clear();
    codec::append_unit(m.header_unit, codec::UnitType::StreamHeader,
                       codec::write_stream_header(encoder->header()));
    m.encoder = std::move(encoder);
    m.socket = std::move(socket);
    m.to = detail::make_sockaddr(addr, settings_.port);
    m.session = new_session_id();
    m.sequence = 0;
    m.next_au_frame = 0;
    m.stop_requested = false;
    m.stats = TransmitterStats{};
    m.source.configure(codec::rest_frame(training.skeleton), settings_.frame_rate,
                       settings_.transition_frames);
    m.t0 = std::chrono::steady_clock::now();
  }
  streaming_ = true;
  thread_ = std::thread([this] { run(); });
  return {};
}

void Transmitter::stop() {
  {
    std::lock_guard lock(impl_->mu);
    impl_->stop_requested = true;
  }
  impl_->cv.notify_all();
  if (thread_.joinable()) thread_.join();
  streaming_ = false;
}

// The sending loop: frame n goes at t0 + n / fps (frame_deadline_ns, no
// accumulation), the stream header before frames 0, ceil(fps), 2 ceil(fps), ...
void Transmitter::run() {
  Impl& m = *impl_;
  const auto interval = static_cast<std::int64_t>(std::max(1.0, std::ceil(settings_.frame_rate.fps())));
  const auto half_period = std::chrono::nanoseconds(
      static_cast<std::int64_t>(5e8 / (settings_.frame_rate.fps() * settings_.clock_rate)));
  std::vector<codec::AccessUnit> aus;
  std::vector<std::uint8_t> unit;
  auto send_aus = [&] {
    for (const auto& au : aus) {
      unit.clear();
      codec::append_unit(unit, codec::UnitType::AccessUnit, au);
      const std::int64_t first = m.next_au_frame;
      m.next_au_frame += static_cast<std::int64_t>(codec::frames_in_access_unit(m.encoder->header(), au));
      m.send_unit(unit, first);
      std::lock_guard lock(m.mu);
      ++m.stats.access_units;
    }
    aus.clear();
  };
  for (std::int64_t n = 0;; ++n) {
    const auto due = deadline(n);
    detail::FrameSource::Next nx;
    {
      std::unique_lock lock(m.mu);
      if (m.cv.wait_until(lock, due, [&] { return m.stop_requested; })) break;
      nx = m.source.next();
    }
    if (n % interval == 0) {
      m.send_unit(m.header_unit, n);
      std::lock_guard lock(m.mu);
      ++m.stats.headers;
    }
    m.encoder->encode(nx.frame, aus);
    send_aus();
    std::size_t remaining = 0;
    {
      std::lock_guard lock(m.mu);
      ++m.stats.frames;
      if (nx.clip_frame) ++m.stats.clip_frames;
      if (std::chrono::steady_clock::now() - due > half_period) ++m.stats.late_frames;
      if (nx.clip_finished) ++m.stats.clips_sent;
      remaining = m.source.queued();
    }
    if (nx.clip_finished && on_sent_) on_sent_(remaining);
  }
  m.encoder->flush(aus);
  send_aus();
}

}  // namespace signts::live
