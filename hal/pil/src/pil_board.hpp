#pragma once
// hal::Board of the processor-in-the-loop image: every HAL interface backed
// by the UART link to the host's simulated plant (docs/pil.md). Each request
// from the host brings the inputs (hal_pil::Sensors); the outputs the
// firmware writes are latched and go back in the reply (hal_pil::Actuators);
// telemetry frames go out on the link as the firmware sends them; command
// frames wait in a receive queue on the image. NV storage and the cycle
// counter are the image's own, as on a real board.
#include <cstddef>
#include <cstdint>

#include "aa/hal/board.hpp"
#include "aa/hal_pil/wire.hpp"
#include "board.hpp"
#include "cmsdk_uart.hpp"

namespace aa::port::cm4 {

// The link's transmit side: frames one message onto the UART, and keeps
// the timer counts that took, which the cycle counter leaves out: the
// firmware's work is measured without the link's framing, CRC and UART
// copy, which a real board's telemetry DMA would not charge to a task.
class LinkTx : StaticOnly {
 public:
  LinkTx(CmsdkUart& uart, const CmsdkTimer& timer) : uart_(uart), timer_(timer) {}
  void send(hal_pil::MessageType type, uint16_t seq, const uint8_t* payload, std::size_t len);
  uint32_t link_counts() const { return link_counts_; }

 private:
  CmsdkUart& uart_;
  const CmsdkTimer& timer_;
  uint32_t link_counts_ = 0;  // modulo 2^32, as the timer
  uint8_t frame_[hal_pil::kMaxMessageBytes] = {};
};

class LinkClock final : public hal::TickClock, StaticOnly {
 public:
  explicit LinkClock(const hal_pil::Sensors& in) : in_(in) {}
  uint32_t ticks() const override { return in_.ticks; }
  uint32_t tick_hz() const override { return kTickHz; }

 private:
  const hal_pil::Sensors& in_;
};

// The timer's counts less the link's (LinkTx), plus the host's overrun
// injection (each read adds overrun_extra_us, as SimCycleCounter does).
class LinkCycleCounter final : public hal::CycleCounter, StaticOnly {
 public:
  LinkCycleCounter(const CmsdkTimer& timer, const LinkTx& tx, const hal_pil::Sensors& in)
      : timer_(timer), tx_(tx), in_(in) {}
  uint32_t cycles() const override;
  uint32_t cycles_per_us() const override { return CmsdkTimer::kClockHz / 1000000; }

 private:
  const CmsdkTimer& timer_;
  const LinkTx& tx_;
  const hal_pil::Sensors& in_;
  mutable uint32_t extra_ = 0;
};

class LinkEncoders final : public hal::QuadratureEncoders, StaticOnly {
 public:
  explicit LinkEncoders(const hal_pil::Sensors& in) : in_(in) {}
  hal::Status read_counts(hal::Axis axis, int32_t& counts) override;

 private:
  const hal_pil::Sensors& in_;
};

class LinkBridge final : public hal::MotorDriver, StaticOnly {
 public:
  explicit LinkBridge(hal_pil::Actuators& out) : out_(out) {}
  hal::Status set_output(hal::DriveMode mode, uint16_t duty_q15) override;

 private:
  hal_pil::Actuators& out_;
};

class LinkRelay final : public hal::RelayCoil, public hal::RelayContactSense, StaticOnly {
 public:
  LinkRelay(const hal_pil::Sensors& in, hal_pil::Actuators& out) : in_(in), out_(out) {}
  void set_energized(bool energized) override;
  hal::RelayContact read_contact() override { return in_.relay_contact; }

 private:
  const hal_pil::Sensors& in_;
  hal_pil::Actuators& out_;
};

class LinkRsl final : public hal::RslAdc, StaticOnly {
 public:
  explicit LinkRsl(const hal_pil::Sensors& in) : in_(in) {}
  hal::Status read(hal::RslSample& sample) override;

 private:
  const hal_pil::Sensors& in_;
};

class LinkLimitSwitches final : public hal::LimitSwitches, StaticOnly {
 public:
  explicit LinkLimitSwitches(const hal_pil::Sensors& in) : in_(in) {}
  uint8_t read_pressed() override { return in_.limits_pressed; }

