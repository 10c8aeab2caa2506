#pragma once
// Every reason the firmware gives, as a number (issue 13, flash): the way
// PX4's events interface does it, the image sends a code and the texts live
// on the ground. Each list below is the one definition of its codes and
// their texts: the firmware uses only the enums (the texts stay in these
// macros, and no firmware object expands them), the host expands the texts
// (aa/ground/reason_text.hpp, host builds only) and fills the records' `string
// reason` from the codes before anyone sees them, so lcm-spy, logs and the
// tools read the same words as before.
//
// A code is its position in its list, counted from 0: append new reasons at
// the end, never reorder or reuse one (a ground tool maps the numbers).
// docs/reasons.md lists them (aa-reasons-doc; ctest reasons.doc_current).
//
//   AlignReason   align_event_t.reason_code: why the supervisor changed mode
//   AckReason     command_ack_t.reason_code: why a command was refused (0: accepted)
//   ConfigPart, ConfigField, ConfigWhy: a refused FirmwareConfig (ConfigError),
//                 shown as "part.field <value> <why> <limit>"
// fault_event_t's reason is the name of its kind (fault_name()): its code is
// the record's own `kind`, so it needs no field of its own.
#include <cstdint>

// X(name, text)
#define AA_FW_ALIGN_REASONS(X)                                                                                       \
  X(none, "")                                                                                                        \
  X(rsl_back_within_margin, "RSL back within the margin")                                                            \
  X(retry_after_giving_up, "retry after giving up")                                                                  \
  X(motion_recovered, "motion layer recovered")                                                                      \
  X(motion_recovered_fell_deep, "motion layer recovered, the level fell deep during the fault: probing the beam's shape") \
  X(motion_recovered_loss_remains, "motion layer recovered, the loss remains: probing the beam's shape")             \
  X(level_settled, "the level settled: probing again")                                                               \
  X(small_loss_stays, "a small loss that stays: probing for mispointing")                                            \
  X(started_far_below, "started far below the reference: probing the beam's shape")                                  \
  X(sudden_deep_drop, "sudden deep drop: probing the beam's shape")                                                  \
  X(slow_sustained_drop, "slow sustained drop: probing for mispointing")                                             \
  X(sudden_drop_peaking, "sudden drop: the mount moved, peaking")                                                    \
  X(aligned_main_beam, "aligned on the main beam")                                                                   \
  X(peak_below_reference_fade, "on our peak, below the reference: a fade")                                           \
  X(peak_below_reference_beyond,                                                                                     \
    "on our peak after a sudden drop, below the reference: the loss lies beyond this mount")                         \
  X(peak_far_below_probing, "peak far below the reference: probing the beam's shape")                                \
  X(peak_far_below_sidelobe, "peak far below the reference: a sidelobe, searching")                                  \
  X(peak_far_below_fade, "on our peak, far below the reference: a fade")                                             \
  X(peak_far_below_beyond, "on our peak after a sudden drop, far below the reference: the loss lies beyond this mount") \
  X(level_moved_during_probe, "the level moved during the probe: looking again once it settles")                     \
  X(slope_mispointing, "probe slope shows mispointing: peaking")                                                     \
  X(slope_on_peak_reference, "both sides alike: on the peak, the reference measured")                                \
  X(slope_fade, "both sides alike: a fade, not chasing it")                                                          \
  X(slope_beyond, "both sides alike: on our peak, the loss lies beyond this mount")                                  \
  X(probe_below_range_searching, "probe: the reading is below its range here: searching")                            \
  X(probe_shallow_peaking_again, "probe: no main-beam shape after a shallow step: peaking again")                    \
  X(probe_shallow, "probe: no main-beam shape after a shallow step")                                                 \
  X(probe_shallow_fade, "probe: no main-beam shape after a shallow step, peaked twice: a fade, no blind search")     \
  X(probe_slow_drop, "probe: no main-beam shape, the drop came slowly")                                              \
  X(probe_slow_drop_fade, "probe: no main-beam shape, but the drop came slowly: a fade, no blind search")            \
  X(probe_sidelobe_searching, "probe: a sidelobe, not the main beam: searching")                                     \
  X(probe_not_main_beam, "probe: not on the main beam: searching")                                                   \
  X(probe_mispointed, "probe: on the main beam, mispointed: peaking")                                                \
  X(probe_on_peak_reference, "probe: on the main beam's peak, the reference measured")                               \
  X(probe_on_peak_fade, "probe: on the main beam's peak: a fade, not chasing it")                                    \
  X(probe_on_peak_beyond, "probe: on our own peak after a sudden drop: the loss lies beyond this mount (far end?)")  \
  X(below_range_nothing, "below the reading's range: nothing to measure")                                            \
  X(below_range_slow_drop, "below the reading's range after a slow drop: a fade or a lost beam, probing once it reads again") \
  X(search_budget_spent, "search budget spent: parked at the best position found")                                   \
  X(chords_meet, "the climbs' chords meet: peaking there")                                                           \
  X(main_beam_found, "main beam found: peaking")                                                                     \
  X(search_area_covered, "search area covered: parked at the best position found")                                   \
  X(motion_fault, "motion layer in fault: no automatic alignment")                                                   \
  X(operator_start_deep_drop, "operator: START_ALIGN, deep drop: searching")                                         \
  X(operator_start, "operator: START_ALIGN")                                                                         \
  X(operator_commission, "operator: COMMISSION: searching around the bearing")                                       \
  X(operator_hold, "operator: HOLD")                                                                                 \
  X(operator_abort, "operator: ABORT")                                                                               \
  X(operator_manual, "operator moves the mount")                                                                     \
  X(climbs_met_again, "the climbs met again where the doubted peak was: the main beam, peaking there")             \
  X(met_twice_far_below_fade, "on the beam two searches met on, far below the reference: a fade")                  \
  X(met_twice_far_below_beyond,                                                                                      \
    "on the beam two searches met on after a sudden drop, far below the reference: the loss lies beyond this mount") \
  X(probe_link_at_risk,                                                                                              \
    "probe: the link fell to its threshold beside the mount, too near it to tell the beam: left here, looked at again later") \
  X(level_moved_again, "the level moved during the probe again: looking again later, backed off")                  \
  X(relook_at_floor_fell_fast,                                                                                       \
    "below the reading's range a minute after a fall faster than a fade mid-probe: probing the beam's shape") \
  X(probe_fast_fall_searching,                                                                                       \
    "probe: no main-beam shape, and the drop, called slow, fell faster than any fade: a sidelobe, searching")

