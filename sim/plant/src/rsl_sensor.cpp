#include "aa/plant/rsl_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aa::plant {

namespace {

// Time steps are sums of doubles (10 x 1 ms != 10 ms exactly): a reading falls
// due when this close to its period, so a 1 kHz step gives exactly 100 Hz.
constexpr double kPeriodTolerance = 1e-9;

}  // namespace

RslSensorModel::RslSensorModel(const RslSensorParams& params, uint64_t seed)
    : params_(params), rng_(seed), measured_dbm_(params.min_dbm) {
  const RslPortParams& port = params.port;
  if (!(params.update_hz > 0.0) || params.agc_tau_s < 0.0 || params.noise_db_rms < 0.0 ||
      params.resolution_db < 0.0 || !(params.min_dbm < params.max_dbm) || port.slope_mv_per_db == 0.0 ||
      !(port.adc_full_scale_v > 0.0) || port.adc_bits < 8 || port.adc_bits > 16 || port.attenuator_db < 0.0 ||
      (port.attenuator_db > 0.0 && !(port.attenuator_off_dbm < port.attenuator_on_dbm))) {
    throw std::invalid_argument("RslSensorModel: params out of range");
  }
  period_s_ = 1.0 / params.update_hz;
}

void RslSensorModel::step(double dt_s, double rsl_true_dbm) {
  if (!started_) {
    started_ = true;
    detector_dbm_ = rsl_true_dbm;
    new_reading();
    return;
  }
  // Exact discretisation of the first-order lag for an input held over dt.
  const double decay = decay_({dt_s}, [&] { return params_.agc_tau_s > 0.0 ? std::exp(-dt_s / params_.agc_tau_s) : 0.0; });
  detector_dbm_ = rsl_true_dbm + (detector_dbm_ - rsl_true_dbm) * decay;
  since_reading_s_ += dt_s;
  if (since_reading_s_ + kPeriodTolerance * period_s_ < period_s_) return;
  // A step longer than the period spans several conversions: count them all,
  // only the latest one is visible.
  const auto periods = std::floor(since_reading_s_ / period_s_ + kPeriodTolerance);
  since_reading_s_ = std::max(since_reading_s_ - periods * period_s_, 0.0);
  seq_ += static_cast<uint32_t>(periods) - 1;
  new_reading();
}

void RslSensorModel::new_reading() {
  // The ODU switches its attenuator on its own level, with hysteresis.
  const RslPortParams& port = params_.port;
  if (port.attenuator_db > 0.0) {
    if (detector_dbm_ > port.attenuator_on_dbm) attenuator_in_ = true;
    if (detector_dbm_ < port.attenuator_off_dbm) attenuator_in_ = false;
  }
  double reading = detector_dbm_ + params_.offset_db;
  if (params_.noise_db_rms > 0.0) reading += params_.noise_db_rms * unit_noise_(rng_);
  if (params_.resolution_db > 0.0) {
    reading = std::round(reading / params_.resolution_db) * params_.resolution_db;
  }
  measured_dbm_ = std::clamp(reading, params_.min_dbm, params_.max_dbm);
  ++seq_;
}

uint16_t RslSensorModel::adc_code_from_dbm(double port_dbm, const RslPortParams& port) {
  // V = slope_true x (level - mid) + full scale / 2, mid = the nominal level at mid-scale.
  const double half_v = 0.5 * port.adc_full_scale_v;
  const double mid_dbm = port.zero_dbm + half_v * 1000.0 / port.slope_mv_per_db;
  const double slope_v_per_db = port.slope_mv_per_db * (1.0 + port.slope_error_pct / 100.0) / 1000.0;
  const double volts = half_v + slope_v_per_db * (port_dbm - mid_dbm);
  const double code = std::round(volts / port.adc_full_scale_v * port.code_max());
  return static_cast<uint16_t>(std::clamp(code, 0.0, static_cast<double>(port.code_max())));
}

double RslSensorModel::dbm_from_adc_code(uint16_t code, const RslPortParams& port) {
  const double volts = static_cast<double>(code) * port.adc_full_scale_v / port.code_max();
  return port.zero_dbm + volts * 1000.0 / port.slope_mv_per_db;
}

}  // namespace aa::plant
