// SPDX-License-Identifier: MIT
#include "signts/live/receiver.hpp"

#include <arpa/inet.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cmath>

#include "session_gate.hpp"
#include "signts/codec/stream_decoder.hpp"
#include "signts/live/datagram.hpp"
#include "signts/live/endpoint.hpp"
#include "signts/live/reassembly.hpp"
#include "udp_socket.hpp"

namespace signts::live {
namespace {
using core::Error;
using core::ErrorCode;

std::string endpoint_text(const sockaddr_in& a) {
  char text[INET_ADDRSTRLEN] = "?";
  ::inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
  return std::string(text) + ":" + std::to_string(ntohs(a.sin_port));
}

std::int64_t frame_pts(std::int64_t n, const codec::FrameRate& r) {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(n) * 90000.0 * r.den / r.num));
}
}  // namespace

core::Result<void> ReceiverSettings::validate() const {
  SIGNTS_RETURN_IF_ERROR(parse_ipv4(address));
  SIGNTS_RETURN_IF_ERROR(parse_ipv4(bind_address));
  if (avatar != codec::Skeleton::standard().name)
    return Error(ErrorCode::Unsupported, "avatar '" + avatar + "': only " + codec::Skeleton::standard().name);
  if (!group.empty() && !is_multicast(group))
    return Error(ErrorCode::InvalidConfig, group + " is not a multicast group (224.0.0.0/4)");
  return {};
}

core::Result<void> ReceiverSettings::accept_only(const std::string& from) {
  if (from.find(':') == std::string::npos) {
    address = from;
    from_port = 0;
    return {};
  }
  SIGNTS_ASSIGN_OR_RETURN(const Endpoint e, parse_endpoint(from));
  address = e.address;
  from_port = e.port;
  return {};
}

// State of the receiving thread; only `mu` guarded members are shared.
struct Receiver::Impl {
  mutable std::mutex mu;
  std::optional<DecodedPose> latest;          // guarded
  ReceiverStats shared;                       // guarded: published copy of `stats`
  std::optional<codec::StreamHeader> header;  // guarded

  detail::UdpSocket socket;
  int wake_fd = -1;
  std::uint32_t accept_from = 0;  // network order; 0 = any
  std::uint16_t accept_port = 0;  // host order; 0 = any
  detail::SessionGate gate;
  ReceiverStats stats;
  std::uint64_t lost_before = 0;  // datagrams lost in earlier sessions
  bool in_session = false;
  std::uint8_t session_id = 0;
  SequenceWindow window;
  Reassembler reassembler;
  std::unique_ptr<codec::StreamDecoder> decoder;
  std::size_t decoder_changes = 0;
  std::optional<std::int64_t> expected;  // next frame number after the last decoded unit
  std::int64_t first_decoded = 0;        // first frame of the session's first decoded unit
  std::int64_t frame_ref = 0;
  bool frame_ref_set = false;
  std::vector<codec::Frame> frames;
  std::optional<codec::Frame> last_frame;  // the session's last decoded frame
  bool after_loss = false;                 // frames repeating last_frame now are held ones
  // An access unit whose frame number jumps far ahead of the expected one
  // (docs/format/udp.md §4): held until the next one follows it.
  struct HeldJump {
    std::vector<std::uint8_t> bytes;
    std::int64_t frame = 0;
    Clock::time_point at;
  };
  std::optional<HeldJump> jump;

  void note(const std::string& what) {
    if (stats.first_problem.empty()) stats.first_problem = what;
  }
  void end_session() {
    if (!in_session) return;
    reassembler.reset();
    lost_before += window.lost_final();
    in_session = false;
  }
  void take_datagram(Receiver& r, core::ByteSpan bytes, const sockaddr_in& from, Clock::time_point at);
  void take_in_session(Receiver& r, const DatagramView& d, Clock::time_point at, const std::string& where);
  void count_foreign(const sockaddr_in& from);
  void start_session(Receiver& r, std::uint8_t id);
  void take_unit(Receiver& r, const CompleteUnit& u, Clock::time_point at);
  void take_access_unit(Receiver& r, const codec::Unit& unit, core::ByteSpan whole, std::int64_t frame,
                        Clock::time_point at);
  void publish_header();
  void sync_counters() {
    stats.datagrams_lost = lost_before + (in_session ? window.lost_final() : 0);
    stats.incomplete_units = reassembler.incomplete_units();
    stats.stray = gate.stray();
  }
};

Receiver::Receiver() : impl_(std::make_unique<Impl>()) {}
Receiver::~Receiver() { stop(); }