// X(name, text); none (0): accepted.
#define AA_FW_ACK_REASONS(X)                                                                                         \
  X(none, "")                                                                                                        \
  X(not_a_command, "frame is not an aamsg.command_t")                                                                \
  X(unknown_kind, "unknown command kind")                                                                            \
  X(bad_axis, "axis must be 0 (q1) or 1 (q2)")                                                                       \
  X(q1_target_beyond, "q1 target beyond the soft limit")                                                             \
  X(q2_target_beyond, "q2 target beyond the soft limit")                                                             \
  X(jog_larger_than_travel, "jog larger than the travel")                                                            \
  X(kp_out_of_range, "kp out of range")                                                                              \
  X(ti_out_of_range, "ti out of range")                                                                              \
  X(td_out_of_range, "td out of range")                                                                              \
  X(expected_rsl_out_of_range, "expected RSL out of range")                                                          \
  X(alarm_margin_out_of_range, "alarm margin out of range")                                                          \
  X(hysteresis_out_of_range, "hysteresis out of range")                                                              \
  X(hold_out_of_range, "hold time out of range")                                                                     \
  X(unknown_param, "unknown parameter id")                                                                           \
  X(q1_bearing_beyond, "q1 bearing beyond the soft limit")                                                           \
  X(q2_bearing_beyond, "q2 bearing beyond the soft limit")                                                           \
  X(radius_not_positive, "search radius must be positive")                                                           \
  X(jog_past_soft_limit, "jog would pass the soft limit")                                                            \
  X(unknown_command, "unknown command")                                                                              \
  X(fault_blocks_alignment, "fault active: no alignment until it clears")                                            \
  X(motion_fault_active, "motion fault active: CLEAR_FAULT (latched) or wait (transient)")                           \
  X(limit_fault, "limit fault: only motion away from the limit")                                                     \
  X(gains_unstable, "gains unstable on this axis: (a + b K Td) Ti must be >= 2 (ti too short)")                      \
  X(gains_rejected, "gains rejected by the PID")                                                                     \
  X(expected_rsl_rejected, "expected RSL rejected by the monitor")                                                   \
  X(thresholds_rejected, "thresholds rejected by the monitor")                                                       \
  X(radius_beyond_config, "search radius beyond the configured search_radius_mdeg")                                  \
  X(bearing_beyond, "bearing beyond the soft limits")                                                                \
  X(no_latched_fault, "no latched fault to clear (transient faults clear themselves)")                               \
  X(relay_still_disagrees, "relay contact still disagrees with the coil")                                            \
  X(encoder_still_failing, "encoder reads still failing")                                                            \
  X(frame_too_long, "frame too long for the command port")                                                           \
  X(busy, "busy: command queue full, send it again")                                                                 \
  X(param_below_min, "value below the parameter's minimum")                                                          \
  X(param_above_max, "value above the parameter's maximum")

