#pragma once
// The simulated world, stepped at a fixed step: the H-bridge output routed by
// the relay to the horizontal pair or the vertical motor, the geared motors
// with their end stops and encoders, the mount kinematics under the base
// rotation of the disturbances, and the link and RSL sensor. It owns time.
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "aa/hal/limit_switches.hpp"
#include "aa/hal/motor_driver.hpp"
#include "aa/hal/relay.hpp"
#include "aa/hal/rsl_adc.hpp"
#include "aa/hal/status.hpp"
#include "aa/plant/antenna.hpp"
#include "aa/plant/encoder.hpp"
#include "aa/plant/last_call.hpp"
#include "aa/plant/link.hpp"
#include "aa/plant/motor.hpp"
#include "aa/plant/relay.hpp"
#include "aa/plant/rsl_sensor.hpp"
#include "aa/sim/disturbances.hpp"
#include "aa/sim/scenario.hpp"

namespace aa::sim {

// Everything the plant knows, for telemetry, CSV and the summary.
struct PlantTruth {
  double t_s = 0.0;
  double q_deg[2] = {0.0, 0.0};
  double rate_dps[2] = {0.0, 0.0};
  double drive_v = 0.0;              // bridge output before the relay (0 when coasting)
  double motor_voltage_v[2] = {0.0, 0.0};  // terminal voltage, horizontal pair and vertical
  double motor_current_a[3] = {0.0, 0.0, 0.0};  // M1, M2, M3
  bool relay_coil = false;
  hal::RelayContact relay_contact = hal::RelayContact::horizontal;
  int relay_transfers = 0;
  int relay_transfers_refused_by_weld = 0;  // coil requests a welded contact held (RelayModel)
  int relay_transfers_after_weld = 0;       // transfers once a weld released towards such a request
  int relay_coil_changes = 0;               // every change of the coil (RelayModel::coil_changes)
  int hot_switches = 0;
  int hard_stop_contacts = 0;
  uint8_t limit_switches = 0;
  bool brake_engaged = false;        // the holding brake acts (both axes share its supply)
  bool powered = true;               // the board's supply was on during the step that ended at t_s (off in a power loss)
  double past_soft_limit_s = 0.0;    // time either joint spent beyond mount.soft_limit_deg
  double peak_motor_current_a = 0.0; // largest |current| of any motor so far
  BaseRotation base;
  double pointing_error_deg = 0.0;
  double rx_gain_dbi = 0.0;
  // The far end: its dish's turn (link.far_pointing_* plus far_slip events),
  // the angle between its boresight and us, and its pointing loss towards us
  // (its peak gain minus its gain towards us), which this end cannot fix.
  BaseRotation far_rotation;
  double far_pointing_error_deg = 0.0;
  double far_loss_db = 0.0;
  double rsl_true_dbm = 0.0;
  double rsl_meas_dbm = 0.0;
  double rain_rate_mm_h = 0.0;
  double rain_loss_db = 0.0;
};

class World {
 public:
  explicit World(const ScenarioConfig& config);

  // Inputs (from the board's HAL implementation or the open-loop drive).
  void set_driver(hal::DriveMode mode, uint16_t duty_q15);
  void set_relay_coil(bool energized);
  // The holding brake engages unless the board is powered and releases it.
  void set_brake_released(bool released);
  void set_supply(bool powered);

  // A plant fault (kind = "fault", not brownout or overrun) decided during
  // the run (campaigns inject at a phase of the firmware); t_s >= now.
  void schedule_fault(const Event& fault);

  // Advances the world by one step of sim.step_s.
  void step();

  double time_s() const { return static_cast<double>(steps_) * step_s_; }
  uint64_t steps() const { return steps_; }
  double step_s() const { return step_s_; }

  // Sensor outputs as the board's pins and peripherals see them.
  int32_t encoder_counts(hal::Axis axis) const;
  int32_t true_encoder_counts(hal::Axis axis) const;
  hal::RelayContact relay_contact() const { return relay_.contact(); }
  hal::RslSample rsl_sample() const;
  uint8_t limit_switches() const;

