#include "aa/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "aa/plant/kinematics.hpp"

namespace aa::sim {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kDegToRad = std::numbers::pi / 180.0;

// The far end lies where the boresight pointed at q = 0 before any
// disturbance: the link was aligned there at installation.
const Eigen::Vector3d kFarEndDirection = plant::boresight_base(0.0, 0.0);

}  // namespace

World::World(const ScenarioConfig& config)
    : config_(config),
      step_s_(config.sim.step_s),
      axis_h_(config.motor_h, config.supply_v, config.mount.travel),
      axis_v_(config.motor_v, config.supply_v, config.mount.travel),
      encoder_h_(config.encoder_h),
      encoder_v_(config.encoder_v),
      relay_(config.relay),
      antenna_(config.link.local_antenna, config.link.frequency_ghz * 1e9),
      far_antenna_(config.link.remote_antenna, config.link.frequency_ghz * 1e9),
      link_(config.link),
      rsl_sensor_(config.rsl, config.sim.seed),
      disturbances_(config.events, config.sim.seed) {
  for (const Event& e : config.events) {
    const bool board_fault = e.fault == FaultType::brownout || e.fault == FaultType::overrun;
    if (e.kind == EventKind::fault && !board_fault) faults_pending_.push_back(e);
  }
  std::stable_sort(faults_pending_.begin(), faults_pending_.end(), [](const Event& a, const Event& b) { return a.t_s > b.t_s; });
  axis_h_.set_load_angle_rad(config.mount.q1_init_deg * kDegToRad);
  axis_v_.set_load_angle_rad(config.mount.q2_init_deg * kDegToRad);
  update_truth();
  rsl_sensor_.step(step_s_, truth_.rsl_true_dbm);  // the ODU was already on: first reading, settled
  truth_.rsl_meas_dbm = rsl_sensor_.measured_dbm();
}

void World::schedule_fault(const Event& fault) {
  // Latest first, as the constructor sorts them.
  const auto at = std::find_if(faults_pending_.begin(), faults_pending_.end(), [&](const Event& e) { return e.t_s <= fault.t_s; });
  faults_pending_.insert(at, fault);
}

void World::set_driver(hal::DriveMode mode, uint16_t duty_q15) {
  drive_mode_ = mode;
  duty_q15_ = duty_q15;
}

void World::set_relay_coil(bool energized) { relay_.set_coil(energized); }

void World::set_brake_released(bool released) {
  brake_released_ = released;
  apply_brake();
}

void World::set_supply(bool powered) {
  powered_ = powered;
  apply_brake();
}

void World::apply_brake() {
  const bool engaged = !(powered_ && brake_released_);
  axis_h_.set_brake(engaged);
  axis_v_.set_brake(engaged);
}

void World::start_fault(const Event& e) {
  const std::size_t axis = static_cast<std::size_t>(e.axis);
  const auto hal_axis = static_cast<hal::Axis>(e.axis);
  plant::GearedMotorAxis& motor = axis == 0 ? axis_h_ : axis_v_;
  switch (e.fault) {
    case FaultType::stall: motor.set_jammed(true); break;
    case FaultType::encoder:
      encoder_base_[axis] = true_encoder_counts(hal_axis);
      encoder_fault_[axis] = e.mode == FaultMode::frozen ? EncoderFault::frozen
                             : e.mode == FaultMode::reversed ? EncoderFault::reversed
                                                             : EncoderFault::offset;
      // A jump: the counter loses a motor turn's worth of counts at once.
      if (e.mode == FaultMode::jump) encoder_base_[axis] = (axis == 0 ? config_.encoder_h : config_.encoder_v).counts_per_rev;
      break;
    case FaultType::limit_switch: {
      // The switch at the end the joint is nearer to (high at q = 0).
      const bool high = (axis == 0 ? axis_h_ : axis_v_).load_angle_rad() >= 0.0;
      forced_limits_ |= axis == 0 ? (high ? hal::kLimitQ1High : hal::kLimitQ1Low) : (high ? hal::kLimitQ2High : hal::kLimitQ2Low);
      break;
    }
    case FaultType::relay:
      relay_.set_fault(e.mode == FaultMode::welded ? plant::RelayModel::ContactFault::welded : plant::RelayModel::ContactFault::open);
      break;
    case FaultType::rsl_sensor:
      rsl_fault_ = e.mode;
      rsl_frozen_ = rsl_sensor_.sample();
      break;
    case FaultType::brownout:
    case FaultType::overrun: break;
  }
}

void World::end_fault(const Event& e) {
  const std::size_t axis = static_cast<std::size_t>(e.axis);
  switch (e.fault) {
    case FaultType::stall: (axis == 0 ? axis_h_ : axis_v_).set_jammed(false); break;
    case FaultType::encoder: encoder_fault_[axis] = EncoderFault::none; break;
    case FaultType::limit_switch: forced_limits_ = 0; break;
    case FaultType::relay: relay_.set_fault(plant::RelayModel::ContactFault::none); break;
    case FaultType::rsl_sensor: rsl_fault_ = FaultMode::none; break;
    case FaultType::brownout:
    case FaultType::overrun: break;
  }
}

