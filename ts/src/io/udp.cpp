// SPDX-License-Identifier: MIT
// TS over UDP: URL parsing, UdpSource, UdpOutput (docs/design/ts-over-udp.md).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "signts/ts/io.hpp"
#include "signts/ts/packet.hpp"

namespace signts::ts {

using core::Error;
using core::ErrorCode;
using core::Result;

namespace {
constexpr std::size_t kMaxDatagram = 65536;
constexpr std::size_t kRtpHeader = 12;
constexpr std::size_t kMaxPacketsPerDatagram = 348;  // 348 × 188 = 65424 < 65507

// Errors name the URL as their file ("udp://...: detail").
Error url_error(ErrorCode code, const std::string& url, const std::string& detail) {
  Error e(code, detail);
  e.file = url;
  return e;
}

Error bad_url(const std::string& url, const std::string& why) {
  return url_error(ErrorCode::InvalidArgument, url, why);
}

Error sys_error(const std::string& url, const std::string& what) {
  return url_error(ErrorCode::Io, url, what + ": " + std::strerror(errno));
}

Result<std::uint32_t> ipv4(const std::string& url, const std::string& address, const char* what) {
  const std::string a = address == "localhost" ? "127.0.0.1" : address;
  in_addr addr{};
  if (::inet_pton(AF_INET, a.c_str(), &addr) != 1)
    return bad_url(url, std::string(what) + " '" + address + "' is not an IPv4 address");
  return addr.s_addr;
}

bool multicast_be(std::uint32_t be) { return (ntohl(be) >> 28) == 0xE; }

std::optional<long> to_long(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (*end != '\0' || errno != 0) return std::nullopt;
  return v;
}

sockaddr_in make_addr(std::uint32_t be, std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = be;
  return a;
}

std::string seconds_text(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", s);
  return b;
}
}  // namespace

// ---------------------------------------------------------------- URLs

bool is_udp_url(const std::string& spec) { return spec.rfind("udp://", 0) == 0; }

bool UdpUrl::multicast() const {
  in_addr a{};
  return ::inet_pton(AF_INET, address.c_str(), &a) == 1 && multicast_be(a.s_addr);
}

Result<UdpUrl> parse_udp_url(const std::string& spec) {
  if (!is_udp_url(spec)) return bad_url(spec, "not a udp:// URL");
  UdpUrl u;
  u.text = spec;
  std::string rest = spec.substr(6);
  std::string query;
  if (const auto q = rest.find('?'); q != std::string::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  if (!rest.empty() && rest.back() == '/') rest.pop_back();
  if (!rest.empty() && rest[0] == '@') rest = rest.substr(1);
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos) return bad_url(spec, "no port (udp://ADDRESS:PORT or udp://@:PORT)");
  const std::string host = rest.substr(0, colon);
  const auto port = to_long(rest.substr(colon + 1));
  if (!port || *port < 1 || *port > 65535) return bad_url(spec, "bad port (1..65535)");
  u.port = static_cast<std::uint16_t>(*port);
  u.address = host.empty() ? "0.0.0.0" : (host == "localhost" ? "127.0.0.1" : host);
  SIGNTS_RETURN_IF_ERROR(ipv4(spec, u.address, "address"));
  std::size_t pos = 0;
  while (pos < query.size()) {
    auto amp = query.find('&', pos);
    if (amp == std::string::npos) amp = query.size();
    const std::string kv = query.substr(pos, amp - pos);
    pos = amp + 1;
    if (kv.empty()) continue;
    const auto eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : kv.substr(eq + 1);
    if (key == "localaddr") {
      SIGNTS_RETURN_IF_ERROR(ipv4(spec, value, "localaddr"));
      u.localaddr = value;
    } else if (key == "source" || key == "sources") {
      if (value.find(',') != std::string::npos) return bad_url(spec, "only one source address is supported");
      SIGNTS_RETURN_IF_ERROR(ipv4(spec, value, "source"));
      u.source = value == "localhost" ? "127.0.0.1" : value;
    } else if (key == "ttl") {
      const auto t = to_long(value);
      if (!t || *t < 0 || *t > 255) return bad_url(spec, "ttl must be 0..255");
      u.ttl = static_cast<int>(*t);
    } else if (key == "pkt_size") {
      const auto b = to_long(value);
      if (!b || *b < 188 || *b % 188 != 0 || static_cast<std::size_t>(*b / 188) > kMaxPacketsPerDatagram)
        return bad_url(spec, "pkt_size must be a multiple of 188 up to 65424 bytes");
      u.packets_per_datagram = static_cast<std::size_t>(*b / 188);
    } else if (key == "timeout") {
      char* end = nullptr;
      const double t = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !(t >= 0))
        return bad_url(spec, "timeout must be seconds >= 0");
      // FFmpeg's udp timeout is in microseconds: timeout=5000000 is its 5 s, and
      // was 58 days here. Over an hour is taken for that mistake and refused.
      if (t > 3600)
        return bad_url(spec, "timeout=" + value +
                                 ": seconds here (FFmpeg's udp timeout is in microseconds), at most 3600; "
                                 "0 waits for ever");
      u.timeout_s = t;
    } else {
      u.ignored.push_back(key);
    }
  }
  return u;
}

