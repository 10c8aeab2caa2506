#pragma once
// The outdoor unit's received-signal-level output as the firmware's 12-bit ADC
// sees it: the AGC/detector lag, a static calibration error, noise, the ODU's
// own quantisation and range, a finite update rate, and the HAL's dB-linear
// ADC mapping (aa/hal/rsl_adc.hpp).
#include <cstdint>
#include <random>

#include "aa/hal/rsl_adc.hpp"

namespace aa::plant {

struct RslSensorParams {
  double agc_tau_s = 0.05;    // [s] first-order AGC/detector time constant (0: none)
  double noise_db_rms = 0.3;  // [dB] white Gaussian noise, one draw per update (0: none)
  double resolution_db = 0.1;  // [dB] the ODU quantises its reading to this step (0: none)
  // [dB] static error of the reading; installers see +/-2..4 dB (set by the scenario).
  double offset_db = 0.0;
  double min_dbm = -100.0;  // [dBm] detector range: readings clip at its ends
  double max_dbm = -10.0;   // [dBm] (a 1.8 m dish on a 2 km hop at 38.5 GHz plans -18 dBm)
  double update_hz = 100.0;  // [Hz] rate of new readings (each one increments seq)
};

class RslSensorModel {
 public:
  // Deterministic for a given seed. Throws std::invalid_argument on
  // update_hz <= 0, a negative tau, noise or resolution, or min_dbm >= max_dbm.
  RslSensorModel(const RslSensorParams& params, uint64_t seed);

  // Advances by dt_s [s] with the true RSL [dBm] held over the step. The first
  // call starts the detector settled at that level (the ODU was already on)
  // and produces the first reading; later readings follow every 1 / update_hz.
  void step(double dt_s, double rsl_true_dbm);

  // [dBm] Latest reading, held between updates: lagged true RSL + offset +
  // noise, quantised, clipped to [min_dbm, max_dbm]. min_dbm before the first step.
  double measured_dbm() const { return measured_dbm_; }
  // Latest reading as the ADC code the firmware reads, and the reading's
  // sequence number (0 before the first reading).
  aa::hal::RslSample sample() const { return {adc_code_from_dbm(measured_dbm_), seq_}; }

  // HAL mapping, rounded to the nearest code and clamped to 0..kRslAdcCodeMax.
  static uint16_t adc_code_from_dbm(double rsl_dbm);
  // Exact inverse of the mapping (no integer truncation) [dBm].
  static double dbm_from_adc_code(uint16_t code);

  const RslSensorParams& params() const { return params_; }

 private:
  void new_reading();

  RslSensorParams params_;
  double period_s_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_noise_{0.0, 1.0};
  bool started_ = false;
  double detector_dbm_ = 0.0;     // AGC/detector output: the lagged true RSL
  double since_reading_s_ = 0.0;  // time since the latest reading
  double measured_dbm_;
  uint32_t seq_ = 0;
};

}  // namespace aa::plant
