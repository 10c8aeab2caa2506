#include "aa/gw/http.hpp"

namespace aa::gw {
namespace {

std::string response(std::string_view status, std::string_view content_type, const std::string& body, bool head_only) {
  std::string out = "HTTP/1.1 ";
  out += status;
  out += "\r\nContent-Type: ";
  out += content_type;
  out += "\r\nContent-Length: " + std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n";
  if (!head_only) out += body;
  return out;
}

std::string plain(std::string_view status, const std::string& body) {
  return response(status, "text/plain; charset=utf-8", body, false);
}

}  // namespace

std::optional<std::string> http_response(std::string_view received, const std::function<std::string()>& metrics_body) {
  std::size_t head_end = received.find("\r\n\r\n");
  if (head_end == std::string_view::npos) head_end = received.find("\n\n");
  if (head_end == std::string_view::npos) {
    if (received.size() > kMaxHttpHeadBytes) return plain("431 Request Header Fields Too Large", "request head too large\n");
    return std::nullopt;
  }
  const std::string_view line = received.substr(0, received.find_first_of("\r\n"));
  const std::size_t sp1 = line.find(' ');
  const std::size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos) return plain("400 Bad Request", "bad request line\n");
  const std::string_view method = line.substr(0, sp1);
  std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  target = target.substr(0, target.find('?'));
  if (method != "GET" && method != "HEAD") return plain("405 Method Not Allowed", "only GET\n");
  if (target != "/metrics") return plain("404 Not Found", "the metrics are at /metrics\n");
  return response("200 OK", "text/plain; version=0.0.4; charset=utf-8", metrics_body(), method == "HEAD");
}

}  // namespace aa::gw
