#pragma once
// The alignment supervisor: watches the RSL and, when it drops because the
// mount moved, finds the far end again with nothing but the RSL reading and
// its own encoders, then stops. Runs at a fixed rate (Config::tick_hz).
//
// Modes (each transition is published as an align_event_t):
//   monitor  watching; a step (StepDetector, or the RSL monitor's alarm with
//            a trend-corrected step) or a sustained drop below the measured
//            reference starts an alignment: a sudden drop of up to
//            in_lobe_drop goes straight to peak, a deeper one to verify's
//            shape probe, a slow one (rain, drift) to verify's slope probe.
//   verify   probes where the mount points, with motion derived from the beam
//            and the reading (Derived). After a slow drop, slope probes of
//            +-HPBW/15 per axis: mispointing has a slope, a fade has none.
//            After a sudden deep drop (a slip, a rain step or the far end), a restart far below the
//            reference, or a peak that ended far below it, shape probes at
//            0, +-d, +-2d: the main beam drops k d^2 and four times that, a
//            floor or a ripple does not. Fade: back to monitor, flagged, not
//            chasing it; never a search before the shape says "not here".
//   peak     per axis (the connected one first, so the relay switches once):
//            one sweep sampled while moving (at least 12 readings), a fit of
//            the main beam's known curvature (PeakFit), a move to the fitted
//            peak. Repeated while the RSL still improves. A peak that ends far
//            below the reference goes to verify's shape probe (a fade on the
//            peak, or a sidelobe: acquire).
//   acquire  search guided by the sidelobes around the last good position
//            (or the bearing COMMISSION gave, within its radius):
//            rows along the fast horizontal axis, spaced by the region where
//            the sidelobes rise above the background, in order of their
//            distance; a row's chord through it gives the beam's azimuth, a
//            climb through its middle the elevation; a search that began
//            with the link up turns back where it goes down. Any reading
//            near the reference stops it and hands over to peak. Bounded by
//            the soft limits and a time budget.
//   parked   the search found nothing: parked at the best position found,
//            alarm raised; a new acquisition after retry_after_s, backed off
//            (x2 each time the same loss remains).
//   hold     the operator froze automatic alignment (HOLD or ABORT).
//   manual   the operator moved the mount (GOTO, JOG): no automatic action
//            until START_ALIGN.
//   fault    a fault is active (docs/faults.md): nothing automatic until it clears.
#include <cstdint>

#include "aa/fw/align_context.hpp"
#include "aa/fw/align_modes.hpp"
#include "aa/fw/align_types.hpp"
#include "aa/fw/config_error.hpp"
#include "aa/fw/nv_position.hpp"
#include "aa/fw/rsl_monitor.hpp"
#include "aa/hal/status.hpp"

namespace aa::fw {

// Owns the mode objects and the context they share; one of them runs each
// tick. The transitions (ModeSwitch) are the supervisor's: each is published
// once per tick as an Event, with the reason of the last one.
class AlignmentSupervisor final : private ModeSwitch {
 public:
  using Config = AlignConfig;
  using Derived = AlignDerived;

  struct Status {
    AlignMode mode;
    bool fade;
    bool beyond_mount;         // on our own peak after a sudden drop: the loss lies beyond this mount
    bool reference_measured;   // the reference is a level measured on the peak (else the plan)
    bool relook_pending;       // a probe the level's own change spoiled is probed again once it settles
    int32_t best_cdbm;
    int32_t best_q_mdeg[2];
    int32_t last_good_q_mdeg[2];
    bool has_last_good;
    uint32_t alignments;
    uint32_t search_legs;
  };

  // An event, for the firmware to publish: from, to, a reason code.
  struct Event {
    AlignMode from;
    AlignMode to;
    AlignReason reason;
  };

  AlignmentSupervisor(MotionPort& motion, RslMonitor& rsl, NvPosition& nv) : ctx_(motion, rsl, nv) {}
  AlignmentSupervisor(const AlignmentSupervisor&) = delete;  // the modes hold references into it
  AlignmentSupervisor& operator=(const AlignmentSupervisor&) = delete;

  hal::Status configure(const Config& config);
  // The rule config breaks first (field, reason, value, bound), or none.
  static ConfigError check_config(const Config& config);
  // The beams served: 0.2 .. 20 deg (a 1.8 m dish at 86 GHz is 0.14 deg: below).
  static constexpr int32_t kMinBeamwidthMdeg = 200;
  static constexpr int32_t kMaxBeamwidthMdeg = 20000;

  // One tick, after the RSL monitor's update(). Returns true and fills event
  // when the mode changed.
  bool update(Event& event);

  // Operator commands.
  void start_align();   // from any mode but fault: align now
  // A first installation (COMMISSION): a search centred on the installer's
  // rough bearing (q1, q2), within radius_mdeg per axis, then peak and a
  // reference measured there. The bearing stands for every search until the
  // mount is aligned (a last good position stored). Why not (none: started).
  AckReason commission(const int32_t (&bearing_mdeg)[2], int32_t radius_mdeg);
  void hold();          // freeze: no automatic alignment
  void abort();         // stop motion and hold
  // The operator's reference (SET_EXPECTED_RSL): it stands as if measured.
  hal::Status set_reference(int32_t reference_cdbm);
  void manual();        // the operator moves the mount

  Status status() const;
  AlignMode mode() const { return mode_->id(); }
  // The parameters derived from the configuration and the noise estimated now.
  const Derived& derived() const { return ctx_.derived; }
  int32_t noise_cdb() const { return ctx_.noise.rms_cdb(); }

 private:
  // ModeSwitch.
  void to_monitor(AlignReason reason) override;
  void to_verify(VerifyFor why, AlignReason reason) override;
  void to_peak(AlignReason reason) override;
  void to_acquire(bool resume, AlignReason reason) override;
  void to_parked(AlignReason reason) override;

  void switch_to(SupervisorMode& mode, AlignReason reason);

  AlignContext ctx_;
  MonitorMode monitor_{ctx_, *this};
  VerifyMode verify_{ctx_, *this};
  PeakMode peak_{ctx_, *this};
  AcquireMode acquire_{ctx_, *this};
  ParkedMode parked_{ctx_, *this};
  FaultMode fault_{ctx_, *this};
  OperatorMode hold_{ctx_, *this, AlignMode::hold};
  OperatorMode manual_{ctx_, *this, AlignMode::manual};
  SupervisorMode* mode_ = &monitor_;
  bool configured_ = false;
  // The first transition of the tick gives the event's "from", the last its reason.
  AlignReason pending_reason_ = AlignReason::none;  // none: no transition this tick
  AlignMode pending_from_ = AlignMode::monitor;
};

}  // namespace aa::fw
