#pragma once
// The outdoor unit's received-signal-level output as the firmware's 12-bit ADC
// sees it: the AGC/detector lag, a static calibration error, noise, the ODU's
// own quantisation and range, a finite update rate, its attenuator, and the
// test port's dB-linear voltage as the ADC converts it (aa/hal/rsl_adc.hpp),
// through the port's TRUE slope (the nominal one off by slope_error_pct).
#include <cstdint>
#include <random>

#include "aa/hal/rsl_adc.hpp"
#include "aa/plant/last_call.hpp"

namespace aa::plant {

// The test port and the ADC reading it. Defaults: the HAL's default mapping
// (code 0 .. 4095 over -110 .. -10 dBm).
struct RslPortParams {
  double adc_full_scale_v = 2.5;     // [V] ADC input at the top code
  int adc_bits = 12;                 // [bit]
  double slope_mv_per_db = 25.0;     // [mV/dB] nominal port slope, either sign (negative: inverted)
  double zero_dbm = -110.0;          // [dBm] the level at which the port reads 0 V (nominally)
  double attenuator_db = 0.0;        // [dB] attenuator step (0: none)
  double attenuator_on_dbm = -21.0;  // [dBm] it switches in when the ODU's level rises above this
  double attenuator_off_dbm = -29.0; // [dBm] and out when it falls below this
  // [%] the true slope is the nominal x (1 + this / 100), pivoting at the
  // ADC's mid-scale level (the nominal mapping's level at full scale / 2).
  double slope_error_pct = 0.0;

  int code_max() const { return (1 << adc_bits) - 1; }
};

struct RslSensorParams {
  double agc_tau_s = 0.05;    // [s] first-order AGC/detector time constant (0: none)
  double noise_db_rms = 0.3;  // [dB] white Gaussian noise, one draw per update (0: none)
  double resolution_db = 0.1;  // [dB] the ODU quantises its reading to this step (0: none)
  // [dB] static error of the reading; installers see +/-2..4 dB (set by the scenario).
  double offset_db = 0.0;
  double min_dbm = -100.0;  // [dBm] detector range: readings clip at its ends
  double max_dbm = -10.0;   // [dBm] (a 1.8 m dish on a 2 km hop at 38.5 GHz plans -18 dBm)
  double update_hz = 100.0;  // [Hz] rate of new readings (each one increments seq)
  RslPortParams port;
};

class RslSensorModel {
 public:
  // Deterministic for a given seed. Throws std::invalid_argument on
  // update_hz <= 0, a negative tau, noise or resolution, min_dbm >= max_dbm,
  // a zero slope, a full scale <= 0, bits outside 8 .. 16, a negative
  // attenuator, or one whose off level is not below its on level.
  RslSensorModel(const RslSensorParams& params, uint64_t seed);

  // Advances by dt_s [s] with the true RSL [dBm] held over the step. The first
  // call starts the detector settled at that level (the ODU was already on)
  // and produces the first reading; later readings follow every 1 / update_hz.
  void step(double dt_s, double rsl_true_dbm);

  // [dBm] Latest reading, held between updates: lagged true RSL + offset +
  // noise, quantised, clipped to [min_dbm, max_dbm]. min_dbm before the first step.
  double measured_dbm() const { return measured_dbm_; }
  // Latest reading as the ADC code the firmware reads (the port reads it less
  // the attenuator while that is in), and the reading's sequence number (0
  // before the first reading).
  aa::hal::RslSample sample() const {
    return {adc_code_from_dbm(measured_dbm_ - (attenuator_in_ ? params_.port.attenuator_db : 0.0), params_.port), seq_};
  }
  bool attenuator_in() const { return attenuator_in_; }

  // The port's level [dBm] as the ADC's code through the true slope, rounded to
  // the nearest code and clamped to 0 .. code_max.
  static uint16_t adc_code_from_dbm(double port_dbm, const RslPortParams& port = {});
  // Exact inverse of the nominal mapping (no integer truncation) [dBm].
  static double dbm_from_adc_code(uint16_t code, const RslPortParams& port = {});

  const RslSensorParams& params() const { return params_; }

 private:
  void new_reading();

  RslSensorParams params_;
  double period_s_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_noise_{0.0, 1.0};
  bool started_ = false;
  LastCall<1, double> decay_;     // dt -> the AGC's decay over it (the step is fixed)
  double detector_dbm_ = 0.0;     // AGC/detector output: the lagged true RSL
  double since_reading_s_ = 0.0;  // time since the latest reading
  double measured_dbm_;
  bool attenuator_in_ = false;
  uint32_t seq_ = 0;
};

}  // namespace aa::plant
