#pragma once
// hal::Board for a bare-metal Cortex-M4F (STM32F407-class: 168 MHz,
// 1 MB flash, 128 KB SRAM). Core peripherals are real: SysTick drives the
// 1 kHz tick, DWT->CYCCNT counts cycles. The board's own peripherals (encoder
// timers, the bridge's PWM, relay and limit GPIO, the RSL ADC, the serial
// link, NV memory) are stubs over BoardIo, a block of volatile words laid
// out like the registers they stand for; each field names the peripheral a
// real board maps there. The stub keeps BoardIo in RAM, so the image runs on
// any Cortex-M4 and a debugger can drive the inputs and watch the outputs.
//
// Everything here is statically allocated: the classes forbid operator new,
// and their deleting destructors (every hal:: interface has a virtual
// destructor) call StaticOnly::operator delete, a trap, so neither the
// library's operator delete nor free is ever linked.
#include <cstddef>
#include <cstdint>

#include "aa/hal/board.hpp"
#include "aa/hal/channels.hpp"

namespace aa::port::cm4 {

inline constexpr uint32_t kCoreClockHz = 168000000;  // after the clock tree is set up (PLL from HSE)
inline constexpr uint32_t kTickHz = 1000;            // SysTick rate: the firmware's tick
inline constexpr std::size_t kNvBytes = 256;         // EEPROM emulation in a flash sector (stub: RAM)

// Relay feedback pole inputs (bits of BoardIo::relay_poles).
inline constexpr uint32_t kPoleNcClosed = 1u << 0;
inline constexpr uint32_t kPoleNoClosed = 1u << 1;

struct BoardIo {
  // Inputs.
  volatile uint32_t encoder_count[hal::kAxisCount];  // TIM2->CNT, TIM5->CNT (32-bit timers, x4 encoder mode)
  volatile uint32_t encoder_fault;  // bit per axis: illegal quadrature transition latched (TIMx->SR)
  volatile uint32_t relay_poles;    // GPIO IDR: kPole*Closed, the relay's second pole
  volatile uint32_t limit_pressed;  // GPIO IDR: hal::kLimit* bits, active high after the input buffers
  volatile uint32_t rsl_code;       // ADC1->DR, 12 bits right-aligned, written by the EOC interrupt
  volatile uint32_t rsl_seq;        // conversions completed (counted by the EOC interrupt)
  volatile uint32_t rsl_overrun;    // ADC1->SR OVR: a conversion was lost
  // Outputs.
  volatile uint32_t bridge_mode;  // hal::DriveMode on the bridge's enable/direction pins
  volatile uint32_t bridge_duty;  // TIM1->CCR1, ARR = hal::kDutyFullQ15
  volatile uint32_t relay_coil;   // GPIO ODR: 1 = coil energised (vertical motor selected)
  volatile uint32_t brake_release;  // GPIO ODR: 1 = holding-brake coil powered (released); floats to 0 in reset
  // Watchdog (IWDG->KR writes) and the reset flags (RCC->CSR), as hal::ResetCause.
  volatile uint32_t watchdog_kicks;
  volatile uint32_t reset_cause;
  // Serial link (USART1 with DMA in a real port; one frame deep here).
  volatile uint32_t command_len;  // != 0: a command frame of that many bytes is waiting in command_frame
  volatile uint8_t command_frame[hal::kMaxFrameBytes];
  volatile uint32_t command_lost;  // frames that arrived while command_frame was full (USART ORE / DMA overrun)
  volatile uint32_t telemetry_frames[hal::kChannelCount];  // frames sent per channel
  volatile uint32_t telemetry_last_channel;
  volatile uint32_t telemetry_last_len;
  volatile uint8_t telemetry_last_frame[hal::kMaxFrameBytes];  // the DMA transmit buffer
};

extern BoardIo g_io;

// Puts the bridge in coast with interrupts off and waits for a reset (the
// watchdog on a real board). For faults and the impossible; never returns.
[[noreturn]] void safe_stop();

struct StaticOnly {
  static void* operator new(std::size_t) = delete;
  static void* operator new[](std::size_t) = delete;
  static void operator delete(void* p) noexcept;  // never called: nothing is deleted; traps to safe_stop()
};

class SysTickClock final : public hal::TickClock, StaticOnly {
 public:
  void start();  // SysTick at kTickHz from the core clock, interrupt on
  uint32_t ticks() const override;
  uint32_t tick_hz() const override { return kTickHz; }
};

class DwtCycleCounter final : public hal::CycleCounter, StaticOnly {
 public:
  void start();  // TRCENA, CYCCNT from 0
  uint32_t cycles() const override;
  uint32_t cycles_per_us() const override { return kCoreClockHz / 1000000; }
};

class TimerEncoders final : public hal::QuadratureEncoders, StaticOnly {
 public:
  hal::Status read_counts(hal::Axis axis, int32_t& counts) override;
};

class BridgeDriver final : public hal::MotorDriver, StaticOnly {
 public:
  hal::Status set_output(hal::DriveMode mode, uint16_t duty_q15) override;
};

// The DPDT relay: one pole switches the driver, the other is the feedback.
// The stub has no relay, so the feedback pole follows the coil at once.
class GpioRelay final : public hal::RelayCoil, public hal::RelayContactSense, StaticOnly {
 public:
  void set_energized(bool energized) override;
  hal::RelayContact read_contact() override;
};

class AdcRsl final : public hal::RslAdc, StaticOnly {
 public:
  hal::Status read(hal::RslSample& sample) override;
};

class GpioLimitSwitches final : public hal::LimitSwitches, StaticOnly {
 public:
  uint8_t read_pressed() override;
};

class IndependentWatchdog final : public hal::Watchdog, StaticOnly {
 public:
  void kick() override;
  hal::ResetCause reset_cause() const override;
};

class GpioBrake final : public hal::HoldingBrake, StaticOnly {
 public:
  void set_released(bool released) override;
};

class EmulatedEeprom final : public hal::NvStorage, StaticOnly {
 public:
  std::size_t size_bytes() const override { return kNvBytes; }
  hal::Status read(std::size_t offset, uint8_t* dst, std::size_t len) override;
  hal::Status write(std::size_t offset, const uint8_t* src, std::size_t len) override;

