#pragma once
// The one-page HTTP/1.1 server of the metrics endpoint: GET /metrics and
// nothing else. Each connection gets one response and is closed.
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace aa::gw {

inline constexpr std::size_t kMaxHttpHeadBytes = 8192;

// The response to what a client sent so far, or nothing while the request
// head is incomplete. Over kMaxHttpHeadBytes without an end: 431.
std::optional<std::string> http_response(std::string_view received, const std::function<std::string()>& metrics_body);

}  // namespace aa::gw