void World::inject_faults() {
  const double now_s = time_s();
  while (!faults_pending_.empty() && faults_pending_.back().t_s <= now_s + 0.5 * step_s_) {
    start_fault(faults_pending_.back());
    faults_active_.push_back({faults_pending_.back(), faults_pending_.back().t_s + faults_pending_.back().duration_s});
    faults_pending_.pop_back();
  }
  for (auto it = faults_active_.begin(); it != faults_active_.end();) {
    if (it->end_s <= now_s + 0.5 * step_s_) {
      end_fault(it->event);
      it = faults_active_.erase(it);
    } else {
      ++it;
    }
  }
}

hal::RslSample World::rsl_sample() const {
  hal::RslSample sample = rsl_sensor_.sample();
  switch (rsl_fault_) {
    case FaultMode::stuck: sample.code = rsl_frozen_.code; break;    // conversions go on, the level does not
    case FaultMode::rail: sample.code = 0; break;                    // an open input reads the bottom rail
    case FaultMode::silent: sample = rsl_frozen_; break;             // no new conversions
    default: break;
  }
  return sample;
}

double World::bridge_volts() const {
  const double fraction = static_cast<double>(duty_q15_) / hal::kDutyFullQ15;
  switch (drive_mode_) {
    case hal::DriveMode::forward: return config_.supply_v * fraction;
    case hal::DriveMode::reverse: return -config_.supply_v * fraction;
    case hal::DriveMode::brake:
    case hal::DriveMode::coast: return 0.0;
  }
  return 0.0;
}

void World::step() {
  inject_faults();
  // The bridge output reaches the axis whose contact is closed; the other
  // axis (and both while the contacts are in transit) is open-circuited.
  const bool driving = drive_mode_ != hal::DriveMode::coast;
  const double volts = bridge_volts();
  const auto contact = relay_.contact();
  const auto h_terminal = driving && contact == hal::RelayContact::horizontal ? plant::Terminal::driven : plant::Terminal::open;
  const auto v_terminal = driving && contact == hal::RelayContact::vertical ? plant::Terminal::driven : plant::Terminal::open;
  axis_h_.step(step_s_, h_terminal, volts);
  axis_v_.step(step_s_, v_terminal, volts);

  // Current through the common contact decides whether a transfer is hot.
  double contact_current_a = 0.0;
  if (contact == hal::RelayContact::horizontal) contact_current_a = axis_h_.supply_current_a();
  if (contact == hal::RelayContact::vertical) contact_current_a = axis_v_.supply_current_a();
  const bool bridge_active = (drive_mode_ == hal::DriveMode::forward || drive_mode_ == hal::DriveMode::reverse) && duty_q15_ > 0;
  relay_.step(step_s_, contact_current_a, bridge_active);

  ++steps_;
  update_truth();
  rsl_sensor_.step(step_s_, truth_.rsl_true_dbm);
  truth_.rsl_meas_dbm = rsl_sensor_.measured_dbm();
}

