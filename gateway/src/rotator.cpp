#include "aa/gw/rotator.hpp"

#include <cmath>
#include <cstdio>

namespace aa::gw {
namespace {

Reply error(Rprt code) { return Reply{code, {}}; }

std::string degrees(double deg, const char* format) {
  char text[64];
  std::snprintf(text, sizeof text, format, deg);
  return text;
}

// The joint angle in mdeg, if inside the soft limit (checked before rounding: no overflow).
std::optional<int32_t> target_mdeg(double deg, int32_t soft_limit_mdeg) {
  const double mdeg = std::round(deg * 1000.0);
  if (!(std::fabs(mdeg) <= soft_limit_mdeg)) return std::nullopt;
  return static_cast<int32_t>(mdeg);
}

aamsg::command_t command_of(int8_t kind) {
  aamsg::command_t c{};
  c.kind = kind;
  return c;
}

Plan goto_plan(int32_t q1_mdeg, int32_t q2_mdeg) {
  aamsg::command_t c = command_of(aamsg::command_t::KIND_GOTO);
  c.q_mdeg[0] = q1_mdeg;
  c.q_mdeg[1] = q2_mdeg;
  return Plan{std::nullopt, c};
}

Plan reply_plan(Reply reply) { return Plan{std::move(reply), std::nullopt}; }

Plan get_pos(const aamsg::servo_status_t* servo) {
  if (servo == nullptr) return reply_plan(error(Rprt::not_available));
  // Two decimals, as rotctld prints them; both lines go out in one write.
  return reply_plan(Reply{Rprt::ok,
                          {{"Azimuth", degrees(servo->position_mdeg[0] / 1000.0, "%.2f")},
                           {"Elevation", degrees(servo->position_mdeg[1] / 1000.0, "%.2f")}}});
}

Plan move(const RotRequest& request, const aamsg::servo_status_t* servo, int32_t limit_mdeg) {
  if (servo == nullptr) return reply_plan(error(Rprt::not_available));
  // ROT_MOVE_UP 2, DOWN 4: q2; LEFT (CCW) 8, RIGHT (CW) 16: q1.
  const bool vertical = request.direction == 2 || request.direction == 4;
  const bool positive = request.direction == 2 || request.direction == 16;
  const int axis = vertical ? 1 : 0;
  aamsg::command_t c = command_of(aamsg::command_t::KIND_JOG);
  c.axis = vertical ? aamsg::command_t::AXIS_Q2 : aamsg::command_t::AXIS_Q1;
  // From the commanded target, as the firmware adds it: ends on the limit.
  const int64_t delta = int64_t{positive ? limit_mdeg : -limit_mdeg} - servo->target_mdeg[axis];
  c.delta_mdeg = static_cast<int32_t>(delta);  // |delta| <= 2 x limit: fits
  return Plan{std::nullopt, c};
}

}  // namespace

Plan plan_request(const RotRequest& request, const MountView& mount, const RotatorConfig& config,
                  SteadyClock::time_point now) {
  const aamsg::servo_status_t* servo = mount.servo.fresh(now, config.stale_after);
  const aamsg::align_status_t* align = mount.align.fresh(now, config.stale_after);
  const bool moves = request.command == RotCommand::set_pos || request.command == RotCommand::move ||
                     request.command == RotCommand::park;
  if (moves) {
    if (align == nullptr) return reply_plan(error(Rprt::not_available));
    if (alignment_running(align->mode)) return reply_plan(error(Rprt::rejected));
  }
  switch (request.command) {
    case RotCommand::get_pos: return get_pos(servo);
    case RotCommand::set_pos: {
      const auto q1 = target_mdeg(request.az_deg, config.soft_limit_mdeg);
      const auto q2 = target_mdeg(request.el_deg, config.soft_limit_mdeg);
      if (!q1 || !q2) return reply_plan(error(Rprt::invalid_parameter));
      return goto_plan(*q1, *q2);
    }
    case RotCommand::stop: return Plan{std::nullopt, stop_command()};
    case RotCommand::park: return goto_plan(align->last_good_q_mdeg[0], align->last_good_q_mdeg[1]);
    case RotCommand::move: return move(request, servo, config.soft_limit_mdeg);
    case RotCommand::get_info:
      return reply_plan(Reply{Rprt::ok, {{"Info", "aa-gateway: az/el = joints q1/q2 of the mount, not geographic"}}});
    case RotCommand::dump_state: return reply_plan(dump_state_reply(config));
    case RotCommand::dump_caps: return reply_plan(dump_caps_reply(config));
    case RotCommand::quit: return Plan{std::nullopt, std::nullopt, true};
  }
  return reply_plan(error(Rprt::invalid_parameter));
}

Reply reply_to_ack(const aamsg::command_ack_t& ack) {
  return error(ack.result == aamsg::command_ack_t::RESULT_ACCEPTED ? Rprt::ok : Rprt::rejected);
}

aamsg::command_t stop_command() { return command_of(aamsg::command_t::KIND_STOP); }

Reply dump_state_reply(const RotatorConfig& config) {
  const double limit_deg = config.soft_limit_mdeg / 1000.0;
  // Protocol version 1, then the rotator model of the NET backend (2), then
  // key=value lines up to "done": rotctl -m 2 takes its limits from these.
  return Reply{Rprt::ok,
               {{"", "1"},
                {"", "2"},
                {"", "min_az=" + degrees(-limit_deg, "%f")},
                {"", "max_az=" + degrees(limit_deg, "%f")},
                {"", "min_el=" + degrees(-limit_deg, "%f")},
                {"", "max_el=" + degrees(limit_deg, "%f")},
                {"", "south_zero=0"},
                {"", "rot_type=AzEl"},
                {"", "done"}}};
}

Reply dump_caps_reply(const RotatorConfig& config) {
  const double limit_deg = config.soft_limit_mdeg / 1000.0;
  return Reply{Rprt::ok,
               {{"", "Caps dump for model:\t2"},
                {"", "Model name:\taa-gateway (antenna alignment mount)"},
                {"", "Mfg name:\tantenna_autoalign"},
                {"", "Rot type:\tAz-El (joint angles q1, q2; not geographic)"},
                {"", "Port type:\tNetwork link"},
                {"", "Min Azimuth:\t" + degrees(-limit_deg, "%.2f")},
                {"", "Max Azimuth:\t" + degrees(limit_deg, "%.2f")},
                {"", "Min Elevation:\t" + degrees(-limit_deg, "%.2f")},
                {"", "Max Elevation:\t" + degrees(limit_deg, "%.2f")},
                {"", "Set position:\tY"},
                {"", "Get position:\tY"},
                {"", "Stop:\tY"},
                {"", "Park:\tY"},
                {"", "Move:\tY"},
                {"", "Reset:\tN"},
                {"", "Get info:\tY"}}};
}

}  // namespace aa::gw
