#include "aa/sil/firmware_host.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "aa/plant/antenna.hpp"
#include "aa/plant/link.hpp"
#include "aa/plant/motor.hpp"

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
  config.align.beamwidth_mdeg = static_cast<int32_t>(std::lround(antenna.hpbw_deg() * 1000.0));
  config.align.rsl_lag_ms = static_cast<uint32_t>(std::lround(1000.0 * (scenario.rsl.agc_tau_s + 0.5 / scenario.rsl.update_hz)));
  config.align.peak_sweep_mdeg = config.align.beamwidth_mdeg * 6 / 10;
  config.align.search_step_mdeg = config.align.beamwidth_mdeg / 2;
  config.relay.operate_ms = ms_ceil(scenario.relay.operate_s);
  config.relay.release_ms = ms_ceil(scenario.relay.release_s);
  config.relay.bounce_ms = ms_ceil(scenario.relay.bounce_s);
  return config;
}

aamsg::command_t to_command(const sim::CommandEntry& entry, int32_t seq) {
  aamsg::command_t c{};
  c.seq = seq;
  c.utime = static_cast<int64_t>(std::llround(entry.t_s * 1e6));
  c.axis = static_cast<int8_t>(entry.axis);
  switch (entry.kind) {
    case sim::CommandKind::stop: c.kind = aamsg::command_t::KIND_STOP; break;
    case sim::CommandKind::go_to:
      c.kind = aamsg::command_t::KIND_GOTO;
      c.q_mdeg[0] = milli(entry.q1_deg);
      c.q_mdeg[1] = milli(entry.q2_deg);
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
  }
  return c;
}

FirmwareHost::FirmwareHost(sim::World& world, const fw::FirmwareConfig& config, uint32_t start_ticks,
                           uint32_t start_cycles)
    : world_(world),
      board_(world, start_ticks, start_cycles),
      hal_board_(board_.board()),
      config_(config),
      firmware_(std::in_place, hal_board_),
      init_status_(firmware_->init(config)),
      steps_per_tick_(static_cast<uint64_t>(std::llround(1.0 / (world.step_s() * fw::kTickHz)))),
      scheduled_(world.config().commands) {
  std::stable_sort(scheduled_.begin(), scheduled_.end(),
                   [](const sim::CommandEntry& a, const sim::CommandEntry& b) { return a.t_s < b.t_s; });
  for (const auto& e : world.config().events) {
    if (e.kind == sim::EventKind::power_loss) power_losses_.push_back(e);
  }
  std::stable_sort(power_losses_.begin(), power_losses_.end(),
                   [](const sim::Event& a, const sim::Event& b) { return a.t_s < b.t_s; });
}

void FirmwareHost::send(const aamsg::command_t& command) {
  buffer_.resize(static_cast<std::size_t>(command.getEncodedSize()));
  command.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
  send_bytes(buffer_.data(), buffer_.size());
}

void FirmwareHost::send_bytes(const uint8_t* data, std::size_t len) { board_.commands().deliver(data, len); }

void FirmwareHost::before_step() {
  const double half_step_s = 0.5 * world_.step_s();
  while (next_command_ < scheduled_.size() && scheduled_[next_command_].t_s <= world_.time_s() + half_step_s) {
    send(to_command(scheduled_[next_command_++], next_seq_++));
  }
  const double now_s = world_.time_s();
  if (power_back_s_ < 0 && next_power_loss_ < power_losses_.size() &&
      power_losses_[next_power_loss_].t_s <= now_s + half_step_s) {
    // The supply drops: the processor stops, the bridge and the coil go dead.
    // The board's NV storage keeps what was written.
    power_back_s_ = now_s + power_losses_[next_power_loss_++].duration_s;
    world_.set_driver(hal::DriveMode::coast, 0);
    world_.set_relay_coil(false);
  }
  if (power_back_s_ >= 0) {
    if (now_s + half_step_s < power_back_s_) return;
    power_back_s_ = -1.0;
    firmware_.reset();
    firmware_.emplace(hal_board_);  // a cold start: everything but NV storage is new
    init_status_ = firmware_->init(config_);
  }
  if (world_.steps() % steps_per_tick_ == 0) firmware_->tick();
}

}  // namespace aa::sil
