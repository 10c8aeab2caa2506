#pragma once
// The host's end of the processor-in-the-loop link (docs/pil.md): it serves
// the simulator's board (SimBoard, the same one the SIL firmware calls) to
// the firmware image over the UART. Per request it samples the board's
// inputs into a Sensors message, sends it with the command frames the image
// has room for, and on the reply applies the outputs the firmware wrote
// (through the same HAL calls), forwards its telemetry frames, and keeps the
// firmware state the judge reads. Lockstep: one request in flight.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "aa/fw/config.hpp"
#include "aa/fw/config_error.hpp"
#include "aa/hal/board.hpp"
#include "aa/hal_pil/wire.hpp"
#include "aa/hal_sim/sim_board.hpp"
#include "aa/pil/qemu_process.hpp"

namespace aa::pil {

// Counts of the link for the run summary.
struct LinkStats {
  uint64_t requests = 0;          // reset and tick requests sent
  uint64_t replies = 0;           // replies received whole (actuators)
  uint64_t telemetry_frames = 0;  // telemetry messages received
  uint64_t bytes_to_image = 0;
  uint64_t bytes_from_image = 0;
  uint64_t lost_requests = 0;     // requests the image refused as a bad frame (no tick ran)
  uint64_t lost_replies = 0;      // replies that never arrived whole (bad CRC, sync lost, timeout)
  uint64_t host_rx_errors = 0;    // messages from the image with a bad CRC or length
  uint64_t image_rx_errors = 0;   // the same on the image, as it last reported
  uint64_t sequence_errors = 0;   // replies with another request's sequence number
  uint64_t telemetry_missing = 0; // telemetry frames the image sent that did not arrive
  uint64_t corrupted_on_purpose = 0;  // requests --pil-corrupt-every damaged
  double wall_s = 0.0;            // time spent on the link
  // Per scheduler task (servo, align, commands, telemetry): work per run,
  // in the image's cycle-counter units (image_cycles_per_us per us).
  std::vector<uint32_t> task_cycles[hal_pil::kTaskSlots];
  std::vector<uint32_t> tick_cycles;  // per tick, the work of every task that ran in it
  uint32_t image_cycles_per_us = 0;
  // The image's main stack (painted at start), from read_status().
  uint32_t stack_high_water_bytes = 0;
  uint32_t stack_size_bytes = 0;
};

class PilLink {
 public:
  // Starts the image in QEMU and sends it the configuration.
  PilLink(const QemuOptions& qemu, const fw::FirmwareConfig& config, uint32_t corrupt_every = 0);

  // A cold start of the firmware with this reset cause; init()'s verdict.
  fw::ConfigError reset(hal_sim::SimBoard& board);
  // One firmware tick.
  void tick(hal_sim::SimBoard& board);
  // Asks the image for its stack's high-water mark (into stats()).
  void read_status();

  const hal_pil::Probe& probe() const { return probe_; }
  // Command frames waiting in the image's queue, as its last reply said.
  std::size_t commands_queued() const { return hal_pil::kCommandQueueFrames - std::min<std::size_t>(slots_free_, hal_pil::kCommandQueueFrames); }
  const LinkStats& stats() const { return stats_; }

 private:
  QemuProcess qemu_;
  uint32_t corrupt_every_;
  uint16_t seq_ = 0;
  uint8_t slots_free_ = 0;
  hal_pil::FrameReader reader_;
  hal_pil::Probe probe_{};
  hal_pil::Sensors last_sent_{};     // the inputs the image holds (absent fields keep them)
  hal_pil::Actuators last_reply_{};  // the groups a reply may leave out
  bool need_full_ = true;            // after a loss: every field, and a full reply
  LinkStats stats_;
  std::vector<uint8_t> out_;
  std::vector<uint8_t> payload_;

  hal_pil::Sensors sample(hal_sim::SimBoard& board) const;
  // Sends one message and waits for its reply; false if it was lost.
  bool request(hal_pil::MessageType type, hal_sim::SimBoard* board, hal_pil::Actuators& out,
               std::vector<uint8_t>* tail);
  void send(hal_pil::MessageType type);
  void set_low_water(std::size_t bytes);  // SO_RCVLOWAT: recv wakes for at least this many bytes
  std::size_t low_water_ = 1;
  void apply(const hal_pil::Actuators& a, hal_sim::SimBoard& board);
};

}  // namespace aa::pil