void World::update_truth() {
  PlantTruth& t = truth_;
  t.t_s = time_s();
  t.q_deg[0] = axis_h_.load_angle_rad() * kRadToDeg;
  t.q_deg[1] = axis_v_.load_angle_rad() * kRadToDeg;
  t.rate_dps[0] = axis_h_.load_rate_rad_s() * kRadToDeg;
  t.rate_dps[1] = axis_v_.load_rate_rad_s() * kRadToDeg;
  t.drive_v = bridge_volts();
  t.motor_voltage_v[0] = axis_h_.terminal_volts();
  t.motor_voltage_v[1] = axis_v_.terminal_volts();
  t.motor_current_a[0] = t.motor_current_a[1] = axis_h_.motor_current_a();
  t.motor_current_a[2] = axis_v_.motor_current_a();
  t.relay_coil = relay_.coil();
  t.relay_contact = relay_.contact();
  t.relay_transfers = relay_.transfers();
  t.relay_transfers_refused_by_weld = relay_.transfers_refused_by_weld();
  t.relay_transfers_after_weld = relay_.transfers_after_weld();
  t.relay_coil_changes = relay_.coil_changes();
  t.hot_switches = relay_.hot_switches();
  t.hard_stop_contacts = axis_h_.hard_stop_contacts() + axis_v_.hard_stop_contacts();
  t.limit_switches = limit_switches();
  t.brake_engaged = axis_h_.brake_acting();
  t.powered = powered_;
  for (const double q : t.q_deg) {
    if (steps_ > 0 && std::abs(q) > config_.mount.soft_limit_deg) {
      t.past_soft_limit_s += step_s_;
      break;
    }
  }
  for (const double i : t.motor_current_a) t.peak_motor_current_a = std::max(t.peak_motor_current_a, std::abs(i));

  disturbances_.advance_to(t.t_s);
  t.base = disturbances_.base_rotation();
  const double q1_rad = axis_h_.load_angle_rad();
  const double q2_rad = axis_v_.load_angle_rad();
  const double error_rad = pointing_error_({q1_rad, q2_rad, t.base.az_deg, t.base.el_deg},
                                           [&] { return pointing_error_rad(q1_rad, q2_rad); });
  t.pointing_error_deg = error_rad * kRadToDeg;
  t.rx_gain_dbi = rx_gain_({error_rad}, [&] { return antenna_.gain_dbi(error_rad); });
  const BaseRotation far_slip = disturbances_.far_rotation();
  t.far_rotation = {config_.link.far_pointing_az_deg + far_slip.az_deg, config_.link.far_pointing_el_deg + far_slip.el_deg};
  const FarEnd far = far_end_({t.far_rotation.az_deg, t.far_rotation.el_deg}, [&] { return far_end(t.far_rotation); });
  t.far_pointing_error_deg = far.error_rad * kRadToDeg;
  t.far_loss_db = far.loss_db;
  t.rain_rate_mm_h = disturbances_.rain_rate_mm_h();
  t.rain_loss_db = rain_loss_({t.rain_rate_mm_h}, [&] { return link_.rain_loss_db(t.rain_rate_mm_h); });
  t.rsl_true_dbm = link_.rsl_dbm_after_rain(t.rx_gain_dbi, t.rain_loss_db, t.far_loss_db);
}

// The far dish turns on its own mount: the line of sight stays put, so its
// turn is its pointing error (same kinematics as our base, about its axes).
World::FarEnd World::far_end(const BaseRotation& far_rotation) const {
  const double error_rad = plant::angle_between_rad(
      plant::base_rotation(far_rotation.az_deg * kDegToRad, far_rotation.el_deg * kDegToRad) * kFarEndDirection,
      kFarEndDirection);
  return {error_rad, far_antenna_.gain_dbi(0.0) - far_antenna_.gain_dbi(error_rad)};
}

double World::pointing_error_rad(double q1_rad, double q2_rad) const {
  const BaseRotation& base = truth_.base;
  const Eigen::Matrix3d& rotation = base_matrix_(
      {base.az_deg, base.el_deg}, [&] { return plant::base_rotation(base.az_deg * kDegToRad, base.el_deg * kDegToRad); });
  const Eigen::Vector3d boresight = rotation * plant::boresight_base(q1_rad, q2_rad);
  return plant::angle_between_rad(boresight, kFarEndDirection);
}

double World::rx_gain_at_joints_dbi(double q1_deg, double q2_deg) const {
  return antenna_.gain_dbi(pointing_error_rad(q1_deg * kDegToRad, q2_deg * kDegToRad));
}

double World::rsl_at_joints_dbm(double q1_deg, double q2_deg) const {
  return link_.rsl_dbm(rx_gain_at_joints_dbi(q1_deg, q2_deg), truth_.rain_rate_mm_h, truth_.far_loss_db);
}

int32_t World::true_encoder_counts(hal::Axis axis) const {
  const std::size_t i = axis == hal::Axis::q1 ? 0 : 1;
  if (true_counts_step_[i] != steps_) {
    true_counts_[i] = i == 0 ? encoder_h_.counts(axis_h_.motor_angle_rad()) : encoder_v_.counts(axis_v_.motor_angle_rad());
    true_counts_step_[i] = steps_;
  }
  return true_counts_[i];
}

int32_t World::encoder_counts(hal::Axis axis) const {
  const std::size_t i = hal::index(axis);
  const int32_t counts = true_encoder_counts(axis);
  // In uint32: the counter wraps like the hardware one.
  const auto u = [](int32_t x) { return static_cast<uint32_t>(x); };
  switch (encoder_fault_[i]) {
    case EncoderFault::frozen: return encoder_base_[i];
    case EncoderFault::offset: return static_cast<int32_t>(u(counts) + u(encoder_base_[i]));
    case EncoderFault::reversed: return static_cast<int32_t>(2u * u(encoder_base_[i]) - u(counts));
    case EncoderFault::none: break;
  }
  return counts;
}

uint8_t World::limit_switches() const {
  uint8_t bits = 0;
  if (axis_h_.limit_low_pressed()) bits |= hal::kLimitQ1Low;
  if (axis_h_.limit_high_pressed()) bits |= hal::kLimitQ1High;
  if (axis_v_.limit_low_pressed()) bits |= hal::kLimitQ2Low;
  if (axis_v_.limit_high_pressed()) bits |= hal::kLimitQ2High;
  return static_cast<uint8_t>(bits | forced_limits_);
}

}  // namespace aa::sim