core::Result<void> Receiver::set_settings(const ReceiverSettings& s) {
  if (running()) return Error(ErrorCode::InvalidArgument, "settings are fixed while receiving");
  SIGNTS_RETURN_IF_ERROR(s.validate());
  settings_ = s;
  return {};
}

core::Result<void> Receiver::start() {
  if (running()) return Error(ErrorCode::InvalidArgument, "already receiving");
  SIGNTS_RETURN_IF_ERROR(settings_.validate());
  Impl& m = *impl_;
  SIGNTS_ASSIGN_OR_RETURN(auto socket, detail::UdpSocket::open());
  SIGNTS_ASSIGN_OR_RETURN(const std::uint32_t bind_addr, parse_ipv4(settings_.bind_address));
  SIGNTS_RETURN_IF_ERROR(socket.bind(bind_addr, settings_.port, !settings_.group.empty()));
  if (!settings_.group.empty()) {
    SIGNTS_ASSIGN_OR_RETURN(const std::uint32_t g, parse_ipv4(settings_.group));
    SIGNTS_RETURN_IF_ERROR(socket.join_group(g));
  }
  SIGNTS_ASSIGN_OR_RETURN(m.accept_from, parse_ipv4(settings_.address));
  m.accept_port = settings_.from_port;
  m.gate = detail::SessionGate{};
  const int wake = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake < 0) return Error(ErrorCode::Io, "eventfd failed");
  local_port_ = socket.local_port();
  m.socket = std::move(socket);
  m.wake_fd = wake;
  m.stats = ReceiverStats{};
  m.lost_before = 0;
  m.in_session = false;
  m.window = SequenceWindow{};
  m.reassembler = Reassembler{};
  {
    std::lock_guard lock(m.mu);
    m.latest.reset();
    m.header.reset();
    m.shared = m.stats;
  }
  running_ = true;
  thread_ = std::thread([this] { run(); });
  return {};
}

void Receiver::stop() {
  if (!thread_.joinable()) return;
  const std::uint64_t one = 1;
  [[maybe_unused]] const auto w = ::write(impl_->wake_fd, &one, sizeof one);
  thread_.join();
  Impl& m = *impl_;
  m.end_session();
  m.sync_counters();
  {
    std::lock_guard lock(m.mu);
    m.shared = m.stats;
  }
  ::close(m.wake_fd);
  m.wake_fd = -1;
  m.socket = detail::UdpSocket{};
  running_ = false;
}

std::optional<DecodedPose> Receiver::latest() const {
  std::lock_guard lock(impl_->mu);
  return impl_->latest;
}

ReceiverStats Receiver::stats() const {
  std::lock_guard lock(impl_->mu);
  return impl_->shared;
}

std::optional<codec::StreamHeader> Receiver::header() const {
  std::lock_guard lock(impl_->mu);
  return impl_->header;
}

void Receiver::Impl::start_session(Receiver& r, std::uint8_t id) {
  end_session();
  in_session = true;
  session_id = id;
  window = SequenceWindow{};
  decoder = std::make_unique<codec::StreamDecoder>();
  decoder_changes = 0;
  expected.reset();
  jump.reset();
  frame_ref_set = false;
  last_frame.reset();
  after_loss = false;
  ++stats.sessions;
  (void)r;
}

void Receiver::Impl::publish_header() {
  std::lock_guard lock(mu);
  header = decoder && decoder->header() ? std::optional(*decoder->header()) : std::nullopt;
}

void Receiver::Impl::count_foreign(const sockaddr_in& from) {
  ++stats.foreign;
  const std::string name = endpoint_text(from);
  for (auto& o : stats.other_senders)
    if (o.endpoint == name) {
      ++o.datagrams;
      return;
    }
  if (stats.other_senders.size() < 8) stats.other_senders.push_back({name, 1});
}

