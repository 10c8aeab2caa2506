#pragma once
// Splits a client's byte stream into lines, with bounded memory: a line may
// hold at most max_line_bytes before its '\n'; a longer one is reported once
// as overlong and skipped up to its '\n'. The framer holds at most
// capacity_bytes unconsumed, so the caller reads no more than space().
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace aa::gw {

class LineFramer {
 public:
  struct Line {
    bool overlong = false;
    std::string text;  // without the '\n' (a '\r' before it is kept: the parser drops it)
  };

  LineFramer(std::size_t max_line_bytes, std::size_t capacity_bytes);

  std::size_t space() const { return capacity_bytes_ - buffer_.size(); }
  // Appends up to space() bytes (more is a caller bug and is cut off).
  void feed(std::string_view bytes);
  // The next complete line, or an overlong marker, or nothing yet.
  std::optional<Line> next();
  // A partial line is left (the peer closed in the middle of a line).
  bool has_partial() const { return !buffer_.empty() && !skipping_; }

 private:
  std::size_t max_line_bytes_;
  std::size_t capacity_bytes_;
  std::string buffer_;
  bool skipping_ = false;  // inside an overlong line, dropping bytes up to its '\n'
};

}  // namespace aa::gw
