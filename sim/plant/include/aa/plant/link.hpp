#pragma once
// Budget of the microwave hop: what the far end transmits, what the path takes
// away (free space, gases, rain, fixed losses) and what our receiver gets for a
// given gain of our (mis)pointed dish.
#include <cstdint>

#include "aa/plant/antenna.hpp"

namespace aa::plant {

enum class Polarization : uint8_t { horizontal, vertical };

// ITU-R P.838-3 power law of the rain specific attenuation: gamma = k R^alpha.
struct RainCoefficients {
  double k;      // [dB/km / (mm/h)^alpha]
  double alpha;  // [1]
};

struct LinkParams {
  double frequency_ghz = 38.5;  // [GHz]
  double distance_km = 2.0;     // [km] hop length
  double tx_power_dbm = 18.0;   // [dBm] far-end transmitter output
  // Our motorised dish. The budget uses its peak gain (nominal RSL); the
  // simulator builds its AntennaPattern from the same params to get the gain
  // off axis.
  AntennaParams local_antenna{};
  // The far end's dish. The budget uses its peak gain; the simulator builds
  // its AntennaPattern from the same params (taper and floor included) to get
  // the far end's gain towards us when it is turned off boresight.
  AntennaParams remote_antenna{};
  // [deg] The far dish's pointing error at the start of the run (its own
  // installation error), about its vertical and horizontal axes; far_slip
  // events add to it. 0: the far end points straight at us.
  double far_pointing_az_deg = 0.0;
  double far_pointing_el_deg = 0.0;
  double gas_loss_db_per_km = 0.12;  // [dB/km] oxygen + water vapour, ITU-R P.676 at 38-39 GHz
  Polarization polarization = Polarization::horizontal;
  // P.838-3 coefficients. The defaults are for 38.5 GHz only: set both for
  // another frequency.
  RainCoefficients rain_h{0.4108, 0.8779};
  RainCoefficients rain_v{0.3951, 0.8519};
  double rx_threshold_dbm = -85.0;  // [dBm] receiver threshold (QPSK 28 MHz, BER 1e-6)
  double misc_loss_db = 0.0;        // [dB] connectors, radomes, both ends together
};

// [dB] ITU-R P.525 free-space basic loss 20 log10(4 pi d / lambda).
double free_space_loss_db(double distance_m, double wavelength_m);

// [dB/km] ITU-R P.838-3 gamma = k R^alpha for a rain rate R [mm/h] (R <= 0: 0).
double rain_specific_attenuation_db_per_km(double rate_mm_h, double k, double alpha);

class LinkBudget {
 public:
  // Throws std::invalid_argument on a non-positive frequency or distance, or
  // non-physical antenna params.
  explicit LinkBudget(const LinkParams& params);

  double frequency_hz() const { return frequency_hz_; }  // [Hz]
  double wavelength_m() const { return wavelength_m_; }  // [m]
  double fsl_db() const { return fsl_db_; }              // [dB] free-space loss
  double gas_db() const { return gas_db_; }              // [dB] gaseous absorption over the hop
  double local_peak_gain_dbi() const { return local_peak_gain_dbi_; }  // [dBi]
  double remote_gain_dbi() const { return remote_gain_dbi_; }          // [dBi]
  // The P.838-3 coefficients of the configured polarization.
  const RainCoefficients& rain_coefficients() const;
  // [dB] Rain attenuation for a uniform rain rate [mm/h] over the whole hop:
  // the effective path length is taken as the hop length (no P.530 distance
  // factor), so a scenario's rain rate maps to a loss that is easy to check.
  double rain_loss_db(double rain_rate_mm_h) const;
  // [dBm] RSL with our dish on boresight and no rain.
  double nominal_rsl_dbm() const { return rsl_dbm(local_peak_gain_dbi_, 0.0); }
  // [dBm] RSL for our dish's current gain toward the far end [dBi], a rain
  // rate [mm/h] and the far dish's pointing loss towards us [dB] (its peak
  // gain minus its gain towards us; 0 with the far end on boresight). Rain and
  // both ends' mispointing simply add (in dB).
  double rsl_dbm(double rx_gain_dbi, double rain_rate_mm_h, double far_loss_db = 0.0) const;
  // The same, for a rain loss already taken from rain_loss_db() [dB].
  double rsl_dbm_after_rain(double rx_gain_dbi, double rain_loss_db, double far_loss_db) const;
  // [dB] RSL above the receiver threshold (negative: link down).
  double margin_db(double rsl_dbm) const { return rsl_dbm - params_.rx_threshold_dbm; }
  const LinkParams& params() const { return params_; }

 private:
  LinkParams params_;
  double frequency_hz_;
  double wavelength_m_;
  double fsl_db_;
  double gas_db_;
  double local_peak_gain_dbi_;
  double remote_gain_dbi_;
  double rsl_without_rx_gain_dbm_;  // Tx + far gain - fixed path losses
};

}  // namespace aa::plant
