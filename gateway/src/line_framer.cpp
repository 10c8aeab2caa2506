#include "aa/gw/line_framer.hpp"

#include <algorithm>

namespace aa::gw {

LineFramer::LineFramer(std::size_t max_line_bytes, std::size_t capacity_bytes)
    : max_line_bytes_(max_line_bytes), capacity_bytes_(std::max(capacity_bytes, max_line_bytes + 1)) {
  buffer_.reserve(capacity_bytes_);
}

void LineFramer::feed(std::string_view bytes) { buffer_.append(bytes.substr(0, space())); }

std::optional<LineFramer::Line> LineFramer::next() {
  if (skipping_) {
    const std::size_t newline = buffer_.find('\n');
    if (newline == std::string::npos) {
      buffer_.clear();
      return std::nullopt;
    }
    buffer_.erase(0, newline + 1);
    skipping_ = false;
  }
  const std::size_t newline = buffer_.find('\n');
  if (newline != std::string::npos && newline <= max_line_bytes_) {
    Line line{false, buffer_.substr(0, newline)};
    buffer_.erase(0, newline + 1);
    return line;
  }
  if (buffer_.size() > max_line_bytes_) {
    // No '\n' within the limit: refuse the line and drop it up to its end.
    skipping_ = true;
    const std::size_t end = buffer_.find('\n');
    if (end == std::string::npos) {
      buffer_.clear();
    } else {
      buffer_.erase(0, end + 1);
      skipping_ = false;
    }
    return Line{true, {}};
  }
  return std::nullopt;
}

}  // namespace aa::gw
