#pragma once
// Received signal level (RSL) monitor: turns the ODU's AGC reading (the RSL
// ADC, aa/hal/rsl_adc.hpp) into a filtered level, a validity status and a
// "link below plan" alarm, and collects the raw readings the alignment
// supervisor averages and fits. Integer only, no heap.
//
// The supervisor reads the ADC once per tick and hands the result over:
//
//   hal::RslSample sample{};
//   const hal::Status read = board.rsl.read(sample);
//   monitor.update(sample, read);
//
// Conversion (port_cdbm_from_code): the configured nominal mapping
// (Config::adc, aa/hal/rsl_adc.hpp) inverted in integers, rounded to the
// nearest centi-dB (ties away from zero):
//   port [cdBm] = zero_cdbm + round(code * full_scale_uv * 100 / (slope_uv_per_db * code_max))
// int64 throughout: |code * full_scale_uv * 100| <= 65535 * 1e7 * 100 < 2^46 and
// |slope * code_max| <= 2e5 * 65535 < 2^34, so nothing overflows; the result is
// saturated to kRslLevelMinCdbm .. kRslLevelMaxCdbm (-200 .. +50 dBm), which
// keeps the filter's int32 running sum in range (64 * 20000 < 2^31). |error| <=
// 0.5 cdB against the exact mapping. The default mapping (rsl_cdbm_from_code):
// code 0 -> -11000, 1 -> -10998, 2048 -> -5999, 4095 -> -1000 cdBm (4095 is
// odd: no ties).
//
// Attenuator (Config::adc.attenuator_cdb > 0): the level is the port's plus
// the step while the attenuator is in. The monitor cannot see the switch; it
// tracks it from what the physics allows, per new sample (p its port level,
// L_prev the filtered level before it, tolerance step / 3 for the reading's
// noise: 3.3 dB, over 3 sigma of a 1 dB rms reading):
//   1. p > on + tolerance: in (with it out the port never reads above on);
//      p < off - step - tolerance: out (with it in, never below off - step).
//   2. A jump by the step at a switch level: out, L_prev >= on - tolerance and
//      p within the tolerance of L_prev - step: it switched in; in, L_prev <=
//      off + tolerance and p within the tolerance of L_prev: it switched out.
//   3. The first sample between those bounds: the state whose level lies
//      nearer the expected RSL. Otherwise the state stands.
// So a switch never reaches the filter as a step. A real change of the link
// by the step in one sample, at the switch level and in the switch's
// direction, cannot be told from it (the level stays off by the step until
// rule 1 applies).
//
// New samples: a sample is new when its seq differs from the last one taken
// (wrap-safe). The first sample is taken unless its seq is 0: both ports count
// conversions from 0, so seq 0 before anything was taken means "nothing
// converted yet". Skipped conversions (seq jumping by more than one) are
// counted in missed_samples().
//
// Filter (every new sample, filtered_cdbm()):
//   1. a median of the last 3 samples: removes any single-sample spike (an
//      AGC glitch, an ADC hit) completely, follows a step after 2 samples and
//      costs one sample of delay. Its history starts filled with the first
//      sample after a (re)start.
//   2. a moving average of the last window_samples median outputs (fewer
//      right after a (re)start), rounded to nearest: the least noise for a
//      given step-response time among FIR filters (white noise / sqrt(N)),
//      linear phase, no overshoot, and exact in integers (a running sum, no
//      accumulated rounding), so "all inputs below T" implies "output below T".
//   An IIR low-pass would give no hard bound on how long a spike or a fade
//   lingers; a longer median would cost more delay for no more spike rejection
//   than the averaging already gives against noise.
//   After the data was stale, the next new sample restarts the filter.
//
// Status, precedence from the top (valid() == (status() == ok)):
//   read_error  the read of this update failed (io_error, or a code above
//               the mapping's code_max); the sample is ignored. no_data is no
//               error: it is a read without a new conversion.
//   stale       no new sample for more than stale_ms (or none yet).
//   rail_low    the latest sample is the rail at the bottom of the range (code
//               0, or code_max for an inverted slope; default: <= -110 dBm).
//   rail_high   the latest sample is the other rail (default: code 4095, >= -10 dBm).
//   ok
// Rail samples enter the filter and the average with the rail value: a bound
// on the true level, so a lost link (rail_low) still raises the alarm.
//
// Below range (below_range(), per reading RslReading::below_range): the ODU's
// detector reads no lower than floor_cdbm (its data sheet's range; -100 dBm
// for the default ODU). A sample within kFloorClipCdb of it (or a rail_low
// one) says only "the level is at or below the floor": it is a bound, not a
// level. A reading with an offset or a slope error shows its floor elsewhere,
// up to floor_band_top_cdbm() (floor + 5 dB + 10 % of its distance from the
// mapping's zero, by default: the +-5 dB / +-10 % a field unit may be off);
// there a sample is below range when it also holds still (within one code of
// the one before: a clipped detector's output does not move, a live
// reading's noise does). It stays valid (ok) and enters the filter as the floor, so the alarm
// is raised, but the supervisor never measures with it: no noise estimate,
// no probe mean, no slope (aa/fw/align_context.hpp). The averaging counts
// such samples in average_bound_count().
//
// Alarm (evaluated on every update while the filtered value is fresh, i.e.
// not stale; while stale it and its hold timer are frozen):
//   threshold = expected_rsl_cdbm - alarm_margin_cdb
//   clear     = threshold + hysteresis_cdb (<= expected_rsl_cdbm)
//   raised on the update hold_ms (rounded up to whole ticks, hold_ticks) after
//   the first of a run of updates that all saw filtered < threshold;
//   cleared on the first update that sees filtered > clear.
//   Between threshold and clear it keeps its state.
//
// Detection bound (N = window_samples, T_s = the ODU's conversion period,
// samples arriving and not stale): if every new sample from s0 on is below
// the threshold, filtered is below it from the update that takes s_N (the
// median needs 2 of 3, then the average N medians: N+1 samples), so the alarm
// is raised at the latest hold_ticks updates after that one:
//   t_alarm - t_take(s0) <= N * T_s + hold_ticks / tick_hz
// (plus, before s0, the time for the ODU to convert the new level: up to one
// T_s plus its own AGC lag). Defaults (ODU at 100 Hz): 160 ms + 2000 ms.
// Fade rejection: a fade covering F consecutive samples keeps filtered below
// the threshold for at most F + N - 1 samples, so it never raises the alarm
// when (F + N - 1) * T_s <= hold_ms (defaults: F <= 185 samples, 1.85 s). A
// single-sample spike (F = 1) never even moves the filter.
//
// Averaging (the supervisor's probe positions): start_average() clears an
// accumulator that every new sample (raw cdBm, rails included as their rail
// value and counted in average_rail_count()) adds to; average_cdbm() is the
// rounded mean. Readings: the last kReadingQueueSize new samples with their
// seq, oldest first, for fits; pop_reading() drains them (the oldest is
// overwritten when the queue is full: the seq shows the gap).
#include <array>
#include <cstddef>
#include <cstdint>