// ---------------------------------------------------------------- UDP input

UdpSource::UdpSource(int fd, UdpUrl url, UdpInputOptions options, std::uint32_t source_be)
    : fd_(fd),
      url_(std::move(url)),
      options_(std::move(options)),
      source_be_(source_be),
      dgram_(kMaxDatagram) {}

UdpSource::~UdpSource() {
  if (fd_ >= 0) ::close(fd_);
}

Result<std::unique_ptr<UdpSource>> UdpSource::open(const UdpUrl& url, UdpInputOptions options) {
  SIGNTS_ASSIGN_OR_RETURN(const std::uint32_t addr, ipv4(url.text, url.address, "address"));
  std::uint32_t source = 0, local = htonl(INADDR_ANY);
  if (!url.source.empty()) {
    SIGNTS_ASSIGN_OR_RETURN(source, ipv4(url.text, url.source, "source"));
  }
  if (!url.localaddr.empty()) {
    SIGNTS_ASSIGN_OR_RETURN(local, ipv4(url.text, url.localaddr, "localaddr"));
  }
  if (url.timeout_s) options.timeout_s = *url.timeout_s;
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return sys_error(url.text, "socket");
  std::unique_ptr<UdpSource> s(new UdpSource(fd, url, std::move(options), source));
  const int on = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
  const int rcvbuf = s->options_.receive_buffer_bytes;
  if (rcvbuf > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);  // best effort
  // A group is bound by its own address, so that the socket gets only that
  // group's datagrams on the port (Linux), as FFmpeg and TSDuck do.
  const sockaddr_in a = make_addr(addr, url.port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0)
    return sys_error(url.text, "bind " + url.address + ":" + std::to_string(url.port));
  if (multicast_be(addr)) {
    if (source != 0) {
      ip_mreq_source m{};
      m.imr_multiaddr.s_addr = addr;
      m.imr_interface.s_addr = local;
      m.imr_sourceaddr.s_addr = source;
      if (::setsockopt(fd, IPPROTO_IP, IP_ADD_SOURCE_MEMBERSHIP, &m, sizeof m) != 0)
        return sys_error(url.text, "IP_ADD_SOURCE_MEMBERSHIP " + url.address + " from " + url.source);
    } else {
      ip_mreq m{};
      m.imr_multiaddr.s_addr = addr;
      m.imr_interface.s_addr = local;
      if (::setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &m, sizeof m) != 0)
        return sys_error(url.text, "IP_ADD_MEMBERSHIP " + url.address);
    }
  }
  return s;
}

std::uint16_t UdpSource::local_port() const {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0) return 0;
  return ntohs(a.sin_port);
}

void UdpSource::account(std::span<const std::uint8_t> ts) {
  stats_.bytes += ts.size();
  if (ts.size() % kPacketSize != 0) {
    // Its packets are not checked, so the counters start afresh after it: a
    // jump across it is no continuity error (FFmpeg's 1472-byte datagrams
    // gave 8 in 169 packets of a clean stream).
    ++stats_.odd_datagrams;
    cc_errors_before_ += cc_.errors();
    duplicates_before_ += cc_.duplicates();
    cc_ = ContinuityChecker{};
    stats_.cc_errors = cc_errors_before_;
    stats_.duplicates = duplicates_before_;
    return;
  }
  for (std::size_t o = 0; o < ts.size(); o += kPacketSize) {
    auto p = PacketView::parse(ts.subspan(o, kPacketSize));
    if (!p) continue;  // the reader will see and count the damage
    ++stats_.packets;
    (void)cc_.check(*p);
  }
  stats_.cc_errors = cc_errors_before_ + cc_.errors();
  stats_.duplicates = duplicates_before_ + cc_.duplicates();
}

