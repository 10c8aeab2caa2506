#include "aa/sil/firmware_host.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "aa/plant/antenna.hpp"
#include "aa/plant/link.hpp"
#include "aa/plant/motor.hpp"
#include "aa/hal_pil/probe.hpp"

namespace aa::sil {
namespace {

// Host-side conversion at the configuration edge: doubles become the
// firmware's fixed-point formats here, never inside the firmware.
fw::Q16_16 q16(double value) { return fw::Q16_16::from_raw(static_cast<int32_t>(std::lround(value * 65536.0))); }

int32_t milli(double value) {
  return static_cast<int32_t>(std::clamp(std::round(value * 1000.0), -2147483648.0, 2147483647.0));
}

uint32_t ms_ceil(double seconds) { return static_cast<uint32_t>(std::ceil(seconds * 1000.0 - 1e-9)); }

fw::AxisModel identified_model(const plant::MotorParams& motor) {
  const plant::MotorConstants c = plant::motor_constants(motor);
  return {q16(c.tf_pole_a_per_s), q16(c.tf_gain_k * c.gear_ratio * 180.0 / std::numbers::pi)};
}

// How long one identical ADC code means a stuck reading. The noise sigma
// dithers the reading across its step q (the coarser of the ODU's resolution
// and the ADC's LSB in dB); on a steady level sitting mid-step a new reading
// keeps the code with p = erf(q / (2 sqrt 2 sigma)) (it leaves only past
// +-q/2). N readings in a row keep it with p^N: a false stuck fault per day
// of 100 Hz readings (8.6e6) stays below 1 % for p^N <= 1e-9, N = ln 1e-9 /
// ln p (21 readings at sigma = q, 54 at q / 2, 445 at q / 4). Where the noise
// cannot dither the step (N beyond 2 000: sigma < q / 5.2), or without noise,
// one code held is a steady link as much as a stuck sensor: no check.
uint32_t rsl_stuck_ms(const plant::RslSensorParams& rsl, uint32_t floor_ms) {
  const plant::RslPortParams& port = rsl.port;
  const double lsb_db = port.adc_full_scale_v * 1000.0 / port.code_max() / std::abs(port.slope_mv_per_db);
  const double step_db = std::max(rsl.resolution_db, lsb_db);
  if (rsl.noise_db_rms <= 0.0) return 0;
  const double p_same = std::erf(step_db / (2.0 * std::numbers::sqrt2 * rsl.noise_db_rms));
  constexpr double kMaxReadings = 2000.0;
  if (!(p_same < 1.0)) return 0;  // erf rounds to 1: no dither at all
  const double readings = p_same <= 0.0 ? 1.0 : std::ceil(std::log(1e-9) / std::log(p_same));
  if (readings > kMaxReadings) return 0;
  // At least 20 readings and the configured floor (a live AGC moves within a second).
  const double ms = std::max(20.0, readings) * 1000.0 / rsl.update_hz;
  return std::max(floor_ms, static_cast<uint32_t>(std::ceil(ms)));
}

}  // namespace

fw::FirmwareConfig firmware_config_for(const sim::ScenarioConfig& scenario) {
  fw::FirmwareConfig config = fw::default_firmware_config();
  config.supply_v = q16(scenario.supply_v);
  const plant::MotorParams* motors[2] = {&scenario.motor_h, &scenario.motor_v};
  const plant::EncoderParams* encoders[2] = {&scenario.encoder_h, &scenario.encoder_v};
  for (std::size_t i = 0; i < 2; ++i) {
    fw::ServoConfig& servo = config.servo[i];
    servo.encoder = {encoders[i]->counts_per_rev, motors[i]->gear_motor_teeth, motors[i]->gear_load_teeth};
    servo.trajectory.model = identified_model(*motors[i]);
    servo.trajectory.u_max_v = q16(0.9 * scenario.supply_v);
    servo.pid = fw::servo_pid_for(servo.trajectory.model, 8000, 900, 1000, config.supply_v);
  }
  // The installer's link plan: the RSL calculated for the path, and our
  // antenna's beamwidth; the reading's lag from the ODU's data sheet.
  const plant::LinkBudget link(scenario.link);
  const plant::AntennaPattern antenna(scenario.link.local_antenna, link.frequency_hz());
  config.rsl.expected_rsl_cdbm = static_cast<int32_t>(std::lround(link.nominal_rsl_dbm() * 100.0));
  config.align.fade_margin_cdb =
      std::max(0, static_cast<int32_t>(std::lround((link.nominal_rsl_dbm() - scenario.link.rx_threshold_dbm) * 100.0)));
  config.align.beamwidth_mdeg = static_cast<int32_t>(std::lround(antenna.hpbw_deg() * 1000.0));
  config.align.rsl_lag_ms = static_cast<uint32_t>(std::lround(1000.0 * (scenario.rsl.agc_tau_s + 0.5 / scenario.rsl.update_hz)));
  // The reading as the ODU's data sheet gives it: the supervisor derives its
  // dwells, averages, probes and sweep speeds from these.
  config.align.rsl_update_hz = static_cast<uint32_t>(std::clamp(std::lround(scenario.rsl.update_hz), 1L, 1000L));
  config.align.agc_tau_ms = static_cast<uint32_t>(std::lround(scenario.rsl.agc_tau_s * 1000.0));
  config.align.noise_cdb = static_cast<int32_t>(std::lround(scenario.rsl.noise_db_rms * 100.0));
  config.align.resolution_cdb = static_cast<int32_t>(std::lround(scenario.rsl.resolution_db * 100.0));
  // The monitor's timing follows the reading's period T: stale after 2.5 T
  // (one late update is no fault), an average over at most 0.16 s of readings
  // (16 at 100 Hz, fewer for a slower reading, whose filter would otherwise
  // trail a slip by seconds), and the fault monitor's rules a few periods
  // beyond: an invalid status for stale + 2 T, one code for as many updates
  // as the noise makes unlikely on a live reading (rsl_stuck_ms above).
  const double period_ms = 1000.0 / scenario.rsl.update_hz;
  config.rsl.stale_ms = std::max<uint32_t>(100, static_cast<uint32_t>(std::ceil(2.5 * period_ms)));
  // The filter: at most 0.16 s of readings (16 at 100 Hz), but enough that
  // the filtered noise is a quarter of the alarm margin, (4 sigma / margin)^2
  // readings, or the alarm flickers on noise alone; at most 64.
  const double margin_db = config.rsl.alarm_margin_cdb / 100.0;
  const double quiet_samples = std::pow(4.0 * scenario.rsl.noise_db_rms / margin_db, 2.0);
  config.rsl.window_samples = static_cast<uint32_t>(
      std::clamp(std::lround(std::max(0.16 * scenario.rsl.update_hz, quiet_samples)), 1L, 64L));
  config.faults.rsl_invalid_ms = std::max<uint32_t>(config.faults.rsl_invalid_ms,
                                                    config.rsl.stale_ms + static_cast<uint32_t>(std::ceil(2.0 * period_ms)));
  config.faults.rsl_stuck_ms = rsl_stuck_ms(scenario.rsl, config.faults.rsl_stuck_ms);
  config.align.peak_sweep_mdeg = config.align.beamwidth_mdeg * 6 / 10;
  config.align.search_step_mdeg = config.align.beamwidth_mdeg / 2;
  // The firmware times the transfer in whole 1 ms ticks: a relay faster than
  // a tick (down to an ideal 0 s) is judged after one.
  config.relay.operate_ms = std::max<uint32_t>(1, ms_ceil(scenario.relay.operate_s));
  config.relay.release_ms = std::max<uint32_t>(1, ms_ceil(scenario.relay.release_s));
  config.relay.bounce_ms = ms_ceil(scenario.relay.bounce_s);
  // The ODU's reading from its datasheet: its range, and whether it has noise
  // at all (without, a stuck reading cannot be told from a steady link).
  // The test port's nominal mapping: the firmware knows the data sheet's
  // slope, not the unit's true one (rsl.slope_error_pct).
  const plant::RslPortParams& port = scenario.rsl.port;
  config.rsl.adc.full_scale_uv = static_cast<uint32_t>(std::lround(port.adc_full_scale_v * 1e6));
  config.rsl.adc.bits = static_cast<uint8_t>(port.adc_bits);
  config.rsl.adc.slope_uv_per_db = static_cast<int32_t>(std::lround(port.slope_mv_per_db * 1000.0));
  config.rsl.adc.zero_cdbm = static_cast<int32_t>(std::lround(port.zero_dbm * 100.0));
  config.rsl.adc.attenuator_cdb = static_cast<int32_t>(std::lround(port.attenuator_db * 100.0));
  config.rsl.adc.attenuator_on_cdbm = static_cast<int32_t>(std::lround(port.attenuator_on_dbm * 100.0));
  config.rsl.adc.attenuator_off_cdbm = static_cast<int32_t>(std::lround(port.attenuator_off_dbm * 100.0));
  config.rsl.floor_cdbm = static_cast<int32_t>(std::lround(scenario.rsl.min_dbm * 100.0));
  config.rsl.ceiling_cdbm = static_cast<int32_t>(std::lround(scenario.rsl.max_dbm * 100.0));
  const int32_t soft_limit_mdeg = milli(scenario.mount.soft_limit_deg);
  for (fw::ServoConfig& servo : config.servo) servo.soft_limit_deg = fw::Q16_16::from_ratio(soft_limit_mdeg, 1000);
  config.commands.soft_limit_mdeg = soft_limit_mdeg;
  config.align.soft_limit_mdeg = soft_limit_mdeg;
  return config;
}

aamsg::command_t to_command(const sim::CommandEntry& entry, int32_t seq) {
  aamsg::command_t c{};
  c.seq = seq;
  c.utime = static_cast<int64_t>(std::llround(entry.t_s * 1e6));
  c.axis = static_cast<int8_t>(entry.axis);
  switch (entry.kind) {
    case sim::CommandKind::stop: c.kind = aamsg::command_t::KIND_STOP; break;
    case sim::CommandKind::clear_fault: c.kind = aamsg::command_t::KIND_CLEAR_FAULT; break;
    case sim::CommandKind::go_to:
      c.kind = aamsg::command_t::KIND_GOTO;
      c.q_mdeg[0] = milli(entry.q1_deg);
      c.q_mdeg[1] = milli(entry.q2_deg);
      break;
    case sim::CommandKind::commission:
      c.kind = aamsg::command_t::KIND_COMMISSION;
      c.q_mdeg[0] = milli(entry.q1_deg);
      c.q_mdeg[1] = milli(entry.q2_deg);
      c.radius_mdeg = milli(entry.radius_deg);
      break;
    case sim::CommandKind::jog:
      c.kind = aamsg::command_t::KIND_JOG;
      c.delta_mdeg = milli(entry.delta_deg);
      break;
    case sim::CommandKind::set_gains:
      c.kind = aamsg::command_t::KIND_SET_GAINS;
      c.kp_mv_per_deg = milli(entry.kp_v_per_deg);
      c.ti_ms = milli(entry.ti_s);
      c.td_ms = milli(entry.td_s);
      break;
    case sim::CommandKind::get_param:
    case sim::CommandKind::set_param:
      c.kind = entry.kind == sim::CommandKind::get_param ? aamsg::command_t::KIND_GET_PARAM : aamsg::command_t::KIND_SET_PARAM;
      c.param_id = static_cast<int16_t>(entry.param_id);
      c.param_value = static_cast<int32_t>(std::clamp(entry.value, -2147483648.0, 2147483647.0));
      break;
  }
  return c;
}

FirmwareHost::FirmwareHost(sim::World& world, const fw::FirmwareConfig& config, uint32_t start_ticks,
                           uint32_t start_cycles)
    : FirmwareHost(world, config, start_ticks, start_cycles, nullptr) {}

FirmwareHost::FirmwareHost(sim::World& world, const fw::FirmwareConfig& config, const Pil& pil)
    : FirmwareHost(world, config, 0, 0, &pil) {}

FirmwareHost::FirmwareHost(sim::World& world, const fw::FirmwareConfig& config, uint32_t start_ticks,
                           uint32_t start_cycles, const Pil* pil)
    : world_(world),
      board_(world, start_ticks, start_cycles),
      hal_board_(board_.board()),
      config_(config),
      steps_per_tick_(static_cast<uint64_t>(std::llround(1.0 / (world.step_s() * fw::kTickHz)))),
      scheduled_(world.config().commands) {
  std::stable_sort(scheduled_.begin(), scheduled_.end(),
                   [](const sim::CommandEntry& a, const sim::CommandEntry& b) { return a.t_s < b.t_s; });
  for (const auto& e : world.config().events) {
    // A brownout is a short supply loss: the brown-out detector holds the processor in reset.
    const bool fault = e.kind == sim::EventKind::fault;
    if (e.kind == sim::EventKind::power_loss || (fault && e.fault == sim::FaultType::brownout)) power_losses_.push_back(e);
    if (fault && e.fault == sim::FaultType::overrun) overruns_.push_back(e);
  }
  const auto by_time = [](const sim::Event& a, const sim::Event& b) { return a.t_s < b.t_s; };
  std::stable_sort(power_losses_.begin(), power_losses_.end(), by_time);
  std::stable_sort(overruns_.begin(), overruns_.end(), by_time);
  if (pil != nullptr) pil_ = std::make_unique<pil::PilLink>(pil->qemu, config, pil->corrupt_every);
  boot();
}

hal_pil::Probe FirmwareHost::probe() const { return pil_ ? pil_->probe() : hal_pil::probe_of(*firmware_); }

// Power-on (the board's reset cause: power_on) and every restart after.
void FirmwareHost::boot() {
  if (pil_) {
    init_error_ = pil_->reset(board_);
    return;
  }
  firmware_.reset();
  firmware_.emplace(hal_board_);
  init_error_ = firmware_->init(config_);
}

// A cold start: everything but NV storage (and the board's reset flags) is new.
void FirmwareHost::restart(hal::ResetCause cause) {
  board_.watchdog().reset(cause);
  boot();
  ++restarts_;
}

void FirmwareHost::run_overruns(double now_s, double half_step_s) {
  if (next_overrun_ < overruns_.size() && overruns_[next_overrun_].t_s <= now_s + half_step_s) {
    const sim::Event& e = overruns_[next_overrun_++];
    if (e.mode == sim::FaultMode::hang) {
      hung_ = true;  // lasts until the watchdog resets the processor
    } else {
      board_.cycles().set_extra_us_per_read(static_cast<uint32_t>(e.work_us));
      overrun_end_s_ = now_s + e.duration_s;
    }
  }
  if (overrun_end_s_ >= 0 && now_s + half_step_s >= overrun_end_s_) {
    board_.cycles().set_extra_us_per_read(0);
    overrun_end_s_ = -1.0;
  }
}

void FirmwareHost::inject(const sim::Event& fault) {
  const auto by_time = [](const sim::Event& a, const sim::Event& b) { return a.t_s < b.t_s; };
  const auto insert = [&](std::vector<sim::Event>& events, std::size_t next) {
    events.insert(std::upper_bound(events.begin() + static_cast<std::ptrdiff_t>(next), events.end(), fault, by_time), fault);
  };
  if (fault.fault == sim::FaultType::brownout) insert(power_losses_, next_power_loss_);
  else if (fault.fault == sim::FaultType::overrun) insert(overruns_, next_overrun_);
  else world_.schedule_fault(fault);
}

void FirmwareHost::send(const aamsg::command_t& command) {
  buffer_.resize(static_cast<std::size_t>(command.getEncodedSize()));
  command.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
  send_bytes(buffer_.data(), buffer_.size());
}

void FirmwareHost::send_bytes(const uint8_t* data, std::size_t len) { board_.commands().deliver(data, len); }

std::vector<hal_sim::Frame>& FirmwareHost::step() {
  telemetry().clear();
  before_step();
  world_.step();
  return telemetry();
}

void FirmwareHost::before_step() {
  const double half_step_s = 0.5 * world_.step_s();
  while (next_command_ < scheduled_.size() && scheduled_[next_command_].t_s <= world_.time_s() + half_step_s) {
    send(to_command(scheduled_[next_command_++], next_seq_++));
  }
  const double now_s = world_.time_s();
  // Losses that overlap merge into one outage: the supply comes back when
  // the last of them is over, and the firmware boots once.
  while (next_power_loss_ < power_losses_.size() && power_losses_[next_power_loss_].t_s <= now_s + half_step_s) {
    const double back_s = now_s + power_losses_[next_power_loss_++].duration_s;
    if (power_back_s_ >= 0) {
      power_back_s_ = std::max(power_back_s_, back_s);
      continue;
    }
    // The supply drops: the processor stops, the bridge and the coil go dead.
    // The board's NV storage keeps what was written.
    power_back_s_ = back_s;
    world_.set_driver(hal::DriveMode::coast, 0);
    world_.set_relay_coil(false);
    world_.set_supply(false);  // the holding brake engages
  }
  if (power_back_s_ >= 0) {
    if (now_s + half_step_s < power_back_s_) return;
    power_back_s_ = -1.0;
    hung_ = false;
    world_.set_supply(true);
    restart(hal::ResetCause::brownout);
  }
  run_overruns(now_s, half_step_s);
  const uint64_t steps = world_.steps();
  if (steps_per_tick_ != 1 && steps % steps_per_tick_ != 0) return;
  if (board_.watchdog().expired()) {
    // The reset floats every output: bridge off, coil off, brake engaged.
    world_.set_driver(hal::DriveMode::coast, 0);
    world_.set_relay_coil(false);
    world_.set_brake_released(false);
    hung_ = false;
    ++watchdog_resets_;
    restart(hal::ResetCause::watchdog);
  }
  if (hung_) return;
  // The firmware times its tasks with the host clock on one tick in
  // kHostTimedEveryTicks only: reading that clock six times a tick cost more
  // than the tick's work. The other ticks measure the injected overrun work
  // alone (and so judge an overrun fault as before); a prime period samples
  // every phase of the 10 ms and 50 ms tasks.
  const uint64_t tick = steps_per_tick_ == 1 ? steps : steps / steps_per_tick_;
  timed_phase_ = timed_tick_ != UINT64_MAX && tick == timed_tick_ + 1 ? (timed_phase_ + 1 == kHostTimedEveryTicks ? 0 : timed_phase_ + 1)
                                         : tick % kHostTimedEveryTicks;
  timed_tick_ = tick;
  board_.cycles().set_host_timed(timed_phase_ == 0);
  if (pil_) {
    pil_->tick(board_);
  } else {
    firmware_->tick();
  }
}

}  // namespace aa::sil