#include "aa/fw/config_error.hpp"
#include "aa/hal/rsl_adc.hpp"
#include "aa/hal/status.hpp"

namespace aa::fw {

inline constexpr int32_t kRslAdcMaxCdbm = hal::kRslAdcMinCdbm + hal::kRslAdcSpanCdbm;  // -1000, default mapping
inline constexpr int32_t kRslLevelMinCdbm = -20'000;  // saturation of a converted level
inline constexpr int32_t kRslLevelMaxCdbm = 5'000;

// The port level of code under mapping m, cdBm (see above); codes above
// code_max read as code_max. m must pass RslMonitor::check_config (a zero
// slope reads as the zero level).
constexpr int32_t port_cdbm_from_code(uint16_t code, const hal::RslAdcMapping& m) {
  const int64_t c = code > m.code_max() ? int64_t{m.code_max()} : int64_t{code};
  const int64_t num = c * m.full_scale_uv * 100;
  const int64_t den = int64_t{m.slope_uv_per_db} * m.code_max();
  if (den == 0) return m.zero_cdbm;
  const int64_t half = (den < 0 ? -den : den) / 2;
  // round(num / den), ties away from zero (num >= 0).
  const int64_t q = den > 0 ? (num + half) / den : -((num + half) / -den);
  const int64_t level = m.zero_cdbm + q;
  return static_cast<int32_t>(level < kRslLevelMinCdbm ? kRslLevelMinCdbm : level > kRslLevelMaxCdbm ? kRslLevelMaxCdbm : level);
}

// The default mapping (hal::RslAdcMapping{}: code 0 .. 4095 over -110 .. -10 dBm).
constexpr int32_t rsl_cdbm_from_code(uint16_t code) { return port_cdbm_from_code(code, hal::RslAdcMapping{}); }

enum class RslStatus : uint8_t {
  ok,          // fresh, in range, read fine
  stale,       // no new sample for more than stale_ms (or none yet)
  rail_low,    // latest sample at the rail of the range's bottom (default: code 0, <= -110 dBm)
  rail_high,   // latest sample at the rail of its top (default: code 4095, >= -10 dBm)
  read_error,  // this update's read failed
};

// One new sample as taken, for the supervisor's fits.
struct RslReading {
  uint32_t seq = 0;                 // the sample's conversion count
  int32_t cdbm = 0;                 // raw level (not filtered), cdBm
  RslStatus status = RslStatus::ok;  // ok, rail_low or rail_high
  bool below_range = false;         // at the detector's floor (or the low rail): a bound, not a level
};

class RslMonitor {
 public:
  static constexpr std::size_t kMaxWindowSamples = 64;
  static constexpr std::size_t kReadingQueueSize = 16;

