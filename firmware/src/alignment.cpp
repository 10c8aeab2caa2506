#include "aa/fw/alignment.hpp"

#include <algorithm>
#include <cstdint>

namespace aa::fw {

ConfigError AlignmentSupervisor::check_config(const Config& c) {
  constexpr std::size_t kHistory = AlignContext::kHistory;
  return ConfigCheck{}
      .range(ConfigField::tick_hz, c.tick_hz, 10, 1000)
      .range(ConfigField::beamwidth_mdeg, c.beamwidth_mdeg, kMinBeamwidthMdeg, kMaxBeamwidthMdeg)
      .range(ConfigField::peak_sweep_mdeg, c.peak_sweep_mdeg, 1, INT32_MAX)
      .range(ConfigField::search_step_mdeg, c.search_step_mdeg, 1, c.beamwidth_mdeg / 2 + 1)
      .range(ConfigField::soft_limit_mdeg, c.soft_limit_mdeg, 1, INT32_MAX)
      // The angle history must reach back over the reading's lag: ms_to_ticks(lag) <= kHistory - 1.
      .refuse_if(uint64_t{c.rsl_lag_ms} * c.tick_hz > (kHistory - 1) * 1000, ConfigField::rsl_lag_ms,
                 ConfigWhy::longer_than_angle_history, c.rsl_lag_ms,
                 static_cast<uint32_t>((kHistory - 1) * 1000 / std::max<uint32_t>(c.tick_hz, 1)))
      .range(ConfigField::max_peak_rounds, c.max_peak_rounds, 1, UINT32_MAX)
      .range(ConfigField::rsl_update_hz, c.rsl_update_hz, 1, 1000)
      .range(ConfigField::agc_tau_ms, c.agc_tau_ms, 0, 10000)
      .range(ConfigField::noise_cdb, c.noise_cdb, 0, 1000)
      .range(ConfigField::resolution_cdb, c.resolution_cdb, 0, 500)
      .error();
}

const char* align_mode_name(int8_t mode) {
  static constexpr const char* kNames[kAlignModeCount] = {"monitor", "verify", "peak",  "acquire",
                                                          "hold",    "manual", "fault", "parked"};
  return mode >= 0 && mode < kAlignModeCount ? kNames[mode] : "?";
}

hal::Status AlignmentSupervisor::configure(const Config& config) {
  if (!check_config(config).ok()) return hal::Status::out_of_range;
  ctx_.configure(config);
  configured_ = true;
  if (!monitor_.configure()) return hal::Status::out_of_range;  // within check_config()'s ranges it takes them
  return hal::Status::ok;
}

bool AlignmentSupervisor::update(Event& event) {
  if (!configured_) return false;
  ctx_.tick();
  if (ctx_.motion.fault() && mode_ != &fault_) {
    const bool interrupted = mode_ == &verify_ || mode_ == &peak_ || mode_ == &acquire_ || mode_ == &parked_;
    if (interrupted) ctx_.motion.stop_motion();  // whatever it was doing stops (a fault of the RSL input leaves motion allowed)
    switch_to(fault_, AlignReason::motion_fault);
    fault_.enter(interrupted);
  }
  RslReading reading;
  while (ctx_.rsl.pop_reading(reading)) mode_->on_sample(ctx_.sample(reading));
  mode_->update();
  if (pending_reason_ == AlignReason::none) return false;
  event = {pending_from_, mode_->id(), pending_reason_};
  pending_reason_ = AlignReason::none;
  return true;
}

void AlignmentSupervisor::switch_to(SupervisorMode& mode, AlignReason reason) {
  if (pending_reason_ == AlignReason::none) pending_from_ = mode_->id();
  pending_reason_ = reason;
  mode_ = &mode;
  ctx_.mode_ticks = 0;
  ctx_.derived = ctx_.derive();  // the noise estimate as it is now, for this mode's dwells and sweeps
}

void AlignmentSupervisor::to_monitor(AlignReason reason) {
  switch_to(monitor_, reason);
  monitor_.enter();
}

void AlignmentSupervisor::to_verify(VerifyFor why, AlignReason reason) {
  switch_to(verify_, reason);
  verify_.enter(why);
}

void AlignmentSupervisor::to_peak(AlignReason reason) {
  switch_to(peak_, reason);
  peak_.enter();
}

void AlignmentSupervisor::to_acquire(bool resume, AlignReason reason) {
  switch_to(acquire_, reason);
  acquire_.enter(resume);
}

void AlignmentSupervisor::to_parked(AlignReason reason) { switch_to(parked_, reason); }

void AlignmentSupervisor::start_align() {
  if (mode_ == &fault_) return;
  ++ctx_.alignments;
  ctx_.fade = false;
  ctx_.has_fade_level = false;
  if (ctx_.rsl.drop_cdb() > ctx_.config.in_lobe_drop_cdb) to_acquire(false, AlignReason::operator_start_deep_drop);
  else to_peak(AlignReason::operator_start);
}

AckReason AlignmentSupervisor::commission(const int32_t (&bearing_mdeg)[2], int32_t radius_mdeg) {
  const AlignConfig& c = ctx_.config;
  if (mode_ == &fault_) return AckReason::fault_blocks_alignment;
  if (radius_mdeg <= 0 || radius_mdeg > c.search_radius_mdeg) return AckReason::radius_beyond_config;
  for (const int32_t q : bearing_mdeg) {
    if (q > c.soft_limit_mdeg || q < -c.soft_limit_mdeg) return AckReason::bearing_beyond;
  }
  ctx_.has_bearing = true;
  ctx_.bearing_q_mdeg[0] = bearing_mdeg[0];
  ctx_.bearing_q_mdeg[1] = bearing_mdeg[1];
  ctx_.bearing_radius_mdeg = radius_mdeg;
  // A new installation: the level found on the peak becomes the reference.
  ctx_.reference_measured = false;
  ++ctx_.alignments;
  ctx_.fade = false;
  ctx_.has_fade_level = false;
  to_acquire(false, AlignReason::operator_commission);
  return AckReason::none;
}

void AlignmentSupervisor::hold() {
  if (mode_ == &peak_ || mode_ == &acquire_ || mode_ == &verify_) ctx_.motion.stop_motion();
  switch_to(hold_, AlignReason::operator_hold);
}

void AlignmentSupervisor::abort() {
  ctx_.motion.stop_motion();
  switch_to(hold_, AlignReason::operator_abort);
}

void AlignmentSupervisor::manual() {
  if (mode_ != &manual_) switch_to(manual_, AlignReason::operator_manual);
}

hal::Status AlignmentSupervisor::set_reference(int32_t reference_cdbm) {
  const hal::Status status = ctx_.rsl.set_expected(reference_cdbm);
  if (status == hal::Status::ok) ctx_.reference_measured = true;
  return status;
}

AlignmentSupervisor::Status AlignmentSupervisor::status() const {
  return {mode(),
          ctx_.fade,
          ctx_.beyond_mount,
          ctx_.reference_measured,
          ctx_.relook_pending,
          ctx_.best_cdbm,
          {ctx_.best_q_mdeg[0], ctx_.best_q_mdeg[1]},
          {ctx_.last_good.q_mdeg[0], ctx_.last_good.q_mdeg[1]},
          ctx_.has_last_good,
          ctx_.alignments,
          acquire_.search_legs()};
}

}  // namespace aa::fw
