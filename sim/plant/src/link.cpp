#include "aa/plant/link.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace aa::plant {

namespace {

bool valid_dish(const AntennaParams& a) {
  return a.diameter_m > 0.0 && a.efficiency > 0.0 && a.efficiency <= 1.0;
}

}  // namespace

double free_space_loss_db(double distance_m, double wavelength_m) {
  return 20.0 * std::log10(4.0 * std::numbers::pi * distance_m / wavelength_m);
}

double rain_specific_attenuation_db_per_km(double rate_mm_h, double k, double alpha) {
  return rate_mm_h > 0.0 ? k * std::pow(rate_mm_h, alpha) : 0.0;
}

LinkBudget::LinkBudget(const LinkParams& params) : params_(params) {
  if (!(params.frequency_ghz > 0.0) || !(params.distance_km > 0.0) ||
      !valid_dish(params.local_antenna) || !valid_dish(params.remote_antenna)) {
    throw std::invalid_argument("LinkBudget: frequency, distance or antenna params out of range");
  }
  frequency_hz_ = params.frequency_ghz * 1e9;
  wavelength_m_ = kSpeedOfLightMPerS / frequency_hz_;
  fsl_db_ = free_space_loss_db(params.distance_km * 1e3, wavelength_m_);
  gas_db_ = params.gas_loss_db_per_km * params.distance_km;
  local_peak_gain_dbi_ = dish_peak_gain_dbi(params.local_antenna.diameter_m,
                                            params.local_antenna.efficiency, wavelength_m_);
  remote_gain_dbi_ = dish_peak_gain_dbi(params.remote_antenna.diameter_m,
                                        params.remote_antenna.efficiency, wavelength_m_);
  rsl_without_rx_gain_dbm_ =
      params.tx_power_dbm + remote_gain_dbi_ - fsl_db_ - gas_db_ - params.misc_loss_db;
}

const RainCoefficients& LinkBudget::rain_coefficients() const {
  return params_.polarization == Polarization::vertical ? params_.rain_v : params_.rain_h;
}

double LinkBudget::rain_loss_db(double rain_rate_mm_h) const {
  const RainCoefficients& c = rain_coefficients();
  return rain_specific_attenuation_db_per_km(rain_rate_mm_h, c.k, c.alpha) * params_.distance_km;
}

double LinkBudget::rsl_dbm(double rx_gain_dbi, double rain_rate_mm_h, double far_loss_db) const {
  return rsl_dbm_after_rain(rx_gain_dbi, rain_loss_db(rain_rate_mm_h), far_loss_db);
}

double LinkBudget::rsl_dbm_after_rain(double rx_gain_dbi, double rain_loss_db, double far_loss_db) const {
  return rsl_without_rx_gain_dbm_ + rx_gain_dbi - rain_loss_db - far_loss_db;
}

}  // namespace aa::plant