  struct Config {
    /** Rate of update() calls, Hz; 1 .. 100000 (the supervisor's rate). */
    uint32_t tick_hz = 100;
    /** The RSL ADC's nominal mapping (aa/hal/rsl_adc.hpp): the test port's
        slope and zero, the ADC's full scale and bits, the attenuator. Ranges
        per field there; with an attenuator, off < on. */
    hal::RslAdcMapping adc{};
    /** The link plan's calculated RSL at alignment, cdBm; the alarm refers to it.
        threshold and clear level (below) must lie strictly inside the range the
        mapping covers (range_low_cdbm() .. range_high_cdbm(); default
        (-11000, -1000)), so that the alarm can be both raised and cleared. */
    int32_t expected_rsl_cdbm = -4000;
    /** Alarm when filtered < expected - margin, cdB; 1 .. 10000 (default 3 dB). */
    int32_t alarm_margin_cdb = 300;
    /** The alarm clears when filtered > expected - margin + hysteresis, cdB;
        0 .. alarm_margin_cdb (a link back at plan always clears it). */
    int32_t hysteresis_cdb = 100;
    /** A drop must last this long to raise the alarm, ms; 0 .. 600000. Rounded up
        to whole ticks. Rejects fades: see the bounds above. */
    uint32_t hold_ms = 2000;
    /** Moving-average length, new samples; 1 .. kMaxWindowSamples. */
    uint32_t window_samples = 16;
    /** No new sample for more than this: stale, ms; 1 .. 60000 and at least one
        tick period. */
    uint32_t stale_ms = 100;
    /** The ODU detector's range (its data sheet), cdBm: a reading within
        kFloorClipCdb of an end is the level beyond it (never a stuck sensor,
        never a number to measure with). Where the ADC mapping is narrower,
        its rails are the ends (floor_of(), ceiling_of()). The floor lies
        below the alarm threshold (else the alarm could never be raised), the
        ceiling above the expected RSL (else the plan always reads as the top). */
    int32_t floor_cdbm = -10000;
    int32_t ceiling_cdbm = -2000;
    /** The reading's accuracy (offset, cdB, 0 .. 1000; slope error, %, 0 .. 50):
        its floor reads anywhere up to floor_band_top_cdbm() (see "Below range"). */
    int32_t floor_offset_tolerance_cdb = 500;
    int32_t floor_slope_tolerance_pct = 10;
  };
  static constexpr int32_t kFloorClipCdb = 5;  // a reading this close to the floor is clipped by it

  // Starts with the default Config (as if configure(Config{}) had been called).
  RslMonitor() = default;

  // Validates config (rules per field above); out_of_range and nothing changed
  // on nonsense. On ok, restarts everything: filter, status (stale), alarm
  // (off), counters, average and readings.
  hal::Status configure(const Config& config);
  // The rule config breaks first (field, reason, value, bound), or none.
  static ConfigError check_config(const Config& config);

  // Run time, validated against the rest of the current config (out_of_range,
  // nothing changed). On ok the alarm keeps its state and the hold timer
  // restarts: the next update compares against the new levels.
  hal::Status set_expected(int32_t expected_rsl_cdbm);
  hal::Status set_thresholds(int32_t alarm_margin_cdb, int32_t hysteresis_cdb, uint32_t hold_ms);

  // Once per tick with the result of RslAdc::read (sample is only looked at
  // when read_status is ok).
  void update(const hal::RslSample& sample, hal::Status read_status);

