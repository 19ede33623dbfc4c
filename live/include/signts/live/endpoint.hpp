// SPDX-License-Identifier: MIT
#pragma once
// IPv4 addresses and ports as the live properties use them.
#include <cstdint>
#include <string>

#include "signts/core/result.hpp"

namespace signts::live {

struct Endpoint {
  std::string address = "0.0.0.0";  ///< dotted IPv4
  std::uint16_t port = 0;
};

/// Parses "HOST:PORT", ":PORT" (address 0.0.0.0) or "PORT". HOST is a dotted
/// IPv4 address or "localhost". Errors: InvalidArgument with the reason.
core::Result<Endpoint> parse_endpoint(const std::string& text);
/// Checks a dotted IPv4 address; InvalidArgument otherwise.
core::Result<std::uint32_t> parse_ipv4(const std::string& address);
/// True for 224.0.0.0/4.
bool is_multicast(const std::string& address);

}  // namespace signts::live
