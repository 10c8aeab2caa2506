#include "aa/fw/relay_switch.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

#include "aa/fw/fixed_point.hpp"
#include "aa/fw/ticks.hpp"

namespace aa::fw {
namespace {

constexpr uint32_t kMinTickHz = 100;
constexpr uint32_t kMaxTickHz = 100'000;
// Keeps every tick count below 2^23 and every product in the arithmetic below in range.
constexpr uint32_t kMaxDurationMs = 60'000;
constexpr uint32_t kMaxStopRateCountsPerS = 10'000'000;

constexpr DriveCommand kCoast{hal::DriveMode::coast, 0};
constexpr DriveCommand kBrake{hal::DriveMode::brake, 0};

constexpr hal::RelayContact contact_of(hal::Axis axis) {
  return axis == hal::Axis::q2 ? hal::RelayContact::vertical : hal::RelayContact::horizontal;
}

constexpr bool is_axis(hal::Axis axis) { return axis == hal::Axis::q1 || axis == hal::Axis::q2; }

constexpr bool drives(const DriveCommand& c) {
  return (c.mode == hal::DriveMode::forward || c.mode == hal::DriveMode::reverse) && c.duty_q15 > 0;
}

// What the bridge can actually be asked for: known modes, duty in range, and 0
// where the duty does not apply.
constexpr DriveCommand sanitize(DriveCommand c) {
  switch (c.mode) {
    case hal::DriveMode::forward:
    case hal::DriveMode::reverse: return {c.mode, std::min(c.duty_q15, hal::kDutyFullQ15)};
    case hal::DriveMode::brake: return kBrake;
    default: return kCoast;
  }
}

// |a - b| of two wrapping encoder readings.
constexpr uint32_t count_distance(int32_t a, int32_t b) {
  const uint32_t d = static_cast<uint32_t>(a) - static_cast<uint32_t>(b);
  return d <= static_cast<uint32_t>(std::numeric_limits<int32_t>::max()) ? d : 0u - d;
}

}  // namespace

ConfigError RelaySwitch::check_config(const Config& c) {
  const uint64_t stop_threshold_counts = uint64_t{c.stop_rate_counts_per_s} * c.stop_window_ms / 1000u;
  return ConfigCheck{}
      .range(ConfigField::tick_hz, c.tick_hz, kMinTickHz, kMaxTickHz)
      .range(ConfigField::ramp_ms, c.ramp_ms, 1, kMaxDurationMs)
      .range(ConfigField::stop_window_ms, c.stop_window_ms, 1, kMaxDurationMs)
      .range(ConfigField::stop_timeout_ms, c.stop_timeout_ms, c.stop_window_ms, kMaxDurationMs)
      .range(ConfigField::coast_ms, c.coast_ms, 1, kMaxDurationMs)
      .range(ConfigField::operate_ms, c.operate_ms, 1, kMaxDurationMs)
      .range(ConfigField::release_ms, c.release_ms, 1, kMaxDurationMs)
      .range(ConfigField::bounce_ms, c.bounce_ms, 0, kMaxDurationMs)
      .range(ConfigField::settle_margin_ms, c.settle_margin_ms, 0, kMaxDurationMs)
      .range(ConfigField::min_dwell_ms, c.min_dwell_ms, 0, kMaxDurationMs)
      .range(ConfigField::stop_rate_counts_per_s, c.stop_rate_counts_per_s, 0, kMaxStopRateCountsPerS)
      .refuse_if(stop_threshold_counts < 1, ConfigField::stop_rate_counts_per_s, ConfigWhy::stop_rate_below_one_count,
                 c.stop_rate_counts_per_s, (999u + c.stop_window_ms) / std::max<uint32_t>(c.stop_window_ms, 1))
      .range(ConfigField::stable_reads, c.stable_reads, 1, ms_to_ticks(c.settle_margin_ms, c.tick_hz) + 1u)
      .error();
}

hal::Status RelaySwitch::init(const Config& config) {
  if (state_ != State::unconfigured || !check_config(config).ok()) return hal::Status::out_of_range;
  config_ = config;
  const uint32_t hz = config.tick_hz;
  ticks_ = Ticks{
      .ramp = ms_to_ticks(config.ramp_ms, hz),
      .stop_window = ms_to_ticks(config.stop_window_ms, hz),
      .stop_timeout = ms_to_ticks(config.stop_timeout_ms, hz),
      .coast = ms_to_ticks(config.coast_ms, hz),
      .operate = ms_to_ticks(config.operate_ms, hz),
      .release = ms_to_ticks(config.release_ms, hz),
      .bounce = ms_to_ticks(config.bounce_ms, hz),
      .settle_margin = ms_to_ticks(config.settle_margin_ms, hz),
      .min_dwell = ms_to_ticks(config.min_dwell_ms, hz),
  };
  // valid() bounds it by 10^7 counts/s x 60 s.
  stop_threshold_counts_ = static_cast<uint32_t>(uint64_t{config.stop_rate_counts_per_s} * config.stop_window_ms / 1000u);
  target_ = hal::Axis::q1;
  enter(State::starting);
  return hal::Status::ok;
}

RelaySwitch::RequestResult RelaySwitch::request(hal::Axis axis) {
  if (state_ == State::unconfigured || state_ == State::fault || !is_axis(axis)) return RequestResult::refused;
  if (axis == target_) return RequestResult::no_change;
  target_ = axis;
  return RequestResult::accepted;
}

void RelaySwitch::clear_fault() {
  if (state_ != State::fault) return;
  fault_ = Fault::none;
  target_ = hal::Axis::q1;
  enter(State::starting);
}

DriveCommand RelaySwitch::update(DriveCommand requested) {
  if (state_ == State::unconfigured) return kCoast;
  state_ticks_ = sat_inc(state_ticks_);
  since_coil_ = sat_inc(since_coil_);
  requested = sanitize(requested);

  const hal::RelayContact contact = contact_.read_contact();
  const bool connected = state_ == State::ready || state_ == State::ramp_down || state_ == State::braking ||
                         state_ == State::coasting;
  if (connected) {
    // A contact that opens or moves by itself may be carrying current: drive off at once.
    if (contact != contact_of(selected_)) {
      enter_fault(Fault::contact_lost);
    } else {
      track_stop();
    }
  }

  // Every transition into ready returns coast: the caller computed this tick's
  // request before it could see ready() (or, after a transfer, the new selected()).
  DriveCommand out = kCoast;
  switch (state_) {
    case State::unconfigured: break;  // returned above
    case State::starting:
      // The contact is not verified yet: verify it from the coil's rest position.
      if (rest_coil()) {
        since_coil_ = 0;  // the coil may have been on before a reset: the dwell runs from here
        begin_transfer(hal::Axis::q1, ticks_.release);
      }
      break;
    case State::ready:
      out = target_ != selected_ ? start_switch(requested) : requested;
      break;
    case State::ramp_down: out = cancelled() ? kCoast : ramp(requested); break;
    case State::braking: out = cancelled() ? kCoast : on_braking(); break;
    case State::coasting: out = cancelled() ? kCoast : on_coasting(); break;
    case State::transferring: out = on_transferring(contact); break;
    case State::fault:
      if (coil_on_) rest_coil();
      break;
  }

  coast_run_ = out.mode == hal::DriveMode::coast ? sat_inc(coast_run_) : 0u;
  last_out_ = out;
  return out;
}

void RelaySwitch::enter(State state) {
  state_ = state;
  state_ticks_ = 0;
}

void RelaySwitch::enter_fault(Fault fault) {
  fault_ = fault;
  enter(State::fault);
}

void RelaySwitch::begin_transfer(hal::Axis to, uint32_t travel_ticks) {
  transfer_to_ = to;
  settle_ticks_ = travel_ticks + ticks_.bounce;
  stable_count_ = 0;
  anchor_valid_ = false;  // the next encoder read is of another motor
  still_ticks_ = 0;
  enter(State::transferring);
}

void RelaySwitch::command_coil(bool energized) {
  coil_.set_energized(energized);
  if (energized != coil_on_) {
    coil_on_ = energized;
    ++switches_;
    since_coil_ = 0;
  }
}

// The safe coil state is off (rest position, no coil power); it is reached as
// soon as the bridge has coasted long enough, without waiting for the dwell.
bool RelaySwitch::rest_coil() {
  if (coast_run_ < ticks_.coast) return false;
  command_coil(false);
  return true;
}

void RelaySwitch::track_stop() {
  int32_t counts = 0;
  if (encoders_.read_counts(selected_, counts) != hal::Status::ok) {
    // No proof of standstill without a reading.
    anchor_valid_ = false;
    still_ticks_ = 0;
    return;
  }
  if (!anchor_valid_ || count_distance(counts, anchor_counts_) > stop_threshold_counts_) {
    anchor_counts_ = counts;
    anchor_valid_ = true;
    still_ticks_ = 0;
    return;
  }
  still_ticks_ = sat_inc(still_ticks_);
}

// Back to selected() before the coil changed: nothing to undo.
bool RelaySwitch::cancelled() {
  if (target_ != selected_) return false;
  enter(State::ready);
  return true;
}

DriveCommand RelaySwitch::start_switch(DriveCommand requested) {
  if (!drives(last_out_)) {
    enter(State::braking);
    return kBrake;
  }
  ramp_from_duty_ = last_out_.duty_q15;
  ramp_mode_ = last_out_.mode;
  enter(State::ramp_down);
  return ramp(requested);
}

// Linear envelope from the last duty before the switch to 0 on the ramp_ms-th
// tick; the output also follows the request down but never goes back up, and
// a request in the other direction (or not driving) counts as 0.
DriveCommand RelaySwitch::ramp(DriveCommand requested) {
  const uint32_t left_ticks = ticks_.ramp > state_ticks_ + 1u ? ticks_.ramp - state_ticks_ - 1u : 0u;
  const uint32_t envelope = uint32_t{ramp_from_duty_} * left_ticks / ticks_.ramp;  // < 2^15 x 2^23
  const uint32_t wanted = requested.mode == ramp_mode_ ? requested.duty_q15 : 0u;
  const auto duty = static_cast<uint16_t>(std::min({envelope, wanted, uint32_t{last_out_.duty_q15}}));
  if (duty == 0) {
    enter(State::braking);
    return kBrake;
  }
  return {ramp_mode_, duty};
}

DriveCommand RelaySwitch::on_braking() {
  const bool stopped = still_ticks_ >= ticks_.stop_window;
  const bool timed_out = state_ticks_ >= ticks_.stop_timeout;
  // Wait for the dwell here rather than in coasting: the brake holds the axis.
  const bool dwell_over_after_coast = uint64_t{since_coil_} + ticks_.coast >= ticks_.min_dwell;
  if (!(stopped || timed_out) || !dwell_over_after_coast) return kBrake;
  if (!stopped) ++stop_timeouts_;
  enter(State::coasting);
  return kCoast;
}

DriveCommand RelaySwitch::on_coasting() {
  if (coast_run_ >= ticks_.coast) {
    const hal::Axis to = target_;
    command_coil(to == hal::Axis::q2);
    begin_transfer(to, to == hal::Axis::q2 ? ticks_.operate : ticks_.release);
  }
  return kCoast;
}

DriveCommand RelaySwitch::on_transferring(hal::RelayContact contact) {
  const hal::RelayContact expected = contact_of(transfer_to_);
  stable_count_ = contact == expected ? sat_inc(stable_count_) : 0u;
  if (state_ticks_ >= settle_ticks_ && stable_count_ >= config_.stable_reads) {
    selected_ = transfer_to_;
    enter(State::ready);
  } else if (state_ticks_ >= settle_ticks_ + ticks_.settle_margin) {
    enter_fault(contact == contact_of(hal::other_axis(transfer_to_)) ? Fault::contact_welded : Fault::transfer_failed);
  }
  return kCoast;
}

}  // namespace aa::fw
