#include "board.hpp"

#include "core_m4.hpp"

namespace aa::port::cm4 {

BoardIo g_io;

namespace {

// Written only by the SysTick interrupt; a 32-bit load is atomic on the M4.
volatile uint32_t g_systick_ticks;

constexpr bool valid_range(std::size_t offset, std::size_t len, std::size_t size) {
  return offset <= size && len <= size - offset;
}

}  // namespace

void safe_stop() {
  disable_irq();
  // Coast first: the relay is left where it is, as switching it under the
  // winding's decaying current would arc its contacts.
  g_io.bridge_duty = 0;
  g_io.bridge_mode = static_cast<uint32_t>(hal::DriveMode::coast);
  for (;;) wait_for_interrupt();
}

void StaticOnly::operator delete(void*) noexcept { safe_stop(); }

// ---- SysTick ------------------------------------------------------------------
void SysTickClock::start() {
  static_assert(kCoreClockHz / kTickHz - 1 <= kSysTickMaxReload, "tick period does not fit SysTick's 24 bits");
  reg32(kSysTickCtrl) = 0;
  reg32(kSysTickLoad) = kCoreClockHz / kTickHz - 1;
  reg32(kSysTickVal) = 0;
  // Lowest priority: the tick only counts, fault and link interrupts come first.
  reg32(kScbShpr3) = (reg32(kScbShpr3) & 0x00FFFFFFu) | 0xF0000000u;
  reg32(kSysTickCtrl) = kSysTickCoreClock | kSysTickInterrupt | kSysTickEnable;
}

uint32_t SysTickClock::ticks() const { return g_systick_ticks; }

// ---- DWT cycle counter ------------------------------------------------------
void DwtCycleCounter::start() {
  reg32(kDemcr) = reg32(kDemcr) | kDemcrTrcena;
  reg32(kDwtCyccnt) = 0;
  reg32(kDwtCtrl) = reg32(kDwtCtrl) | kDwtCyccntEna;
}

// Reads 0 on a part without the counter (DWT_CTRL.NOCYCCNT): the scheduler
// then reports no tick work rather than garbage.
uint32_t DwtCycleCounter::cycles() const { return reg32(kDwtCyccnt); }

// ---- Encoders -------------------------------------------------------------------
hal::Status TimerEncoders::read_counts(hal::Axis axis, int32_t& counts) {
  const std::size_t i = hal::index(axis);
  if (i >= hal::kAxisCount) return hal::Status::out_of_range;
  if ((g_io.encoder_fault & (1u << i)) != 0) return hal::Status::io_error;
  counts = static_cast<int32_t>(g_io.encoder_count[i]);  // modulo 2^32, as the HAL specifies
  return hal::Status::ok;
}

// ---- H-bridge -------------------------------------------------------------------
hal::Status BridgeDriver::set_output(hal::DriveMode mode, uint16_t duty_q15) {
  const bool known = mode == hal::DriveMode::coast || mode == hal::DriveMode::forward ||
                     mode == hal::DriveMode::reverse || mode == hal::DriveMode::brake;
  if (!known || duty_q15 > hal::kDutyFullQ15) {
    g_io.bridge_duty = 0;
    g_io.bridge_mode = static_cast<uint32_t>(hal::DriveMode::coast);
    return hal::Status::out_of_range;
  }
  const bool driving = mode == hal::DriveMode::forward || mode == hal::DriveMode::reverse;
  // Duty before direction when it falls, after it when it rises, so a
  // reversal never sees the old duty in the new direction.
  if (!driving) g_io.bridge_duty = 0;
  g_io.bridge_mode = static_cast<uint32_t>(mode);
  if (driving) g_io.bridge_duty = duty_q15;
  return hal::Status::ok;
}

// ---- Relay --------------------------------------------------------------------------
void GpioRelay::set_energized(bool energized) {
  g_io.relay_coil = energized ? 1u : 0u;
  g_io.relay_poles = energized ? kPoleNoClosed : kPoleNcClosed;  // stub: feedback follows the coil
}

hal::RelayContact GpioRelay::read_contact() {
  const uint32_t poles = g_io.relay_poles & (kPoleNcClosed | kPoleNoClosed);
  if (poles == kPoleNcClosed) return hal::RelayContact::horizontal;
  if (poles == kPoleNoClosed) return hal::RelayContact::vertical;
  return hal::RelayContact::open;  // in transit, bouncing, or both read closed (a wiring fault)
}

// ---- RSL ADC ------------------------------------------------------------------------
hal::Status AdcRsl::read(hal::RslSample& sample) {
  if (g_io.rsl_overrun != 0) {
    g_io.rsl_overrun = 0;  // a lost conversion is reported once
    return hal::Status::io_error;
  }
  // The EOC interrupt writes code then seq; read seq around the code so a
  // conversion landing in between is not torn.
  uint32_t seq = 0;
  uint32_t code = 0;
  do {
    seq = g_io.rsl_seq;
    code = g_io.rsl_code;
  } while (seq != g_io.rsl_seq);
  sample.code = static_cast<uint16_t>(code & hal::kRslAdcCodeMax);
  sample.seq = seq;
  return hal::Status::ok;
}

// ---- Limit switches -----------------------------------------------------------------
uint8_t GpioLimitSwitches::read_pressed() {
  constexpr uint32_t kAll = hal::kLimitQ1Low | hal::kLimitQ1High | hal::kLimitQ2Low | hal::kLimitQ2High;
  return static_cast<uint8_t>(g_io.limit_pressed & kAll);
}

// ---- NV storage ---------------------------------------------------------------------
hal::Status EmulatedEeprom::read(std::size_t offset, uint8_t* dst, std::size_t len) {
  if (!valid_range(offset, len, kNvBytes)) return hal::Status::out_of_range;
  for (std::size_t i = 0; i < len; ++i) dst[i] = cells_[offset + i];
  return hal::Status::ok;
}

hal::Status EmulatedEeprom::write(std::size_t offset, const uint8_t* src, std::size_t len) {
  if (!valid_range(offset, len, kNvBytes)) return hal::Status::out_of_range;
  for (std::size_t i = 0; i < len; ++i) cells_[offset + i] = src[i];
  return hal::Status::ok;
}

// ---- Serial link ----------------------------------------------------------------------
hal::Status SerialLink::send(uint8_t channel, const uint8_t* data, std::size_t len) {
  if (channel >= hal::kChannelCount || len > hal::kMaxFrameBytes) return hal::Status::out_of_range;
  // A real port frames the bytes (COBS + CRC) into the DMA buffer and starts
  // the transfer, returning io_error while the previous one is in flight.
  for (std::size_t i = 0; i < len; ++i) g_io.telemetry_last_frame[i] = data[i];
  g_io.telemetry_last_len = static_cast<uint32_t>(len);
  g_io.telemetry_last_channel = channel;
  g_io.telemetry_frames[channel] = g_io.telemetry_frames[channel] + 1u;
  return hal::Status::ok;
}

hal::Status SerialLink::receive(uint8_t* buf, std::size_t cap, std::size_t& len) {
  const std::size_t pending = g_io.command_len;
  if (pending == 0) return hal::Status::no_data;
  if (pending > cap || pending > hal::kMaxFrameBytes) {
    g_io.command_len = 0;  // discarded
    return hal::Status::out_of_range;
  }
  for (std::size_t i = 0; i < pending; ++i) buf[i] = g_io.command_frame[i];
  len = pending;
  g_io.command_len = 0;  // the mailbox is free for the next frame
  return hal::Status::ok;
}

// ---- Watchdog and brake ----------------------------------------------------------------
void IndependentWatchdog::kick() { g_io.watchdog_kicks = g_io.watchdog_kicks + 1u; }  // IWDG->KR = 0xAAAA

hal::ResetCause IndependentWatchdog::reset_cause() const {
  const uint32_t cause = g_io.reset_cause;
  return cause <= static_cast<uint32_t>(hal::ResetCause::software) ? static_cast<hal::ResetCause>(cause)
                                                                    : hal::ResetCause::power_on;
}

void GpioBrake::set_released(bool released) { g_io.brake_release = released ? 1u : 0u; }

// ---- The board ----------------------------------------------------------------------
void CortexM4Board::start() {
  bridge_.set_output(hal::DriveMode::coast, 0);
  relay_.set_energized(false);
  brake_.set_released(false);
  cycles_.start();
  clock_.start();
}

}  // namespace aa::port::cm4

// SysTick exception (vector 15), named in the vector table in startup.cpp.
extern "C" void SysTick_Handler() {
  aa::port::cm4::g_systick_ticks = aa::port::cm4::g_systick_ticks + 1u;
}