  const PlantTruth& truth() const { return truth_; }
  // [dBi] Our dish's gain towards the far end with the joints at q1_deg,
  // q2_deg under the base rotation of now; the world does not change. With
  // the joints where they are, it is truth().rx_gain_dbi.
  double rx_gain_at_joints_dbi(double q1_deg, double q2_deg) const;
  // [dBm] The true RSL we would have now with the joints at q1_deg, q2_deg:
  // same base rotation, rain and far end. The counterfactual of a move.
  double rsl_at_joints_dbm(double q1_deg, double q2_deg) const;
  const plant::LinkBudget& link() const { return link_; }
  const plant::AntennaPattern& antenna() const { return antenna_; }
  const plant::AntennaPattern& far_antenna() const { return far_antenna_; }
  const ScenarioConfig& config() const { return config_; }

 private:
  double bridge_volts() const;
  // [rad] Off-axis angle of the far end for these joint angles, base rotation of truth_.
  double pointing_error_rad(double q1_rad, double q2_rad) const;
  // What the far dish's turn does to the link: its off-axis angle towards us
  // and its loss (its peak gain less its gain towards us).
  struct FarEnd {
    double error_rad;
    double loss_db;
  };
  FarEnd far_end(const BaseRotation& far_rotation) const;
  void update_truth();
  void apply_brake();
  void inject_faults();
  void start_fault(const Event& e);
  void end_fault(const Event& e);

  // Plant faults of the scenario (kind = "fault"), sorted by start; the
  // board-level ones (brownout, overrun) are the firmware host's.
  struct ActiveFault {
    Event event;
    double end_s;
  };
  std::vector<Event> faults_pending_;
  std::vector<ActiveFault> faults_active_;
  enum class EncoderFault : uint8_t { none, frozen, offset, reversed };
  EncoderFault encoder_fault_[2] = {EncoderFault::none, EncoderFault::none};
  int32_t encoder_base_[2] = {0, 0};   // frozen / mirrored around / offset by
  uint8_t forced_limits_ = 0;
  FaultMode rsl_fault_ = FaultMode::none;
  hal::RslSample rsl_frozen_{};
  bool powered_ = true;
  bool brake_released_ = true;  // open-loop runs have no firmware to release it

  ScenarioConfig config_;
  double step_s_;
  uint64_t steps_ = 0;
  // The true counts of each axis as of step true_counts_step_: the motors
  // move only in step(), and a tick reads each counter two or three times.
  mutable std::array<int32_t, 2> true_counts_{};
  mutable std::array<uint64_t, 2> true_counts_step_{UINT64_MAX, UINT64_MAX};
  plant::GearedMotorAxis axis_h_;
  plant::GearedMotorAxis axis_v_;
  plant::QuadratureEncoderModel encoder_h_;
  plant::QuadratureEncoderModel encoder_v_;
  plant::RelayModel relay_;
  plant::AntennaPattern antenna_;
  plant::AntennaPattern far_antenna_;
  plant::LinkBudget link_;
  plant::RslSensorModel rsl_sensor_;
  Disturbances disturbances_;
  hal::DriveMode drive_mode_ = hal::DriveMode::coast;
  uint16_t duty_q15_ = 0;
  PlantTruth truth_;
  // The link's trigonometry and logarithms evaluated every step, kept while
  // their inputs stand still (at rest, a steady base, steady rain): exact.
  mutable plant::LastCall<2, Eigen::Matrix3d> base_matrix_;  // (base az, el) -> rotation
  plant::LastCall<4, double> pointing_error_;                 // (q1, q2, base az, el) -> rad
  plant::LastCall<1, double> rx_gain_;                        // pointing error -> dBi
  plant::LastCall<2, FarEnd> far_end_;                        // far rotation -> its error, loss
  plant::LastCall<1, double> rain_loss_;                      // rain rate -> dB
};

}  // namespace aa::sim