// docs/format/udp.md §2-§5: filter, parse, sender and session, sequence, fragments.
void Receiver::Impl::take_datagram(Receiver& r, core::ByteSpan bytes, const sockaddr_in& from,
                                   Clock::time_point at) {
  const std::uint64_t index = stats.datagrams++;
  stats.bytes += bytes.size();
  stats.max_datagram = std::max(stats.max_datagram, bytes.size());
  const detail::SessionGate::Sender sender{from.sin_addr.s_addr, ntohs(from.sin_port)};
  if ((accept_from != 0 && from.sin_addr.s_addr != accept_from) ||
      (accept_port != 0 && sender.port != accept_port) || gate.other(sender, at)) {
    count_foreign(from);
    return;
  }
  const std::string where = "datagram " + std::to_string(index) + " from " + endpoint_text(from);
  if (bytes.size() > kMaxDatagram) {
    ++stats.oversize;
    note(where + ": " + std::to_string(bytes.size()) + " bytes (at most 512)");
    return;
  }
  auto d = parse_datagram(bytes);
  if (!d) {
    ++stats.bad;
    note(where + ": " + d.error().message());
    return;
  }
  if (gate.sender(sender, at) == detail::SessionGate::SenderVerdict::Switched) end_session();
  const auto current = in_session ? std::optional(session_id) : std::nullopt;
  switch (gate.session(current, d->header.session_id, d->header.sequence, bytes, at)) {
    case detail::SessionGate::SessionVerdict::Held:
      return;
    case detail::SessionGate::SessionVerdict::Continue:
      break;
    case detail::SessionGate::SessionVerdict::NewSession: {
      start_session(r, d->header.session_id);
      const auto proven = gate.take_proven();
      if (proven.empty()) break;
      for (const auto& h : proven)  // this datagram is the last of them
        if (auto p = parse_datagram(h.bytes)) take_in_session(r, *p, h.at, where);
      return;
    }
  }
  take_in_session(r, *d, at, where);
}

void Receiver::Impl::take_in_session(Receiver& r, const DatagramView& d, Clock::time_point at,
                                     const std::string& where) {
  std::int64_t seq = 0;
  switch (window.arrive(d.header.sequence, &seq)) {
    case SequenceVerdict::Duplicate:
      ++stats.duplicates;
      return;
    case SequenceVerdict::Late:
      ++stats.late_datagrams;
      return;
    case SequenceVerdict::Jump:
      ++stats.bad;
      note(where + ": sequence number " + std::to_string(d.header.sequence) +
           " jumps over 1024 ahead of the session's; dropped unless the next datagram follows it");
      return;
    case SequenceVerdict::New:
      break;
  }
  if (!d.header.fragmented) {
    take_unit(r, CompleteUnit{{d.payload.begin(), d.payload.end()}, seq, d.header.frame_number}, at);
    return;
  }
  const auto before = reassembler.inconsistent();
  auto unit = reassembler.push(d.header, seq, d.payload);
  if (reassembler.inconsistent() != before) {
    ++stats.bad;
    note(where + ": fragment disagrees with the others of its unit");
  }
  if (unit) take_unit(r, *unit, at);
}

void Receiver::Impl::take_unit(Receiver& r, const CompleteUnit& u, Clock::time_point at) {
  auto units = codec::split_units(u.bytes);
  if (!units || units->size() != 1) {
    ++stats.bad;
    note("unit at sequence " + std::to_string(u.first_sequence & 0xFFFF) + ": " +
         (units ? "not exactly one unit" : units.error().message()));
    return;
  }
  const std::int64_t frame = frame_ref_set ? unwrap16(u.frame_number, frame_ref) : u.frame_number;
  const codec::Unit& unit = units->front();
  const auto accept = [&](std::int64_t f) {
    frame_ref = std::max(frame_ref_set ? frame_ref : f, f);
    frame_ref_set = true;
  };
  if (unit.type == codec::UnitType::AccessUnit) {
    // More than 10 s of frames ahead of the expected one: a sender that
    // paused, or one corrupt or forged frame number (which made the BAF
    // hold 20 000 frames and every later unit "late"). Taken once the next
    // unit follows it within 10 s; else dropped.
    const codec::StreamHeader* h = decoder->header();
    const std::int64_t far = h ? static_cast<std::int64_t>(std::ceil(10 * h->rate.fps())) : 0;
    if (jump) {  // the unit held: taken first when this one follows it, else dropped
      HeldJump j = std::move(*jump);
      jump.reset();
      if (frame > j.frame && frame - j.frame <= far) {
        accept(j.frame);
        if (auto held = codec::split_units(j.bytes); held && held->size() == 1)
          take_access_unit(r, held->front(), j.bytes, j.frame, j.at);
      } else {
        ++stats.bad;
        note("unit of frame " + std::to_string(j.frame) + ": frame number far ahead, not followed: dropped");
      }
    }
    if (h && expected && frame > *expected + far) {
      jump = HeldJump{u.bytes, frame, at};
      return;
    }
    accept(frame);
    take_access_unit(r, unit, u.bytes, frame, at);
    return;
  }
  accept(frame);
  frames.clear();
  const auto bad_before = decoder->stats().bad_headers;
  decoder->push(u.bytes, std::nullopt, frames);
  const auto* h = decoder->header();
  if (decoder->stats().bad_headers != bad_before) {
    // Rejected (a bit error under the CRC): not passed on, so that an --es
    // file or the live mux never carries a header a decoder refuses.
    ++stats.damaged_units;
    note(decoder->stats().first_problem);
    return;
  }
  ++stats.headers;
  if (r.on_unit_)
    r.on_unit_(ReceivedUnit{unit.type,
                            {unit.payload.begin(), unit.payload.end()},
                            frame,
                            0,
                            h ? frame_pts(frame, h->rate) : 0,
                            at});
  if (decoder->stats().decoder_changes == decoder_changes) return;
  const bool new_session = decoder_changes == 0;
  decoder_changes = decoder->stats().decoder_changes;
  ++stats.stream_starts;
  publish_header();
  if (r.on_started_) r.on_started_(StreamStarted{new_session, session_id, h->codec, h->rate});
}