 private:
  uint8_t cells_[kNvBytes] = {};
};

class SerialLink final : public hal::TelemetryPort, public hal::CommandPort, StaticOnly {
 public:
  hal::Status send(uint8_t channel, const uint8_t* data, std::size_t len) override;
  hal::Status receive(uint8_t* buf, std::size_t cap, std::size_t& len) override;
  // Synchronous here: every send lands in the transmit buffer, none waits.
  std::size_t room_frames() const override { return SIZE_MAX; }
  uint32_t lost_frames() const override { return g_io.command_lost; }
};

// All of the above and the hal::Board that refers to them.
class CortexM4Board {
 public:
  CortexM4Board() = default;
  CortexM4Board(const CortexM4Board&) = delete;
  CortexM4Board& operator=(const CortexM4Board&) = delete;

  // Outputs to their safe state (bridge coast, coil off, brake engaged), then the cycle
  // counter and the SysTick interrupt.
  void start();
  hal::Board& hal() { return board_; }
  uint32_t ticks() const { return clock_.ticks(); }

 private:
  SysTickClock clock_;
  DwtCycleCounter cycles_;
  TimerEncoders encoders_;
  BridgeDriver bridge_;
  GpioRelay relay_;
  AdcRsl rsl_;
  GpioLimitSwitches limits_;
  EmulatedEeprom nv_;
  SerialLink link_;
  IndependentWatchdog watchdog_;
  GpioBrake brake_;
  hal::Board board_{clock_, cycles_, encoders_, bridge_, relay_, relay_, rsl_, limits_, nv_, link_, link_, watchdog_, brake_};
};

}  // namespace aa::port::cm4