Result<bool> UdpSource::receive_one(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0) {
    if (errno == EINTR) return false;  // a signal: the caller looks at stop
    return sys_error(url_.text, "poll");
  }
  if (ready == 0 || (p.revents & POLLIN) == 0) return false;
  sockaddr_in from{};
  socklen_t len = sizeof from;
  const ssize_t n =
      ::recvfrom(fd_, dgram_.data(), dgram_.size(), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return false;
    return sys_error(url_.text, "recvfrom");
  }
  if (source_be_ != 0 && from.sin_addr.s_addr != source_be_) {
    ++stats_.foreign;
    return false;
  }
  const auto now = std::chrono::steady_clock::now();
  if (stats_.datagrams == 0) {
    stats_.first_arrival = now;
  } else {
    stats_.longest_gap_s =
        std::max(stats_.longest_gap_s, std::chrono::duration<double>(now - stats_.last_arrival).count());
  }
  stats_.last_arrival = now;
  ++stats_.datagrams;
  std::size_t size = static_cast<std::size_t>(n);
  stats_.max_datagram = std::max(stats_.max_datagram, size);
  std::size_t begin = 0;
  // RTP (RFC 2250, as some multicast head-ends send): version 2, payload after a
  // 12-byte header (plus CSRCs), TS packets after it.
  if (size > kRtpHeader && dgram_[0] != kSyncByte && (dgram_[0] & 0xC0) == 0x80) {
    const std::size_t header = kRtpHeader + 4 * (dgram_[0] & 0x0F);
    if (header < size && dgram_[header] == kSyncByte && (size - header) % kPacketSize == 0) {
      begin = header;
      ++stats_.rtp;
    }
  }
  // A first datagram that is not whole packets is dropped: the reader takes
  // its packet size from the first bytes, and one stray datagram of 192-byte
  // records lost the whole stream. Later ones are handed on as bytes (the
  // reader resyncs): FFmpeg's udp:// output cuts its stream into 1472-byte
  // datagrams (pkt_size), socat and nc anywhere.
  const bool odd = (size - begin) % kPacketSize != 0;
  const bool drop = odd && stats_.datagrams == 1;
  if (drop) {
    ++stats_.odd_datagrams;
    ++stats_.odd_dropped;
    return false;
  }
  dgram_pos_ = begin;
  dgram_end_ = size;
  account(std::span<const std::uint8_t>(dgram_.data() + begin, size - begin));
  return true;
}

Result<std::size_t> UdpSource::read(std::span<std::uint8_t> out) {
  std::size_t n = 0;
  for (;;) {
    if (dgram_pos_ < dgram_end_) {
      const std::size_t k = std::min(out.size() - n, dgram_end_ - dgram_pos_);
      std::memcpy(out.data() + n, dgram_.data() + dgram_pos_, k);
      n += k;
      dgram_pos_ += k;
      if (n == out.size()) return n;
      continue;
    }
    if (ended_) return n;
    if (n > 0) {  // hand on what we have, with whatever is already waiting
      SIGNTS_ASSIGN_OR_RETURN(const bool got, receive_one(0));
      if (!got) return n;
      continue;
    }
    const auto since = stats_.datagrams > 0 ? stats_.last_arrival : std::chrono::steady_clock::now();
    const auto deadline = since + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(options_.timeout_s));
    for (;;) {
      if (options_.stop && options_.stop()) {
        stats_.stopped = ended_ = true;
        return std::size_t{0};
      }
      auto wait = options_.poll_interval;
      if (options_.timeout_s > 0) {
        const auto now = std::chrono::steady_clock::now();
        if (now >= deadline) {
          stats_.timed_out = ended_ = true;
          return std::size_t{0};
        }
        wait = std::min(wait, std::chrono::ceil<std::chrono::milliseconds>(deadline - now));
      }
      SIGNTS_ASSIGN_OR_RETURN(const bool got, receive_one(static_cast<int>(wait.count())));
      if (got) break;
    }
  }
}

std::string UdpSource::end_reason() const {
  const std::string count = std::to_string(stats_.datagrams) + " datagrams";
  if (stats_.timed_out) {
    if (stats_.datagrams == 0)
      return "no datagram arrived on " + url_.text + " in " + seconds_text(options_.timeout_s) +
             " s (--udp-timeout" +
             (stats_.foreign > 0
                  ? "; " + std::to_string(stats_.foreign) + " datagrams from other senders dropped)"
                  : std::string(")"));
    return "the TS source stopped: no datagram on " + url_.text + " for " + seconds_text(options_.timeout_s) +
           " s, after " + count + " (--udp-timeout)";
  }
  if (stats_.stopped) return "input " + url_.text + " stopped on request after " + count;
  return {};
}

// ---------------------------------------------------------------- UDP output

