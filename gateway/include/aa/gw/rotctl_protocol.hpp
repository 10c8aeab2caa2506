#pragma once
// The rotctld line protocol as Hamlib 4.5's clients speak it (rotctl -m 2,
// Gpredict, Look4Sat, SatNOGS): parsing one request line and rendering one
// reply. No sockets, no LCM, no mount state: the parser takes any bytes.
//
// A request is one line (the '\n' removed, a trailing '\r' too): a short
// command letter ("P 10 5") or a long form after a backslash ("\set_pos 10 5"),
// optionally behind an extended-response prefix: '+' (fields one a line) or
// ';', '|', ',' (fields separated by that character), e.g. "+p", ";\get_pos".
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace aa::gw {

enum class RotCommand { get_pos, set_pos, stop, park, move, get_info, dump_state, dump_caps, quit };

// The RPRT codes the gateway answers (negated Hamlib error codes).
enum class Rprt : int {
  ok = 0,
  invalid_parameter = -1,  // RIG_EINVAL: missing, malformed or out-of-range argument
  timeout = -5,            // RIG_ETIMEOUT: the firmware did not acknowledge in time
  protocol = -8,           // RIG_EPROTO: the line was over the length limit
  rejected = -9,           // RIG_ERJCTED: the firmware refused, or an alignment runs
  not_available = -11,     // RIG_ENAVAIL: no (or stale) telemetry from the firmware
};

struct RotRequest {
  RotCommand command = RotCommand::get_pos;
  // 0: the normal protocol; otherwise the extended response protocol with
  // this separator ('\n' for the '+' prefix).
  char separator = 0;
  std::vector<std::string> args;  // the argument tokens as sent (echoed in the extended header)
  double az_deg = 0.0, el_deg = 0.0;  // set_pos
  int direction = 0, speed = 0;       // move: ROT_MOVE_* (2 up, 4 down, 8 left, 16 right), 1..100 or -1
};

enum class ParseStatus {
  ok,
  empty,        // blank line: nothing to do, no reply
  unknown,      // not a command this server knows: no reply (as rotctld)
  bad_argument  // a known command with missing, extra or malformed arguments: RPRT -1
};

struct ParseResult {
  ParseStatus status = ParseStatus::empty;
  RotRequest request;  // command and separator are set for ok and bad_argument
};

ParseResult parse_request(std::string_view line);

// A decimal number as the clients send it: '.' or ',' as the decimal
// separator (Gpredict in some locales), finite, no hex, no trailing bytes.
std::optional<double> parse_decimal(std::string_view token);

// The long name of a command ("get_pos", "set_pos", ...).
std::string_view command_name(RotCommand command);

// One field of a reply: "Azimuth" and "10.00". An empty label is a raw line
// (dump_state, dump_caps), printed as it is in both protocols.
struct ReplyField {
  std::string label;
  std::string value;
};

struct Reply {
  Rprt code = Rprt::ok;
  std::vector<ReplyField> fields;  // only sent when code is ok
};

// The bytes to send for one request, in one piece (Gpredict reads a reply
// with a single recv()). Normal protocol: the field values one a line, then
// "RPRT n" unless the command is a query that succeeded (get_pos, get_info,
// dump_state); extended: "name: args" header, "Label: value" fields, "RPRT n".
std::string render_reply(const RotRequest& request, const Reply& reply);

// The reply to a line refused for its length: "RPRT -8\n".
std::string render_overlong_reply();

}  // namespace aa::gw
