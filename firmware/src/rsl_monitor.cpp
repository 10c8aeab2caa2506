#include "aa/fw/rsl_monitor.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>

#include "aa/fw/fixed_point.hpp"

namespace aa::fw {
namespace {

constexpr uint32_t kMinTickHz = 1;
constexpr uint32_t kMaxTickHz = 100'000;
constexpr int32_t kMaxMarginCdb = 10'000;
constexpr uint32_t kMaxHoldMs = 600'000;
constexpr uint32_t kMaxStaleMs = 60'000;

// round(num / den) for den > 0, ties away from zero (as sat_div_shifted);
// |num| + den / 2 must fit in int32.
constexpr int32_t div_round(int32_t num, int32_t den) {
  const int32_t half = den / 2;
  return num >= 0 ? (num + half) / den : -((half - num) / den);
}

constexpr int32_t median3(int32_t a, int32_t b, int32_t c) {
  return std::max(std::min(a, b), std::min(std::max(a, b), c));
}

// The mapping's own ranges (aa/hal/rsl_adc.hpp).
ConfigError check_mapping(const hal::RslAdcMapping& m) {
  const int32_t magnitude = m.slope_uv_per_db < 0 ? -m.slope_uv_per_db : m.slope_uv_per_db;
  return ConfigCheck{}
      .range(ConfigField::adc_full_scale_uv, m.full_scale_uv, 100'000, 10'000'000)
      .range(ConfigField::adc_bits, m.bits, 8, 16)
      .range(ConfigField::adc_slope_uv_per_db, m.slope_uv_per_db, -200'000, 200'000)
      .refuse_if(magnitude < 1'000, ConfigField::adc_slope_uv_per_db, ConfigWhy::flatter_than_minimum, m.slope_uv_per_db, 1'000)
      .range(ConfigField::adc_zero_cdbm, m.zero_cdbm, -30'000, 30'000)
      .range(ConfigField::adc_attenuator_cdb, m.attenuator_cdb, 0, 3'000)
      .range(ConfigField::adc_attenuator_on_cdbm, m.attenuator_on_cdbm, kRslLevelMinCdbm, kRslLevelMaxCdbm)
      .refuse_if(m.attenuator_cdb > 0 && m.attenuator_off_cdbm >= m.attenuator_on_cdbm, ConfigField::adc_attenuator_off_cdbm,
                 ConfigWhy::not_below_switch_in, m.attenuator_off_cdbm, m.attenuator_on_cdbm)
      .error();
}

// The levels of the alarm against the rest of the config (see Config); the
// mapping passed check_mapping.
ConfigError check_levels(const hal::RslAdcMapping& adc, int32_t expected_cdbm, int32_t margin_cdb, int32_t hysteresis_cdb,
                         uint32_t hold_ms) {
  const int32_t low = RslMonitor::range_low_cdbm(adc);
  const int32_t high = RslMonitor::range_high_cdbm(adc);
  // All bounded first: no overflow below.
  const ConfigError bounds = ConfigCheck{}
                                  .range(ConfigField::expected_rsl_cdbm, expected_cdbm, low, high)
                                  .range(ConfigField::alarm_margin_cdb, margin_cdb, 1, kMaxMarginCdb)
                                  .range(ConfigField::hysteresis_cdb, hysteresis_cdb, 0, margin_cdb)
                                  .range(ConfigField::hold_ms, hold_ms, 0, kMaxHoldMs)
                                  .error();
  if (!bounds.ok()) return bounds;
  // The alarm's threshold (expected - margin) and clear level (+ hysteresis)
  // strictly inside the ADC's range: the alarm can be both raised and cleared.
  const int32_t lowest = low + margin_cdb + 1;
  const int32_t highest = high + margin_cdb - hysteresis_cdb - 1;
  return ConfigCheck{}
      .refuse_if(expected_cdbm < lowest, ConfigField::expected_rsl_cdbm, ConfigWhy::expected_below_adc_range, expected_cdbm, lowest)
      .refuse_if(expected_cdbm > highest, ConfigField::expected_rsl_cdbm, ConfigWhy::expected_above_adc_range, expected_cdbm, highest)
      .error();
}

}  // namespace

ConfigError RslMonitor::check_config(const Config& c) {
  // Every rule's arguments are computed (ConfigCheck): the division guards against a zero rate.
  const ConfigError own = ConfigCheck{}
                              .range(ConfigField::tick_hz, c.tick_hz, kMinTickHz, kMaxTickHz)
                              .range(ConfigField::window_samples, c.window_samples, 1, kMaxWindowSamples)
                              .range(ConfigField::stale_ms, c.stale_ms, 1, kMaxStaleMs)
                              .range(ConfigField::floor_offset_tolerance_cdb, c.floor_offset_tolerance_cdb, 0, 1000)
                              .range(ConfigField::floor_slope_tolerance_pct, c.floor_slope_tolerance_pct, 0, 50)
                              // at least one tick period
                              .refuse_if(uint64_t{c.stale_ms} * c.tick_hz < 1000u, ConfigField::stale_ms, ConfigWhy::shorter_than_tick,
                                         c.stale_ms, (999u + c.tick_hz) / std::max<uint32_t>(c.tick_hz, 1))
                              .error();
  if (!own.ok()) return own;
  const ConfigError mapping = check_mapping(c.adc);
  if (!mapping.ok()) return mapping;
  const ConfigError levels = check_levels(c.adc, c.expected_rsl_cdbm, c.alarm_margin_cdb, c.hysteresis_cdb, c.hold_ms);
  if (!levels.ok()) return levels;
  // A floor at or above the alarm threshold would hide every alarm behind
  // it; a ceiling at or below the plan reads the plan as the top, always.
  const int32_t threshold = c.expected_rsl_cdbm - c.alarm_margin_cdb;
  return ConfigCheck{}
      .refuse_if(floor_of(c) >= threshold, ConfigField::floor_cdbm, ConfigWhy::floor_not_below_threshold, floor_of(c), threshold)
      .refuse_if(ceiling_of(c) <= c.expected_rsl_cdbm, ConfigField::ceiling_cdbm, ConfigWhy::ceiling_not_above_expected,
                 ceiling_of(c), c.expected_rsl_cdbm)
      .error();
}

int32_t RslMonitor::floor_of(const Config& c) { return std::max(c.floor_cdbm, range_low_cdbm(c.adc)); }

int32_t RslMonitor::floor_band_top_cdbm(const Config& c) {
  // The reading's own error where the floor lies: its offset, plus the slope
  // error's share of the distance from the mapping's zero (|.| < 2^31: both
  // levels are saturated to -200 .. +50 dBm).
  const int32_t floor = floor_of(c);
  const int32_t from_zero = floor > c.adc.zero_cdbm ? floor - c.adc.zero_cdbm : c.adc.zero_cdbm - floor;
  const int32_t top = floor + c.floor_offset_tolerance_cdb + from_zero * c.floor_slope_tolerance_pct / 100;
  // Never up to the alarm threshold: a steady link above it is a level.
  return std::min(top, c.expected_rsl_cdbm - c.alarm_margin_cdb - 1);
}

int32_t RslMonitor::ceiling_of(const Config& c) { return std::min(c.ceiling_cdbm, range_high_cdbm(c.adc)); }

int32_t RslMonitor::range_low_cdbm(const hal::RslAdcMapping& m) {
  return std::min(port_cdbm_from_code(0, m), port_cdbm_from_code(m.code_max(), m));
}

int32_t RslMonitor::range_high_cdbm(const hal::RslAdcMapping& m) {
  return std::max(port_cdbm_from_code(0, m), port_cdbm_from_code(m.code_max(), m)) + m.attenuator_cdb;
}

hal::Status RslMonitor::configure(const Config& config) {
  if (!check_config(config).ok()) return hal::Status::out_of_range;
  const Config accepted = config;  // config may be config_ itself
  *this = RslMonitor{};            // every state back to its initial value
  config_ = accepted;
  hold_ticks_ = hold_ticks_for(accepted.hold_ms, accepted.tick_hz);
  return hal::Status::ok;
}

hal::Status RslMonitor::set_expected(int32_t expected_rsl_cdbm) {
  if (!check_levels(config_.adc, expected_rsl_cdbm, config_.alarm_margin_cdb, config_.hysteresis_cdb, config_.hold_ms).ok()) {
    return hal::Status::out_of_range;
  }
  config_.expected_rsl_cdbm = expected_rsl_cdbm;
  below_ = false;
  below_ticks_ = 0;
  return hal::Status::ok;
}

hal::Status RslMonitor::set_thresholds(int32_t alarm_margin_cdb, int32_t hysteresis_cdb, uint32_t hold_ms) {
  if (!check_levels(config_.adc, config_.expected_rsl_cdbm, alarm_margin_cdb, hysteresis_cdb, hold_ms).ok()) {
    return hal::Status::out_of_range;
  }
  config_.alarm_margin_cdb = alarm_margin_cdb;
  config_.hysteresis_cdb = hysteresis_cdb;
  config_.hold_ms = hold_ms;
  hold_ticks_ = hold_ticks_for(hold_ms, config_.tick_hz);
  below_ = false;
  below_ticks_ = 0;
  return hal::Status::ok;
}

void RslMonitor::update(const hal::RslSample& sample, hal::Status read_status) {
  bool read_failed = false;
  bool is_new = false;
  if (read_status == hal::Status::ok) {
    if (sample.code > config_.adc.code_max()) {
      read_failed = true;  // not a code the ADC can produce
    } else {
      is_new = have_seq_ ? sample.seq != last_seq_ : sample.seq != 0;
    }
  } else if (read_status != hal::Status::no_data) {
    read_failed = true;
  }
  if (read_failed) read_errors_ = sat_inc(read_errors_);

  if (is_new) {
    if (have_seq_) missed_samples_ = sat_add_u32(missed_samples_, sample.seq - last_seq_ - 1u);  // wraps: mod 2^32
    have_seq_ = true;
    last_seq_ = sample.seq;
    age_ticks_ = 0;
    // The rail at code 0 is the bottom of the range for a rising slope, the top for an inverted one.
    const bool rising = config_.adc.slope_uv_per_db > 0;
    const bool at_zero = sample.code == 0;
    const bool at_max = sample.code == config_.adc.code_max();
    const RslStatus sample_status = !at_zero && !at_max       ? RslStatus::ok
                                    : at_zero == rising       ? RslStatus::rail_low
                                                              : RslStatus::rail_high;
    // At the floor the detector's output holds still: within a code of the
    // last sample, inside the band where its floor can read (see the header).
    const bool held = have_code_ && (sample.code > last_code_ ? sample.code - last_code_ : last_code_ - sample.code) <= 1;
    have_code_ = true;
    last_code_ = sample.code;
    take(sample.seq, level_from_port(port_cdbm_from_code(sample.code, config_.adc)), sample_status, held);
  } else if (have_filtered_) {
    age_ticks_ = sat_inc(age_ticks_);
  }

  // age [ms] = age_ticks * 1000 / tick_hz > stale_ms, exactly.
  stale_ = !have_filtered_ || uint64_t{age_ticks_} * 1000u > uint64_t{config_.stale_ms} * config_.tick_hz;
  if (stale_) restart_pending_ = true;

  if (read_failed) {
    status_ = RslStatus::read_error;
  } else if (stale_) {
    status_ = RslStatus::stale;
  } else {
    status_ = sample_status_;
  }

  if (!stale_) evaluate_alarm();
}

// The level: the port's plus the attenuator's step while it is in (the rules in the header).
int32_t RslMonitor::level_from_port(int32_t port_cdbm) {
  const hal::RslAdcMapping& m = config_.adc;
  const int32_t step = m.attenuator_cdb;
  if (step == 0) return port_cdbm;
  const int32_t tolerance = step / 3;
  const auto near = [tolerance](int32_t a, int32_t b) { return a - b <= tolerance && b - a <= tolerance; };
  const auto distance = [](int32_t a, int32_t b) { return a > b ? a - b : b - a; };
  if (port_cdbm > m.attenuator_on_cdbm + tolerance) {
    attenuator_in_ = true;
  } else if (port_cdbm < m.attenuator_off_cdbm - step - tolerance) {
    attenuator_in_ = false;
  } else if (sample_count_ == 0) {
    const int32_t expected = config_.expected_rsl_cdbm;
    attenuator_in_ = distance(port_cdbm + step, expected) < distance(port_cdbm, expected);
  } else {
    // Against the filtered level: a sixteenth of the reading's noise power.
    const int32_t before = have_filtered_ ? filtered_cdbm_ : latest_cdbm_;
    if (!attenuator_in_) {
      attenuator_in_ = before >= m.attenuator_on_cdbm - tolerance && near(port_cdbm, before - step);
    } else {
      attenuator_in_ = !(before <= m.attenuator_off_cdbm + tolerance && near(port_cdbm, before));
    }
  }
  return attenuator_in_ ? port_cdbm + step : port_cdbm;
}

void RslMonitor::restart_filter() {
  window_next_ = 0;
  window_fill_ = 0;
  window_sum_ = 0;
  restart_pending_ = false;
}

void RslMonitor::take(uint32_t seq, int32_t cdbm, RslStatus sample_status, bool held) {
  if (restart_pending_) {
    restart_filter();
    median_history_.fill(cdbm);
  }
  latest_cdbm_ = cdbm;
  sample_status_ = sample_status;
  latest_below_range_ = sample_status == RslStatus::rail_low || cdbm <= floor_of(config_) + kFloorClipCdb ||
                        (held && cdbm <= floor_band_top_cdbm(config_));
  sample_count_ = sat_inc(sample_count_);

  // Median of the last 3 samples.
  median_history_[0] = median_history_[1];
  median_history_[1] = median_history_[2];
  median_history_[2] = cdbm;
  const int32_t median = median3(median_history_[0], median_history_[1], median_history_[2]);

  // Running sum of the last window_samples medians (exact integers).
  const std::size_t window = config_.window_samples;
  if (window_fill_ == window) {
    window_sum_ -= window_[window_next_];
  } else {
    ++window_fill_;
  }
  window_[window_next_] = median;
  window_sum_ += median;
  window_next_ = window_next_ + 1 == window ? 0 : window_next_ + 1;
  filtered_cdbm_ = div_round(window_sum_, static_cast<int32_t>(window_fill_));  // 32-bit divide
  have_filtered_ = true;

  // Averaging.
  if (average_count_ < std::numeric_limits<uint32_t>::max()) {
    average_sum_ += cdbm;  // |.| <= 2^32 * 11000 < 2^46
    ++average_count_;
    if (sample_status != RslStatus::ok) average_rails_ = sat_inc(average_rails_);
    if (latest_below_range_) average_bounds_ = sat_inc(average_bounds_);
  }

  // Readings queue: overwrite the oldest when full.
  const RslReading reading{seq, cdbm, sample_status, latest_below_range_};
  if (queue_count_ == kReadingQueueSize) {
    queue_[queue_head_] = reading;
    queue_head_ = (queue_head_ + 1) % kReadingQueueSize;
  } else {
    queue_[(queue_head_ + queue_count_) % kReadingQueueSize] = reading;
    ++queue_count_;
  }
}

void RslMonitor::evaluate_alarm() {
  const int32_t threshold = threshold_cdbm();
  if (filtered_cdbm_ < threshold) {
    if (below_) {
      below_ticks_ = sat_inc(below_ticks_);
    } else {
      below_ = true;
      below_ticks_ = 0;
    }
    if (!alarm_ && below_ticks_ >= hold_ticks_) alarm_ = true;
    return;
  }
  below_ = false;
  below_ticks_ = 0;
  if (alarm_ && filtered_cdbm_ > clear_cdbm()) alarm_ = false;
}

void RslMonitor::start_average() {
  average_sum_ = 0;
  average_count_ = 0;
  average_rails_ = 0;
  average_bounds_ = 0;
}

int32_t RslMonitor::average_cdbm() const {
  if (average_count_ == 0) return 0;
  return sat_i32(sat_div_shifted(average_sum_, int64_t{average_count_}, 0));
}

bool RslMonitor::pop_reading(RslReading& reading) {
  if (queue_count_ == 0) return false;
  reading = queue_[queue_head_];
  queue_head_ = (queue_head_ + 1) % kReadingQueueSize;
  --queue_count_;
  return true;
}

}  // namespace aa::fw