 private:
  const hal_pil::Sensors& in_;
};

class LinkWatchdog final : public hal::Watchdog, StaticOnly {
 public:
  LinkWatchdog(const hal_pil::Sensors& in, hal_pil::Actuators& out) : in_(in), out_(out) {}
  void kick() override { out_.written = static_cast<uint8_t>(out_.written | hal_pil::kKickedWatchdog); }
  hal::ResetCause reset_cause() const override { return in_.reset_cause; }

 private:
  const hal_pil::Sensors& in_;
  hal_pil::Actuators& out_;
};

class LinkBrake final : public hal::HoldingBrake, StaticOnly {
 public:
  explicit LinkBrake(hal_pil::Actuators& out) : out_(out) {}
  void set_released(bool released) override;

 private:
  hal_pil::Actuators& out_;
};

// RAM that survives a firmware restart (the host's SimNvStorage: erased to 0xFF).
class RamNvStorage final : public hal::NvStorage, StaticOnly {
 public:
  RamNvStorage();
  std::size_t size_bytes() const override { return kNvBytes; }
  hal::Status read(std::size_t offset, uint8_t* dst, std::size_t len) override;
  hal::Status write(std::size_t offset, const uint8_t* src, std::size_t len) override;

 private:
  uint8_t cells_[kNvBytes];
};

// Telemetry out on the link at once; commands from a queue the host fills
// (it sends no more than command_slots_free, so the queue never overflows).
class LinkSerialPort final : public hal::TelemetryPort, public hal::CommandPort, StaticOnly {
 public:
  static constexpr std::size_t kQueueFrames = hal_pil::kCommandQueueFrames;
  LinkSerialPort(LinkTx& tx, const hal_pil::Sensors& in, hal_pil::Actuators& out) : tx_(tx), in_(in), out_(out) {}
  hal::Status send(uint8_t channel, const uint8_t* data, std::size_t len) override;
  // The host's queue room before this request, less what went out since.
  std::size_t room_frames() const override;
  hal::Status receive(uint8_t* buf, std::size_t cap, std::size_t& len) override;
  uint32_t lost_frames() const override;

  // A command message from the host; a frame that does not fit is lost.
  void deliver(const uint8_t* data, std::size_t len);
  void count_lost() { ++lost_; }
  std::size_t free_frames() const { return kQueueFrames - count_; }
  void set_request_seq(uint16_t seq) { seq_ = seq; }

 private:
  LinkTx& tx_;
  const hal_pil::Sensors& in_;
  hal_pil::Actuators& out_;
  uint16_t seq_ = 0;
  uint8_t frames_[kQueueFrames][hal::kMaxFrameBytes] = {};
  uint16_t lens_[kQueueFrames] = {};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  uint32_t lost_ = 0;
};

class PilBoard {
 public:
  explicit PilBoard(CmsdkUart& uart) : tx_(uart, timer_) {}
  PilBoard(const PilBoard&) = delete;
  PilBoard& operator=(const PilBoard&) = delete;

  void start() { timer_.start(); }
  hal::Board& hal() { return board_; }
  // Before a request: its inputs, and a fresh set of outputs to latch.
  void begin(uint16_t seq, const hal_pil::Sensors& in);
  // The inputs of the last request taken (what the next one's absent fields keep).
  const hal_pil::Sensors& inputs() const { return in_; }
  hal_pil::Actuators& outputs() { return out_; }
  LinkSerialPort& serial() { return serial_; }
  LinkTx& tx() { return tx_; }
  const CmsdkTimer& timer() const { return timer_; }

 private:
  hal_pil::Sensors in_{};
  hal_pil::Actuators out_{};
  CmsdkTimer timer_;
  LinkTx tx_;
  LinkClock clock_{in_};
  LinkCycleCounter cycles_{timer_, tx_, in_};
  LinkEncoders encoders_{in_};
  LinkBridge bridge_{out_};
  LinkRelay relay_{in_, out_};
  LinkRsl rsl_{in_};
  LinkLimitSwitches limits_{in_};
  RamNvStorage nv_;
  LinkSerialPort serial_{tx_, in_, out_};
  LinkWatchdog watchdog_{in_, out_};
  LinkBrake brake_{out_};
  hal::Board board_{clock_, cycles_, encoders_, bridge_, relay_, relay_, rsl_, limits_, nv_, serial_, serial_, watchdog_, brake_};
};

}  // namespace aa::port::cm4
