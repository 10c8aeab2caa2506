#pragma once
// What a rotctld request means for this mount: a reply from the telemetry
// at hand, or a command for the firmware whose acknowledgement gives the
// reply. Azimuth and elevation are the mount's joint angles q1 (horizontal)
// and q2 (vertical) in degrees, not geographic directions.
//
// Rules (README, "aa-gateway"):
//  - set_pos, move and park are refused (RPRT -9) while an alignment runs
//    (verify, acquire, peak): a tracking client sending a position every
//    second must not cancel a realignment. stop always goes through, and
//    aborts the alignment.
//  - set_pos outside the soft limits: RPRT -1, never sent.
//  - move: a jog of the one axis to its soft limit; the firmware's trajectory
//    sets the rate (speed is checked, 1..100 or -1, but not used).
//  - park: a goto to the last accepted aligned position (AA_ALIGN's
//    last_good_q_mdeg, kept in the firmware's NV storage).
//  - no or stale telemetry: RPRT -11.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "aa/gw/mount_view.hpp"
#include "aa/gw/rotctl_protocol.hpp"
#include "aamsg/command_ack_t.hpp"
#include "aamsg/command_t.hpp"

namespace aa::gw {

struct RotatorConfig {
  int32_t soft_limit_mdeg = 44'000;                            // the firmware's mount.soft_limit_deg
  SteadyClock::duration stale_after = std::chrono::seconds(1);  // telemetry older than this is not used
};

struct Plan {
  std::optional<Reply> reply;                // answer now
  std::optional<aamsg::command_t> command;   // or send this (seq and utime set by the sender), answer on its ack
  bool close = false;                        // quit: close the connection
};

Plan plan_request(const RotRequest& request, const MountView& mount, const RotatorConfig& config,
                  SteadyClock::time_point now);

// The reply once the firmware acknowledged the command.
Reply reply_to_ack(const aamsg::command_ack_t& ack);

// The stop a gateway sends when a client whose move is running disconnects.
aamsg::command_t stop_command();

// The fields of dump_state (what rotctl -m 2 reads for the limits) and dump_caps.
Reply dump_state_reply(const RotatorConfig& config);
Reply dump_caps_reply(const RotatorConfig& config);

}  // namespace aa::gw
