// libFuzzer target: arbitrary bytes as a rotctld client's stream. Every line
// goes through the framer (1 KiB limit), the parser, the rotator (against a
// mount at rest inside its limits, in monitor mode) and the renderer:
//  - a reply is printable ASCII (plus its separators), ends with '\n', and
//    of its fields (split at '\n' and the separator) only the last is an RPRT;
//  - a goto the rotator sends is inside the soft limits; a jog ends on one;
//  - unknown and blank lines get no reply, overlong ones RPRT -8.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "aa/gw/line_framer.hpp"
#include "aa/gw/rotator.hpp"
#include "aa/gw/rotctl_protocol.hpp"

namespace {

using namespace aa::gw;

void check(bool ok) {
  if (!ok) std::abort();
}

void check_reply(const std::string& reply, char separator) {
  check(!reply.empty() && reply.back() == '\n');
  for (const char c : reply) check((c >= 0x20 && c < 0x7f) || c == '\n' || c == '\t' || c == separator);
  // Fields are split by '\n' and the separator; only the last may be an RPRT.
  std::size_t start = 0;
  while (start < reply.size()) {
    const std::size_t end = reply.find_first_of(std::string{'\n', separator}, start);
    const bool last = end == reply.size() - 1;
    if (reply.compare(start, 5, "RPRT ") == 0) check(last);
    start = end + 1;
  }
}

void check_command(const aamsg::command_t& c, const RotatorConfig& config, const aamsg::servo_status_t& servo) {
  const int32_t limit = config.soft_limit_mdeg;
  if (c.kind == aamsg::command_t::KIND_GOTO) {
    for (const int32_t q : c.q_mdeg) check(q >= -limit && q <= limit);
  } else if (c.kind == aamsg::command_t::KIND_JOG) {
    const int64_t end = int64_t{servo.target_mdeg[c.axis]} + c.delta_mdeg;
    check(end == limit || end == -limit);
  } else {
    check(c.kind == aamsg::command_t::KIND_STOP);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const auto now = SteadyClock::now();
  MountView mount;
  aamsg::servo_status_t servo{};
  servo.target_mdeg[0] = 12'345;
  servo.target_mdeg[1] = -43'999;
  mount.servo.set(servo, now);
  aamsg::align_status_t align{};
  align.last_good_q_mdeg[0] = 1'000;
  mount.align.set(align, now);
  RotatorConfig config;

  LineFramer framer(1024, 4096);
  std::string_view input(reinterpret_cast<const char*>(data), size);
  while (!input.empty()) {
    // Feed in the pieces a socket might deliver: up to the framer's space.
    const std::size_t n = std::min(input.size(), std::max<std::size_t>(1, framer.space() / 3));
    framer.feed(input.substr(0, n));
    input.remove_prefix(n);
    while (const auto line = framer.next()) {
      check(line->text.size() <= 1024);
      if (line->overlong) {
        check(render_overlong_reply() == "RPRT -8\n");
        continue;
      }
      const ParseResult parsed = parse_request(line->text);
      if (parsed.status == ParseStatus::empty || parsed.status == ParseStatus::unknown) continue;
      const char sep = parsed.request.separator;
      if (parsed.status == ParseStatus::bad_argument) {
        check_reply(render_reply(parsed.request, Reply{Rprt::invalid_parameter, {}}), sep);
        continue;
      }
      const Plan plan = plan_request(parsed.request, mount, config, now);
      check(plan.close || plan.reply.has_value() != plan.command.has_value());
      if (plan.reply) check_reply(render_reply(parsed.request, *plan.reply), sep);
      if (plan.command) {
        check_command(*plan.command, config, servo);
        check_reply(render_reply(parsed.request, Reply{}), sep);
      }
    }
  }
  return 0;
}
