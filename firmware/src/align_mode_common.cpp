// What several modes share: ending an alignment, the verdict on a peak, and
// the two modes that only wait (parked, fault).
#include "aa/fw/align_modes.hpp"

namespace aa::fw {

void SupervisorMode::finish_alignment(AlignReason reason) {
  ctx_.searching = false;
  ctx_.futile_tries = 0;
  ctx_.spoiled_probes = 0;
  ctx_.save_last_good();
  // Still below the alarm level (rain): only a further drop starts again.
  ctx_.fade = ctx_.rsl.alarm();
  next_.to_monitor(reason);
}

void SupervisorMode::conclude_on_peak(int32_t level_cdbm, bool probed, AlignReason at_reference, AlignReason fade,
                                      AlignReason beyond_reason) {
  const RslMonitor& rsl = ctx_.rsl;
  const int32_t reference = rsl.config().expected_rsl_cdbm;
  // Commissioning takes a level below the plan only from a probe that showed
  // the mount on its peak; a peak round that merely gained nothing is no proof.
  const bool commissioning =
      probed && !ctx_.reference_measured && level_cdbm >= ctx_.plan_cdbm - ctx_.config.plan_tolerance_cdb;
  if (commissioning || level_cdbm >= reference - rsl.config().alarm_margin_cdb) {
    if (ctx_.rsl.set_expected(level_cdbm) == hal::Status::ok) ctx_.reference_measured = true;
    finish_alignment(at_reference);
    return;
  }
  // Beyond this mount only if the alignment gained nothing on a sudden drop:
  // a slip it corrected leaves, at most, a fade on top.
  const bool gained = level_cdbm >= ctx_.trigger_level_cdbm + rsl.config().alarm_margin_cdb;
  const bool beyond = ctx_.sudden_start && !gained;
  const uint32_t tries = ctx_.futile_tries;
  finish_alignment(beyond ? beyond_reason : fade);
  ctx_.fade = true;
  ctx_.beyond_mount = beyond;
  ctx_.futile_tries = sat_inc(tries);  // the same loss again: look again later, not sooner
}

void ParkedMode::update() {
  if (ctx_.mode_ticks == 1) ctx_.go(ctx_.best_q_mdeg[0], ctx_.best_q_mdeg[1]);
  if (ctx_.rsl.valid() && !ctx_.rsl.alarm()) {
    next_.to_monitor(AlignReason::rsl_back_within_margin);
  } else if (ctx_.mode_ticks >= ctx_.backed_off_ticks(ctx_.config.retry_after_s)) {
    ++ctx_.alignments;
    next_.to_acquire(false, AlignReason::retry_after_giving_up);
  }
}

void FaultMode::enter(bool interrupted) {
  ctx_.beam_met_twice = false;  // the fault may have moved the mount: what met there proves nothing now
  interrupted_ = interrupted;
  entry_level_valid_ = ctx_.rsl.valid();
  entry_level_cdbm_ = ctx_.rsl.filtered_cdbm();
}

void FaultMode::update() {
  if (ctx_.motion.fault()) return;
  // A deep fall while the fault lasted (a slip during it) is a step the
  // monitor never saw: back there, the dead link would look like a slow
  // drop, and a slow drop is never searched.
  const bool fell_deep = entry_level_valid_ && ctx_.rsl.valid() &&
                         entry_level_cdbm_ - ctx_.rsl.filtered_cdbm() > ctx_.config.in_lobe_drop_cdb &&
                         ctx_.rsl.drop_cdb() > ctx_.config.in_lobe_drop_cdb;
  const bool was_interrupted = interrupted_;
  const bool resume = (was_interrupted || fell_deep) && ctx_.rsl.valid() && ctx_.rsl.alarm();
  interrupted_ = false;
  if (!resume) {
    next_.to_monitor(AlignReason::motion_recovered);
    return;
  }
  // Where the mount points now is unknown to the interrupted alignment: the
  // shape tells. A search under way had ruled out the main beam where it
  // began, so its verdict "not here" searches again (afresh: the fault's
  // time is not the search's); so does a fall during the fault.
  ctx_.started_far_below = ctx_.started_far_below || ctx_.searching || fell_deep;
  if (fell_deep) {
    // The step's level is where it left the mount: an alignment that gains on
    // it corrected our own slip (not a loss beyond this mount).
    ctx_.sudden_start = ctx_.sudden_deep = true;
    ctx_.trigger_level_cdbm = ctx_.rsl.filtered_cdbm();
  }
  ctx_.has_fade_level = false;
  ctx_.searching = false;
  ++ctx_.alignments;
  next_.to_verify(VerifyFor::deep_drop, fell_deep && !was_interrupted
                                            ? AlignReason::motion_recovered_fell_deep
                                            : AlignReason::motion_recovered_loss_remains);
}

}  // namespace aa::fw