// X(name, text): the FirmwareConfig member a refused field belongs to.
#define AA_FW_CONFIG_PARTS(X) \
  X(none, "?")                \
  X(firmware, "firmware")     \
  X(servo0, "servo[0]")       \
  X(servo1, "servo[1]")       \
  X(align, "align")           \
  X(rsl, "rsl")               \
  X(relay, "relay")           \
  X(faults, "faults")         \
  X(pil, "pil")

// X(name, text): the refused field of its part; none (0): accepted.
#define AA_FW_CONFIG_FIELDS(X)                                         \
  X(none, "")                                                          \
  X(tick_hz, "tick_hz")                                                \
  X(beamwidth_mdeg, "beamwidth_mdeg")                                  \
  X(peak_sweep_mdeg, "peak_sweep_mdeg")                                \
  X(search_step_mdeg, "search_step_mdeg")                              \
  X(soft_limit_mdeg, "soft_limit_mdeg")                                \
  X(rsl_lag_ms, "rsl_lag_ms")                                          \
  X(max_peak_rounds, "max_peak_rounds")                                \
  X(rsl_update_hz, "rsl_update_hz")                                    \
  X(agc_tau_ms, "agc_tau_ms")                                          \
  X(noise_cdb, "noise_cdb")                                            \
  X(resolution_cdb, "resolution_cdb")                                  \
  X(nv_params_offset, "nv_params_offset")                              \
  X(supply_v, "supply_v")                                              \
  X(init, "init")                                                      \
  X(adc_full_scale_uv, "adc.full_scale_uv")                            \
  X(adc_bits, "adc.bits")                                              \
  X(adc_slope_uv_per_db, "adc.slope_uv_per_db")                        \
  X(adc_zero_cdbm, "adc.zero_cdbm")                                    \
  X(adc_attenuator_cdb, "adc.attenuator_cdb")                          \
  X(adc_attenuator_on_cdbm, "adc.attenuator_on_cdbm")                  \
  X(adc_attenuator_off_cdbm, "adc.attenuator_off_cdbm")                \
  X(expected_rsl_cdbm, "expected_rsl_cdbm")                            \
  X(alarm_margin_cdb, "alarm_margin_cdb")                              \
  X(hysteresis_cdb, "hysteresis_cdb")                                  \
  X(hold_ms, "hold_ms")                                                \
  X(window_samples, "window_samples")                                  \
  X(stale_ms, "stale_ms")                                              \
  X(floor_offset_tolerance_cdb, "floor_offset_tolerance_cdb")          \
  X(floor_slope_tolerance_pct, "floor_slope_tolerance_pct")            \
  X(floor_cdbm, "floor_cdbm")                                          \
  X(ceiling_cdbm, "ceiling_cdbm")                                      \
  X(ramp_ms, "ramp_ms")                                                \
  X(stop_window_ms, "stop_window_ms")                                  \
  X(stop_timeout_ms, "stop_timeout_ms")                                \
  X(coast_ms, "coast_ms")                                              \
  X(operate_ms, "operate_ms")                                          \
  X(release_ms, "release_ms")                                          \
  X(bounce_ms, "bounce_ms")                                            \
  X(settle_margin_ms, "settle_margin_ms")                              \
  X(min_dwell_ms, "min_dwell_ms")                                      \
  X(stop_rate_counts_per_s, "stop_rate_counts_per_s")                  \
  X(stable_reads, "stable_reads")                                      \
  X(stall_drive_mv, "stall_drive_mv")                                  \
  X(stall_window_ms, "stall_window_ms")                                \
  X(direction_window_ms, "direction_window_ms")                        \
  X(overtravel_mdeg, "overtravel_mdeg")                                \
  X(rsl_invalid_ms, "rsl_invalid_ms")                                  \
  X(rsl_stuck_ms, "rsl_stuck_ms")                                      \
  X(overrun_ticks, "overrun_ticks")                                    \
  X(clear_hold_ms, "clear_hold_ms")                                    \
  X(boot_hold_ms, "boot_hold_ms")                                      \
  X(stall_min_counts_0, "stall_min_counts[0]")                         \
  X(stall_min_counts_1, "stall_min_counts[1]")                         \
  X(direction_min_counts_0, "direction_min_counts[0]")                 \
  X(direction_min_counts_1, "direction_min_counts[1]")                 \
  X(axes_0_jump_counts_per_tick, "axes[0].jump_counts_per_tick")       \
  X(axes_1_jump_counts_per_tick, "axes[1].jump_counts_per_tick")       \
  X(axes_0_soft_limit_mdeg, "axes[0].soft_limit_mdeg")                 \
  X(axes_1_soft_limit_mdeg, "axes[1].soft_limit_mdeg")                 \
  X(encoder_counts_per_motor_rev, "encoder.counts_per_motor_rev")      \
  X(encoder_gear_motor_teeth, "encoder.gear_motor_teeth")              \
  X(encoder_gear_load_teeth, "encoder.gear_load_teeth")                \
  X(soft_limit_deg, "soft_limit_deg")                                  \
  X(in_position_deg, "in_position_deg")                                \
  X(deadband_deg, "deadband_deg")                                      \
  X(in_position_rate_dps, "in_position_rate_dps")                      \
  X(observer_bandwidth_rad_s, "observer_bandwidth_rad_s")              \
  X(pid_derivative_time_us, "pid.derivative_time_us")                  \
  X(trajectory, "trajectory")                                          \
  X(pid, "pid")                                                        \
  X(pid_output_min, "pid.output_min")                                  \
  X(reset, "reset")                                                    \
  X(kp_mv_per_deg, "kp_mv_per_deg")                                    \
  X(ti_ms, "ti_ms")                                                    \
  X(td_ms, "td_ms")