  // Filtered level, cdBm; kRslAdcMinCdbm before the first sample.
  int32_t filtered_cdbm() const { return filtered_cdbm_; }
  // Latest new sample, raw, cdBm; kRslAdcMinCdbm before the first sample.
  int32_t latest_cdbm() const { return latest_cdbm_; }
  // The filter's input (median of 3) `back` new samples ago, 0 the latest,
  // cdBm; back < median_count(), the medians the filter holds now.
  int32_t median_ago(std::size_t back) const {
    return window_[(window_next_ + 2 * config_.window_samples - 1 - back) % config_.window_samples];
  }
  std::size_t median_count() const { return window_fill_; }
  // expected - filtered, cdB (positive: below plan).
  int32_t drop_cdb() const { return config_.expected_rsl_cdbm - filtered_cdbm_; }
  bool alarm() const { return alarm_; }
  bool valid() const { return status_ == RslStatus::ok; }
  // The latest sample is at the detector's floor or the low rail (see above).
  bool below_range() const { return latest_below_range_; }
  // The latest sample is clipped at either end of the detector's range.
  bool clipped() const { return latest_below_range_ || latest_cdbm_ >= ceiling_of(config_) - kFloorClipCdb; }
  // The detector's range as far as the ADC mapping covers it (a mapping
  // narrower than the detector clips first), cdBm.
  static int32_t floor_of(const Config& c);
  // floor_of() + offset tolerance + slope tolerance x |floor - adc.zero_cdbm|,
  // below the alarm threshold.
  static int32_t floor_band_top_cdbm(const Config& c);
  static int32_t ceiling_of(const Config& c);
  RslStatus status() const { return status_; }
  int32_t threshold_cdbm() const { return config_.expected_rsl_cdbm - config_.alarm_margin_cdb; }
  int32_t clear_cdbm() const { return threshold_cdbm() + config_.hysteresis_cdb; }
  const Config& config() const { return config_; }
  // The levels the ADC covers under the mapping: its two rails, the top one
  // raised by the attenuator's step when there is one (cdBm).
  static int32_t range_low_cdbm(const hal::RslAdcMapping& m);
  static int32_t range_high_cdbm(const hal::RslAdcMapping& m);
  // The attenuator is believed in (see above); false without one.
  bool attenuator_in() const { return attenuator_in_; }

  // New samples taken since configure() (saturating).
  uint32_t sample_count() const { return sample_count_; }
  // Conversions skipped between taken samples (seq gaps), saturating.
  uint32_t missed_samples() const { return missed_samples_; }
  // Updates whose read failed, saturating.
  uint32_t read_errors() const { return read_errors_; }

  // Averaging over an interval of the caller's choice.
  void start_average();
  // Rounded mean (ties away from zero) of the new samples since start_average(),
  // cdBm; 0 (outside the ADC range) when average_count() == 0.
  int32_t average_cdbm() const;
  uint32_t average_count() const { return average_count_; }
  uint32_t average_rail_count() const { return average_rails_; }
  // Of those, samples that are only a bound: below range (see above).
  uint32_t average_bound_count() const { return average_bounds_; }

  // Oldest not yet popped reading; false (reading unchanged) when none is pending.
  bool pop_reading(RslReading& reading);
  std::size_t readings_pending() const { return queue_count_; }

 private:
  void restart_filter();
  void take(uint32_t seq, int32_t cdbm, RslStatus sample_status, bool held);
  int32_t level_from_port(int32_t port_cdbm);
  void evaluate_alarm();

  // hold_ms in ticks, rounded up (hold_ms is a minimum); <= 6e7.
  static constexpr uint32_t hold_ticks_for(uint32_t hold_ms, uint32_t tick_hz) {
    return static_cast<uint32_t>((uint64_t{hold_ms} * tick_hz + 999u) / 1000u);
  }

  Config config_{};
  uint32_t hold_ticks_ = hold_ticks_for(Config{}.hold_ms, Config{}.tick_hz);

  // Sequence tracking and staleness.
  bool have_seq_ = false;
  uint32_t last_seq_ = 0;
  uint32_t age_ticks_ = 0;  // updates since the one that took the last sample
  bool stale_ = true;
  bool restart_pending_ = true;  // the next sample restarts the filter
  RslStatus sample_status_ = RslStatus::ok;  // of the latest sample

  // Filter: median of 3, then a running sum over the last window medians.
  std::array<int32_t, 3> median_history_{};
  std::array<int32_t, kMaxWindowSamples> window_{};
  std::size_t window_next_ = 0;
  std::size_t window_fill_ = 0;
  int32_t window_sum_ = 0;  // |.| <= 64 * 20000 (levels saturate at kRslLevelMinCdbm)

  int32_t latest_cdbm_ = hal::kRslAdcMinCdbm;
  bool attenuator_in_ = false;
  int32_t filtered_cdbm_ = hal::kRslAdcMinCdbm;
  bool have_filtered_ = false;
  RslStatus status_ = RslStatus::stale;

  // Alarm.
  bool alarm_ = false;
  bool below_ = false;        // the previous evaluated update saw filtered < threshold
  uint32_t below_ticks_ = 0;  // updates since the first of that run

  uint32_t sample_count_ = 0;
  uint32_t missed_samples_ = 0;
  uint32_t read_errors_ = 0;

  int64_t average_sum_ = 0;
  uint32_t average_count_ = 0;
  uint32_t average_rails_ = 0;
  uint32_t average_bounds_ = 0;
  bool latest_below_range_ = false;
  bool have_code_ = false;
  uint16_t last_code_ = 0;

  std::array<RslReading, kReadingQueueSize> queue_{};
  std::size_t queue_head_ = 0;  // oldest
  std::size_t queue_count_ = 0;
};

}  // namespace aa::fw
