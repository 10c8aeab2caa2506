#pragma once
// Small POSIX socket helpers for the gateway's two TCP servers.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace aa::gw {

struct Endpoint {
  std::string host;  // an IPv4 address, e.g. 127.0.0.1 (or "localhost")
  uint16_t port = 0;
};

// "HOST:PORT" (IPv4 dotted quad or localhost, port 1..65535), or nothing.
std::optional<Endpoint> parse_endpoint(std::string_view text);

// A non-blocking listening socket bound to the endpoint; throws
// std::runtime_error naming the endpoint and the reason.
int listen_tcp(const Endpoint& endpoint, int backlog);

// Accepts one connection as a non-blocking socket, or -1 (none pending).
int accept_client(int listen_fd);

}  // namespace aa::gw
