#pragma once
// The firmware state the host's judge (sil::AlignmentMetrics) reads, taken
// from a running aa::fw::Firmware: on the host from the SIL firmware, on the
// image from its own and sent in every reply. One function, both ends.
#include "aa/fw/firmware.hpp"
#include "aa/hal_pil/wire.hpp"

namespace aa::hal_pil {

inline Probe probe_of(const fw::Firmware& firmware) {
  Probe p;
  p.align_mode = static_cast<int8_t>(firmware.alignment().mode());
  const fw::AlignmentSupervisor::Status status = firmware.alignment().status();
  if (status.beyond_mount) p.flags = static_cast<uint8_t>(p.flags | kProbeBeyondMount);
  if (status.fade) p.flags = static_cast<uint8_t>(p.flags | kProbeFade);
  if (status.relook_pending) p.flags = static_cast<uint8_t>(p.flags | kProbeRelookPending);
  for (std::size_t a = 0; a < hal::kAxisCount; ++a) {
    const fw::AxisServo& servo = firmware.servo(static_cast<hal::Axis>(a));
    p.target_raw[a] = servo.target_deg().raw();
    if (servo.wants_drive()) p.flags = static_cast<uint8_t>(p.flags | (kProbeWantsDrive << a));
    if (servo.in_position()) p.flags = static_cast<uint8_t>(p.flags | (kProbeInPosition << a));
  }
  p.alignments = status.alignments;
  return p;
}

}  // namespace aa::hal_pil