UdpOutput::UdpOutput(int fd, UdpUrl url, UdpOutputOptions options, std::uint32_t dest_be)
    : fd_(fd), url_(std::move(url)), options_(options), dest_be_(dest_be) {
  dgram_.reserve(options_.packets_per_datagram * kPacketSize);
}

UdpOutput::~UdpOutput() {
  if (fd_ >= 0) ::close(fd_);
}

Result<std::unique_ptr<UdpOutput>> UdpOutput::open(const UdpUrl& url, UdpOutputOptions options) {
  SIGNTS_ASSIGN_OR_RETURN(const std::uint32_t dest, ipv4(url.text, url.address, "address"));
  if (dest == htonl(INADDR_ANY)) return bad_url(url.text, "an output needs a destination address");
  if (url.ttl) options.ttl = url.ttl;
  if (url.packets_per_datagram) options.packets_per_datagram = *url.packets_per_datagram;
  if (options.packets_per_datagram < 1 || options.packets_per_datagram > kMaxPacketsPerDatagram)
    return bad_url(url.text, "packets per datagram must be 1..348");
  if (options.ttl && (*options.ttl < 0 || *options.ttl > 255)) return bad_url(url.text, "TTL must be 0..255");
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return sys_error(url.text, "socket");
  std::unique_ptr<UdpOutput> o(new UdpOutput(fd, url, options, dest));
  const int on = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_BROADCAST, &on, sizeof on);  // a subnet broadcast destination
  std::uint32_t local = htonl(INADDR_ANY);
  if (!url.localaddr.empty()) {
    SIGNTS_ASSIGN_OR_RETURN(local, ipv4(url.text, url.localaddr, "localaddr"));
  }
  if (multicast_be(dest)) {
    if (options.ttl) {
      const unsigned char t = static_cast<unsigned char>(*options.ttl);
      if (::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &t, sizeof t) != 0)
        return sys_error(url.text, "IP_MULTICAST_TTL");
    }
    const unsigned char loop = 1;
    ::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop);
    if (!url.localaddr.empty()) {
      in_addr ifaddr{};
      ifaddr.s_addr = local;
      if (::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &ifaddr, sizeof ifaddr) != 0)
        return sys_error(url.text, "IP_MULTICAST_IF " + url.localaddr);
    }
  } else {
    if (options.ttl) {
      const int t = *options.ttl;
      if (::setsockopt(fd, IPPROTO_IP, IP_TTL, &t, sizeof t) != 0) return sys_error(url.text, "IP_TTL");
    }
    if (!url.localaddr.empty()) {
      const sockaddr_in a = make_addr(local, 0);
      if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0)
        return sys_error(url.text, "bind " + url.localaddr);
    }
  }
  return o;
}

Result<void> UdpOutput::send() {
  if (dgram_.empty()) return {};
  const sockaddr_in to = make_addr(dest_be_, url_.port);
  for (int attempt = 0;; ++attempt) {
    const ssize_t n =
        ::sendto(fd_, dgram_.data(), dgram_.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    if (n == static_cast<ssize_t>(dgram_.size())) break;
    if (n >= 0) return url_error(ErrorCode::Io, url_.text, "sendto: short datagram");
    // A full interface queue (ENOBUFS) or a refused port reported by an
    // earlier ICMP (ECONNREFUSED): try again briefly; UDP gives no delivery promise.
    if (errno == EINTR) continue;
    if ((errno == ENOBUFS || errno == EAGAIN || errno == ECONNREFUSED) && attempt < 100) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    return sys_error(url_.text, "sendto");
  }
  ++stats_.datagrams;
  stats_.packets += dgram_.size() / kPacketSize;
  if (dgram_.size() < options_.packets_per_datagram * kPacketSize) ++stats_.short_datagrams;
  dgram_.clear();
  return {};
}

Result<void> UdpOutput::write(std::span<const std::uint8_t> records) {
  const std::size_t rs = options_.format.record_size;
  if (records.size() % rs != 0)
    return url_error(ErrorCode::InvalidArgument, url_.text,
                     "write of " + std::to_string(records.size()) + " bytes is not whole records");
  const std::size_t full = options_.packets_per_datagram * kPacketSize;
  for (std::size_t o = 0; o < records.size(); o += rs) {
    const std::uint8_t* p = records.data() + o + options_.format.prefix;
    dgram_.insert(dgram_.end(), p, p + kPacketSize);
    if (dgram_.size() >= full) SIGNTS_RETURN_IF_ERROR(send());
  }
  return {};
}

Result<void> UdpOutput::flush() { return send(); }

}  // namespace signts::ts