void Receiver::Impl::take_access_unit(Receiver& r, const codec::Unit& unit, core::ByteSpan whole,
                                      std::int64_t frame, Clock::time_point at) {
  const codec::StreamHeader* h = decoder->header();
  if (!h) {
    ++stats.skipped_units;
    return;
  }
  const auto count = static_cast<std::int64_t>(codec::frames_in_access_unit(*h, unit.payload));
  if (expected && frame < *expected) {
    // It arrived behind a later unit: its frames were counted lost then; now they are late.
    stats.late_frames += static_cast<std::uint64_t>(count);
    if (frame >= first_decoded) stats.frames_lost -= std::min<std::uint64_t>(stats.frames_lost, count);
    return;
  }
  if (!expected) first_decoded = frame;
  if (expected && frame > *expected) {
    after_loss = true;
    stats.frames_lost += static_cast<std::uint64_t>(frame - *expected);
    if (r.on_loss_)
      r.on_loss_(LossEvent{*expected, frame - *expected, static_cast<double>(*expected) / h->rate.fps()});
  }
  expected = frame + count;
  const codec::FrameRate rate = h->rate;
  if (r.on_unit_)
    r.on_unit_(ReceivedUnit{unit.type,
                            {unit.payload.begin(), unit.payload.end()},
                            frame,
                            static_cast<std::size_t>(count),
                            frame_pts(frame, rate),
                            at});
  frames.clear();
  const auto damaged = decoder->stats().damaged_units;
  decoder->push(whole, frame_pts(frame, rate), frames);
  if (decoder->stats().damaged_units != damaged) {
    ++stats.damaged_units;
    after_loss = true;
    stats.frames_lost += static_cast<std::uint64_t>(count);
    note(decoder->stats().first_problem);
    return;
  }
  ++stats.access_units;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    DecodedPose p;
    p.frame = std::move(frames[k]);
    p.frame_number = frame + static_cast<std::int64_t>(k);
    p.time_s = static_cast<double>(p.frame_number) / rate.fps();
    p.arrival = at;
    p.session = stats.sessions;
    // A decoder that holds after a loss (v4 §7) repeats the last pose exactly;
    // the first frame that differs is decoded again. v1-v3 never hold: their
    // frames that repeat a pose after a loss are the signer standing still.
    after_loss = after_loss && h->codec == codec::CodecId::V4 && last_frame &&
                 p.frame.bones == last_frame->bones && p.frame.valid == last_frame->valid;
    p.held = after_loss;
    if (p.held) ++stats.held_frames;
    last_frame = p.frame;
    ++stats.frames;
    if (r.on_frame_) r.on_frame_(p);
    std::lock_guard lock(mu);
    latest = std::move(p);
  }
}

void Receiver::run() {
  Impl& m = *impl_;
  std::vector<std::uint8_t> buf(2048);
  for (;;) {
    sockaddr_in from{};
    auto got = m.socket.receive(buf.data(), buf.size(), from, std::chrono::milliseconds(200), m.wake_fd);
    if (!got) {
      m.note(got.error().message());
      break;
    }
    std::uint64_t wake = 0;
    if (::read(m.wake_fd, &wake, sizeof wake) == sizeof wake) break;
    if (!*got) continue;
    const std::size_t n = **got;
    m.take_datagram(*this, core::ByteSpan(buf.data(), std::min(n, buf.size())), from, Clock::now());
    if (n > buf.size()) {  // MSG_TRUNC: the true size was larger than the buffer
      m.stats.max_datagram = std::max(m.stats.max_datagram, n);
      m.stats.bytes += n - buf.size();
    }
    m.sync_counters();
    std::lock_guard lock(m.mu);
    m.shared = m.stats;
  }
}

}  // namespace signts::live
