// SPDX-License-Identifier: MIT
#include "udp_socket.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "signts/live/endpoint.hpp"

namespace signts::live {

core::Result<std::uint32_t> parse_ipv4(const std::string& address) {
  const std::string a = address == "localhost" ? "127.0.0.1" : address;
  in_addr addr{};
  if (::inet_pton(AF_INET, a.c_str(), &addr) != 1)
    return core::Error(core::ErrorCode::InvalidArgument, "'" + address + "' is not an IPv4 address");
  return addr.s_addr;
}

bool is_multicast(const std::string& address) {
  auto a = parse_ipv4(address);
  return a && (ntohl(*a) >> 28) == 0xE;
}

core::Result<Endpoint> parse_endpoint(const std::string& text) {
  Endpoint e;
  const auto colon = text.rfind(':');
  std::string port = text;
  if (colon != std::string::npos) {
    port = text.substr(colon + 1);
    if (colon > 0) e.address = text.substr(0, colon);
  }
  char* end = nullptr;
  const long p = port.empty() ? -1 : std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p < 0 || p > 65535)
    return core::Error(core::ErrorCode::InvalidArgument, "'" + text + "': bad port (HOST:PORT or :PORT)");
  e.port = static_cast<std::uint16_t>(p);
  if (e.address == "localhost") e.address = "127.0.0.1";
  SIGNTS_RETURN_IF_ERROR(parse_ipv4(e.address));
  return e;
}

namespace detail {
namespace {
core::Error sys_error(const std::string& what) {
  return core::Error(core::ErrorCode::Io, what + ": " + std::strerror(errno));
}
}  // namespace

sockaddr_in make_sockaddr(std::uint32_t address_be, std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = address_be;
  return a;
}

UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

core::Result<UdpSocket> UdpSocket::open() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return sys_error("socket");
  return UdpSocket(fd);
}

core::Result<void> UdpSocket::enable_broadcast() {
  const int on = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_BROADCAST, &on, sizeof on) != 0) return sys_error("SO_BROADCAST");
  return {};
}

core::Result<void> UdpSocket::set_multicast_ttl(int ttl) {
  const unsigned char t = static_cast<unsigned char>(ttl);
  if (::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &t, sizeof t) != 0)
    return sys_error("IP_MULTICAST_TTL");
  const unsigned char loop = 1;
  if (::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop) != 0)
    return sys_error("IP_MULTICAST_LOOP");
  return {};
}

core::Result<void> UdpSocket::bind(std::uint32_t address_be, std::uint16_t port, bool shared) {
  if (shared) {  // a multicast group: every receiver on the host may listen to it
    const int on = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
  }
  const sockaddr_in a = make_sockaddr(address_be, port);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) return {};
  if (errno != EADDRINUSE) return sys_error("bind port " + std::to_string(port));
  char text[INET_ADDRSTRLEN] = "?";
  ::inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
  return core::Error(core::ErrorCode::Io, std::string("UDP port ") + text + ":" + std::to_string(port) +
                                              " is already in use (another receiver listens there)");
}

core::Result<void> UdpSocket::join_group(std::uint32_t group_be) {
  ip_mreq m{};
  m.imr_multiaddr.s_addr = group_be;
  m.imr_interface.s_addr = htonl(INADDR_ANY);
  if (::setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &m, sizeof m) != 0)
    return sys_error("IP_ADD_MEMBERSHIP");
  return {};
}

std::uint16_t UdpSocket::local_port() const {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0) return 0;
  return ntohs(a.sin_port);
}

core::Result<void> UdpSocket::send_to(core::ByteSpan data, const sockaddr_in& to) {
  const ssize_t n =
      ::sendto(fd_, data.data(), data.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  if (n < 0) return sys_error("sendto");
  if (static_cast<std::size_t>(n) != data.size())
    return core::Error(core::ErrorCode::Io, "sendto: short datagram");
  return {};
}

core::Result<std::optional<std::size_t>> UdpSocket::receive(std::uint8_t* buf, std::size_t size,
                                                            sockaddr_in& from,
                                                            std::chrono::milliseconds timeout, int wake_fd) {
  pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_fd, POLLIN, 0}};
  const int ready = ::poll(fds, wake_fd >= 0 ? 2 : 1, static_cast<int>(timeout.count()));
  if (ready < 0) {
    if (errno == EINTR) return std::optional<std::size_t>{};
    return sys_error("poll");
  }
  if (ready == 0 || !(fds[0].revents & POLLIN)) return std::optional<std::size_t>{};
  socklen_t len = sizeof from;
  const ssize_t n =
      ::recvfrom(fd_, buf, size, MSG_TRUNC | MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return std::optional<std::size_t>{};
    return sys_error("recvfrom");
  }
  return std::optional<std::size_t>(static_cast<std::size_t>(n));
}

}  // namespace detail
}  // namespace signts::live
