// SPDX-License-Identifier: MIT
#pragma once
// A small RAII wrapper over a POSIX IPv4 UDP socket (private to live/).
#include <netinet/in.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "signts/core/bytes.hpp"
#include "signts/core/result.hpp"

namespace signts::live::detail {

class UdpSocket {
 public:
  UdpSocket() = default;
  UdpSocket(UdpSocket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  UdpSocket& operator=(UdpSocket&& o) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();

  static core::Result<UdpSocket> open();
  core::Result<void> enable_broadcast();
  core::Result<void> set_multicast_ttl(int ttl);
  /// Binds the local address. `shared` (multicast groups) sets SO_REUSEADDR so
  /// that several receivers on the host hear the group; a unicast port is not
  /// shared: a second bind fails (Io, "already in use") instead of stealing it.
  core::Result<void> bind(std::uint32_t address_be, std::uint16_t port, bool shared);
  core::Result<void> join_group(std::uint32_t group_be);
  /// The bound port (after bind with port 0).
  std::uint16_t local_port() const;
  core::Result<void> send_to(core::ByteSpan data, const sockaddr_in& to);
  /// Waits up to `timeout` for a datagram or for `wake_fd` to become readable.
  /// Returns the datagram size (none when it timed out or was woken), copies the
  /// source. Datagrams larger than `buf` are reported with their true size
  /// (MSG_TRUNC) so the caller can count them as oversize.
  core::Result<std::optional<std::size_t>> receive(std::uint8_t* buf, std::size_t size, sockaddr_in& from,
                                                   std::chrono::milliseconds timeout, int wake_fd);
  int fd() const { return fd_; }

 private:
  explicit UdpSocket(int fd) : fd_(fd) {}
  int fd_ = -1;
};

sockaddr_in make_sockaddr(std::uint32_t address_be, std::uint16_t port);

}  // namespace signts::live::detail
