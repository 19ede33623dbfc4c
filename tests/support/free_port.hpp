// SPDX-License-Identifier: MIT
#pragma once
// A UDP port on 127.0.0.1 that was free a moment ago (bound, read back,
// released), for a test whose receiver binds later.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

namespace signts::test {

inline std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

/// Waits (bounded) until some socket is bound to UDP `port` (from
/// /proc/net/udp): a receiver started in another process is then ready, so a
/// slow start (a sanitizer build) does not lose the first datagrams.
inline bool wait_udp_bound(std::uint16_t port, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  char hex[8];
  std::snprintf(hex, sizeof hex, ":%04X", port);
  const auto until = std::chrono::steady_clock::now() + timeout;
  do {
    std::ifstream f("/proc/net/udp");
    std::string line;
    while (std::getline(f, line)) {
      // "  sl  local_address rem_address ...": the local address is the 2nd field
      const auto colon = line.find(':');
      if (colon == std::string::npos) continue;
      const auto local = line.find_first_not_of(' ', colon + 1);
      if (local != std::string::npos && line.compare(local + 8, 5, hex) == 0) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } while (std::chrono::steady_clock::now() < until);
  return false;
}

}  // namespace signts::test