// X(name, text): what reads after the value ("<field> <value> <why> <limit>").
#define AA_FW_CONFIG_WHYS(X)                                                                                         \
  X(none, "")                                                                                                        \
  X(below_minimum, "is below the firmware's minimum")                                                                \
  X(above_maximum, "is above the firmware's maximum")                                                                \
  X(longer_than_angle_history, "is longer than the firmware's angle history holds, at most")                        \
  X(overlaps_position_slots, "overlaps the last good position's slots")                                              \
  X(store_beyond_nv, "leaves the parameter store beyond the NV storage")                                             \
  X(must_be_positive, "must be positive")                                                                            \
  X(already_called, "was already called")                                                                            \
  X(flatter_than_minimum, "is flatter than the firmware's minimum magnitude")                                        \
  X(not_below_switch_in, "must be below the switch-in level")                                                        \
  X(expected_below_adc_range, "is below the firmware's minimum for the RSL ADC's range and the alarm margin")        \
  X(expected_above_adc_range, "is above the firmware's maximum for the RSL ADC's range and the alarm margin")        \
  X(shorter_than_tick, "is shorter than one tick of the monitor")                                                    \
  X(floor_not_below_threshold, "is not below the alarm threshold (the expected RSL less the alarm margin)")          \
  X(ceiling_not_above_expected, "is at or below the expected RSL")                                                   \
  X(stop_rate_below_one_count, "allows less than one count in stop_window_ms, at least")                             \
  X(deadband_below_in_position, "must not be below in_position_deg")                                                 \
  X(must_not_be_negative, "must not be negative")                                                                    \
  X(refused_by_trajectory, "is refused by the trajectory generator (model, voltage or rate)")                        \
  X(refused_by_pid, "is refused by the PID (gains or times)")                                                        \
  X(output_limits_straddle_zero, "and pid.output_max must lie either side of 0: the limit guard brakes at them")     \
  X(lost_on_link, "was lost on the link")

namespace aa::fw {

#define AA_FW_REASON_ENUMERATOR(name, text) name,
enum class AlignReason : uint8_t { AA_FW_ALIGN_REASONS(AA_FW_REASON_ENUMERATOR) };
enum class AckReason : uint8_t { AA_FW_ACK_REASONS(AA_FW_REASON_ENUMERATOR) };
enum class ConfigPart : uint8_t { AA_FW_CONFIG_PARTS(AA_FW_REASON_ENUMERATOR) };
enum class ConfigField : uint8_t { AA_FW_CONFIG_FIELDS(AA_FW_REASON_ENUMERATOR) };
enum class ConfigWhy : uint8_t { AA_FW_CONFIG_WHYS(AA_FW_REASON_ENUMERATOR) };
#undef AA_FW_REASON_ENUMERATOR

// The code as the records carry it.
template <typename Reason>
constexpr int16_t reason_code(Reason r) {
  return static_cast<int16_t>(r);
}

}  // namespace aa::fw
