#include "aa/gw/rotctl_protocol.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <string>

namespace aa::gw {
namespace {

struct CommandSpec {
  char letter;  // 0: long form only
  std::string_view name;
  RotCommand command;
  std::size_t arg_count;
  bool query;  // Hamlib's ARG_OUT: a successful normal reply carries no RPRT line
};

constexpr std::array<CommandSpec, 10> kCommands{{
    {'p', "get_pos", RotCommand::get_pos, 0, true},
    {'P', "set_pos", RotCommand::set_pos, 2, false},
    {'S', "stop", RotCommand::stop, 0, false},
    {'K', "park", RotCommand::park, 0, false},
    {'M', "move", RotCommand::move, 2, false},
    {'_', "get_info", RotCommand::get_info, 0, true},
    {'1', "dump_caps", RotCommand::dump_caps, 0, false},
    {0, "dump_state", RotCommand::dump_state, 0, true},
    {'q', "quit", RotCommand::quit, 0, false},
    {'Q', "quit", RotCommand::quit, 0, false},
}};

const CommandSpec* find_command(std::string_view word) {
  for (const CommandSpec& spec : kCommands) {
    const bool long_form = word.size() > 1 && word[0] == '\\' && word.substr(1) == spec.name;
    const bool short_form = word.size() == 1 && spec.letter != 0 && word[0] == spec.letter;
    if (long_form || short_form) return &spec;
  }
  return nullptr;
}

const CommandSpec& spec_of(RotCommand command) {
  for (const CommandSpec& spec : kCommands) {
    if (spec.command == command) return spec;
  }
  return kCommands[0];  // unreachable: every RotCommand has an entry
}

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::vector<std::string_view> split(std::string_view text) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && is_blank(text[i])) ++i;
    const std::size_t start = i;
    while (i < text.size() && !is_blank(text[i])) ++i;
    if (i > start) tokens.push_back(text.substr(start, i - start));
  }
  return tokens;
}

std::optional<int> parse_int(std::string_view token) {
  int value = 0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc() || ptr != end || token.empty()) return std::nullopt;
  return value;
}

bool valid_move(int direction, int speed) {
  const bool direction_ok = direction == 2 || direction == 4 || direction == 8 || direction == 16;
  const bool speed_ok = speed == -1 || (speed >= 1 && speed <= 100);
  return direction_ok && speed_ok;
}

// Reads the arguments of a known command into the request; false if they are wrong.
bool read_arguments(const CommandSpec& spec, RotRequest& request) {
  if (request.args.size() != spec.arg_count) return false;
  if (spec.command == RotCommand::set_pos) {
    const auto az = parse_decimal(request.args[0]);
    const auto el = parse_decimal(request.args[1]);
    if (!az || !el) return false;
    request.az_deg = *az;
    request.el_deg = *el;
  } else if (spec.command == RotCommand::move) {
    const auto direction = parse_int(request.args[0]);
    const auto speed = parse_int(request.args[1]);
    if (!direction || !speed || !valid_move(*direction, *speed)) return false;
    request.direction = *direction;
    request.speed = *speed;
  }
  return true;
}

}  // namespace

std::optional<double> parse_decimal(std::string_view token) {
  // Only digits, one sign in front, one decimal separator, an exponent: what
  // printf("%f") or ("%e") can produce in any locale. from_chars alone would
  // also take "inf" and "nan".
  std::string text(token);
  std::size_t separators = 0;
  for (char& c : text) {
    if (c == ',') c = '.';
    if (c == '.') ++separators;
    const bool allowed = (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E';
    if (!allowed) return std::nullopt;
  }
  if (text.empty() || separators > 1) return std::nullopt;
  const char* begin = text.data();
  if (*begin == '+') ++begin;  // from_chars takes no '+' (but must not then see a '-')
  if (begin != text.data() && text.size() > 1 && text[1] == '-') return std::nullopt;
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string_view command_name(RotCommand command) { return spec_of(command).name; }

ParseResult parse_request(std::string_view line) {
  ParseResult result;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<std::string_view> tokens = split(line);
  if (tokens.empty()) return result;
  std::string_view word = tokens.front();
  const char prefix = word.front();
  if (prefix == '+' || prefix == ';' || prefix == '|' || prefix == ',') {
    result.request.separator = prefix == '+' ? '\n' : prefix;
    word.remove_prefix(1);
  }
  const CommandSpec* spec = find_command(word);
  if (spec == nullptr) {
    result.status = ParseStatus::unknown;
    return result;
  }
  result.request.command = spec->command;
  for (std::size_t i = 1; i < tokens.size(); ++i) result.request.args.emplace_back(tokens[i]);
  result.status = read_arguments(*spec, result.request) ? ParseStatus::ok : ParseStatus::bad_argument;
  return result;
}

std::string render_reply(const RotRequest& request, const Reply& reply) {
  const bool ok = reply.code == Rprt::ok;
  const std::string rprt = "RPRT " + std::to_string(static_cast<int>(reply.code)) + "\n";
  std::string out;
  if (request.separator == 0) {
    if (ok) {
      for (const ReplyField& field : reply.fields) out += field.value + "\n";
    }
    if (!ok || !spec_of(request.command).query) out += rprt;
    return out;
  }
  const char sep = request.separator;
  out += command_name(request.command);
  out += ':';
  for (const std::string& arg : request.args) {
    // Echoed as sent, but never a control byte back to a terminal, nor the
    // separator (an argument "x;RPRT 0" must not read as a reply field).
    out += ' ';
    for (const char c : arg) out += c >= 0x20 && c < 0x7f && c != sep ? c : '?';
  }
  out += sep;
  if (ok) {
    for (const ReplyField& field : reply.fields) {
      out += field.label.empty() ? field.value : field.label + ": " + field.value;
      out += sep;
    }
  }
  return out + rprt;
}

std::string render_overlong_reply() { return "RPRT " + std::to_string(static_cast<int>(Rprt::protocol)) + "\n"; }

}  // namespace aa::gw
