#pragma once
// The gateway's picture of the mount: the last message of each telemetry
// channel and when it arrived (steady clock), plus the gateway's own counts
// derived from the event channels. Updated by the LCM handlers, read by the
// rotator and the metrics page.
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>

#include "aa/gw/pm_bins.hpp"
#include "aamsg/align_event_t.hpp"
#include "aamsg/align_status_t.hpp"
#include "aamsg/fault_status_t.hpp"
#include "aamsg/link_quality_t.hpp"
#include "aamsg/servo_status_t.hpp"

namespace aa::gw {

using SteadyClock = std::chrono::steady_clock;

template <typename Message>
struct Received {
  std::optional<Message> message;
  SteadyClock::time_point at{};

  void set(const Message& m, SteadyClock::time_point now) {
    message = m;
    at = now;
  }
  // The message, if one arrived within max_age before now.
  const Message* fresh(SteadyClock::time_point now, SteadyClock::duration max_age) const {
    return message && now - at <= max_age ? &*message : nullptr;
  }
};

// How an alignment ended, from the AA_ALIGN_EVENT transition out of an
// active mode (verify, acquire, peak).
enum class RealignOutcome { realigned, not_needed, parked, aborted, fault };
inline constexpr std::size_t kRealignOutcomes = 5;
const char* outcome_name(RealignOutcome outcome);
// The outcome of a transition, or none if it does not end an alignment.
std::optional<RealignOutcome> realign_outcome(int8_t from_mode, int8_t to_mode);
bool alignment_running(int8_t mode);

struct MountView {
  Received<aamsg::servo_status_t> servo;
  Received<aamsg::align_status_t> align;
  Received<aamsg::fault_status_t> fault;
  Received<aamsg::link_quality_t> link;

  std::array<uint64_t, kRealignOutcomes> realignments{};  // since the gateway started
  uint64_t commands_sent = 0;
  uint64_t commands_dropped = 0;  // sent on AA_COMMAND, no AA_COMMAND_ACK within the timeout
  G826Tracker g826;

  void on_align_event(const aamsg::align_event_t& event);
};

}  // namespace aa::gw
