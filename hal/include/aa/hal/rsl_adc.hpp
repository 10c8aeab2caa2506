#pragma once
#include <cstdint>

#include "aa/hal/status.hpp"

namespace aa::hal {

// Received signal level from the outdoor unit's RSL test port (its AGC
// output), sampled by the board's ADC. The port's voltage is linear in dB:
//   V = slope x (level - zero)            (level at the port, see the attenuator below)
// and the ADC reads 0 .. full scale as code 0 .. code_max = 2^bits - 1:
//   code = round(V / full_scale x code_max), clamped to 0 .. code_max.
// Real test ports: 1 to 117 mV/dB, some inverted (a negative slope: the
// voltage falls as the level rises), e.g. 117 mV/dB with 0 V at -60 dBm, or
// -25 mV/dB with 0.25 V at -10 dBm (zero = 0 dBm).
//
// Some ODUs switch a fixed attenuator in front of the detector on strong
// signals: in when the level rises above attenuator_on_cdbm, out when it falls
// below attenuator_off_cdbm (hysteresis: off < on); while it is in, the port
// reads the level less attenuator_cdb. The firmware cannot see the switch, only
// the reading's jump (aa/fw/rsl_monitor.hpp).
//
// Codes 0 and code_max are the rails: the level is at or beyond that end of the
// range (the low end for a positive slope, the high end for an inverted one).
struct RslAdcMapping {
  uint32_t full_scale_uv = 2'500'000;  // [uV] ADC input at code_max; 100'000 .. 10'000'000
  uint8_t bits = 12;                   // [bit] 8 .. 16
  int32_t slope_uv_per_db = 25'000;    // [uV/dB] test-port slope, either sign; |.| 1'000 .. 200'000
  int32_t zero_cdbm = -11'000;         // [cdBm] the level at which the port reads 0 V; -30'000 .. 30'000
  int32_t attenuator_cdb = 0;          // [cdB] attenuator step, 0 (none) .. 3'000
  int32_t attenuator_on_cdbm = -2'100;   // [cdBm] it switches in above this level
  int32_t attenuator_off_cdbm = -2'900;  // [cdBm] and out below this one

  constexpr uint16_t code_max() const { return static_cast<uint16_t>((1u << bits) - 1u); }
};

// The default mapping (RslAdcMapping{}): 12 bits, 25 mV/dB from 0 V at
// -110 dBm to 2.5 V at -10 dBm, i.e. code 0 = -110.00 dBm, code 4095 =
// -10.00 dBm, 2.44 cdB (0.0244 dB) per code:
//   rsl [cdBm] = kRslAdcMinCdbm + code * kRslAdcSpanCdbm / kRslAdcCodeMax
inline constexpr uint16_t kRslAdcCodeMax = 4095;
inline constexpr int32_t kRslAdcMinCdbm = -11000;
inline constexpr int32_t kRslAdcSpanCdbm = 10000;
static_assert(RslAdcMapping{}.code_max() == kRslAdcCodeMax);
static_assert(int64_t{RslAdcMapping{}.full_scale_uv} * 100 / RslAdcMapping{}.slope_uv_per_db == kRslAdcSpanCdbm);

struct RslSample {
  uint16_t code;  // [ADC code] 0 .. the mapping's code_max
  uint32_t seq;   // [count] increments with every new conversion of the ODU's output
};

class RslAdc {
 public:
  virtual ~RslAdc() = default;
  // Latest conversion. ok: sample filled (seq tells whether it is new);
  // io_error: the ADC reported a fault, sample unchanged.
  virtual Status read(RslSample& sample) = 0;
};

}  // namespace aa::hal
