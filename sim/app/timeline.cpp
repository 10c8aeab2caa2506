#include "timeline.hpp"

#include <algorithm>

#include "aa/fw/alignment.hpp"
#include "aa/fw/params.hpp"
#include "aa/ground/reason_text.hpp"
#include "aa/hal/channels.hpp"
#include "aamsg/align_event_t.hpp"
#include "aamsg/command_ack_t.hpp"
#include "aamsg/fault_event_t.hpp"
#include "aamsg/servo_status_t.hpp"

namespace aa::sim {

Timeline::Timeline(const ScenarioConfig& config, std::FILE* out)
    : pending_(config.events), rx_threshold_dbm_(config.link.rx_threshold_dbm), step_s_(config.sim.step_s), out_(out) {
  std::stable_sort(pending_.begin(), pending_.end(), [](const Event& a, const Event& b) { return a.t_s > b.t_s; });
}

namespace {
bool cuts_the_supply(const Event& e) {
  return e.kind == EventKind::power_loss || (e.kind == EventKind::fault && e.fault == FaultType::brownout);
}
}  // namespace

void Timeline::observe(const PlantTruth& t) {
  if (out_ == nullptr) return;
  const bool was_off = off_since_s_ >= 0;
  while (!pending_.empty() && pending_.back().t_s <= t.t_s) {
    const Event& e = pending_.back();
    std::fprintf(out_, "%9.3f s  ", t.t_s);
    switch (e.kind) {
      case EventKind::slip:
        std::fprintf(out_, "slip: base turns az %+.2f deg, el %+.2f deg", e.az_deg, e.el_deg);
        break;
      case EventKind::far_slip:
        std::fprintf(out_, "far_slip: the far-end dish turns az %+.2f deg, el %+.2f deg", e.az_deg, e.el_deg);
        break;
      case EventKind::drift:
        std::fprintf(out_, "drift: az %+.3f deg/s, el %+.3f deg/s for %.0f s", e.az_dps, e.el_dps, e.duration_s);
        break;
      case EventKind::wind:
        std::fprintf(out_, "wind: sway %.2f deg at %.2f Hz, gusts %.2f deg x %.1f/min, for %.0f s",
                     e.amplitude_deg, e.frequency_hz, e.gust_amplitude_deg, e.gust_rate_per_min, e.duration_s);
        break;
      case EventKind::rain:
        std::fprintf(out_, "rain: %.1f mm/h for %.0f s (ramps %.0f s)", e.rate_mm_h, e.duration_s, e.ramp_s);
        break;
      case EventKind::power_loss:
        std::fprintf(out_, "power loss for %.1f s", e.duration_s);
        break;
      case EventKind::fault:
        std::fprintf(out_, "inject fault %s%s%s%s for %.3f s", fault_type_name(e.fault), e.mode == FaultMode::none ? "" : " ",
                     e.mode == FaultMode::none ? "" : fault_mode_name(e.mode),
                     e.fault == FaultType::stall || e.fault == FaultType::encoder || e.fault == FaultType::limit_switch
                         ? (e.axis == 0 ? " on q1" : " on q2")
                         : "",
                     e.duration_s);
        break;
    }
    // A loss while the supply is off only adds to that outage (FirmwareHost merges them).
    if (was_off && cuts_the_supply(e)) std::fprintf(out_, ": the supply is off already (since %.3f s), merged", off_since_s_);
    std::fprintf(out_, "   [RSL %.1f dBm, pointing error %.2f deg]\n", t.rsl_true_dbm, t.pointing_error_deg);
    pending_.pop_back();
  }
  // The truth's supply is the one of the step that ended at t_s: it changed at the step's start.
  const double changed_s = t.t_s - step_s_;
  if (!t.powered && !was_off) off_since_s_ = changed_s;
  if (t.powered && was_off) {
    std::fprintf(out_, "%9.3f s  power back after %.3f s off\n", changed_s, changed_s - off_since_s_);
    off_since_s_ = -1.0;
  }
  // A change is told once it has lasted a second (with 1 dB of hysteresis), so
  // a search sweeping past sidelobes does not flap the story.
  const bool down = link_down_ ? t.rsl_true_dbm < rx_threshold_dbm_ + 1.0 : t.rsl_true_dbm < rx_threshold_dbm_;
  if (down == link_down_) {
    change_since_s_ = -1.0;
  } else if (change_since_s_ < 0) {
    change_since_s_ = t.t_s;
    change_rsl_dbm_ = t.rsl_true_dbm;
  } else if (t.t_s - change_since_s_ >= 1.0) {
    std::fprintf(out_, "%9.3f s  link %s: RSL %.1f dBm (threshold %.1f dBm)\n", change_since_s_,
                 down ? "DOWN" : "up again", change_rsl_dbm_, rx_threshold_dbm_);
    link_down_ = down;
    change_since_s_ = -1.0;
  }
}

}  // namespace aa::sim

namespace aa::sim {
namespace {
const char* kind_name(int8_t kind) {
  switch (kind) {
    case 0: return "stop";
    case 1: return "goto";
    case 2: return "jog";
    case 3: return "set_gains";
    case 4: return "start_align";
    case 5: return "abort";
    case 6: return "hold";
    case 7: return "set_expected_rsl";
    case 8: return "set_thresholds";
    case 9: return "clear_fault";
    case 10: return "get_param";
    case 11: return "set_param";
    case 12: return "commission";
    default: return "?";
  }
}
}  // namespace

void Timeline::observe_frame(double t_s, const hal_sim::Frame& frame) {
  if (out_ == nullptr) return;
  const int len = static_cast<int>(frame.bytes.size());
  if (frame.channel == static_cast<uint8_t>(hal::Channel::command_ack)) {
    aamsg::command_ack_t ack;
    if (ack.decode(frame.bytes.data(), 0, len) < 0) return;
    std::fprintf(out_, "%9.3f s  command #%d %s: %s%s%s\n", t_s, ack.seq, kind_name(ack.kind),
                 ack.result == aamsg::command_ack_t::RESULT_ACCEPTED ? "accepted"
                 : ack.result == aamsg::command_ack_t::RESULT_BUSY   ? "BUSY"
                                                                     : "REJECTED",
                 ack.reason.empty() ? "" : ": ", ack.reason.c_str());
    if (ack.param_id >= 0 && static_cast<std::size_t>(ack.param_id) < fw::kParamCount) {
      const fw::ParamInfo& p = fw::kParams[static_cast<std::size_t>(ack.param_id)];
      std::fprintf(out_, "%9.3f s    %s.%s = %d\n", t_s, fw::reason_text(p.part), fw::reason_text(p.field), ack.param_value);
    }
  } else if (frame.channel == static_cast<uint8_t>(hal::Channel::align_event)) {
    aamsg::align_event_t e;
    if (e.decode(frame.bytes.data(), 0, len) < 0) return;
    std::fprintf(out_, "%9.3f s  align: %s -> %s: %s   [RSL %.1f dBm, q %.3f %.3f deg]\n", t_s, fw::align_mode_name(e.from_mode),
                 fw::align_mode_name(e.to_mode), e.reason.c_str(), e.rsl_cdbm / 100.0, e.q_mdeg[0] / 1000.0, e.q_mdeg[1] / 1000.0);
  } else if (frame.channel == static_cast<uint8_t>(hal::Channel::fault_event)) {
    aamsg::fault_event_t e;
    if (e.decode(frame.bytes.data(), 0, len) < 0) return;
    std::fprintf(out_, "%9.3f s  FAULT %s %s%s (detail %d, active 0x%02x)\n", e.utime / 1e6, e.reason.c_str(),
                 e.raised ? "raised" : "cleared", e.axis == 0 ? " on q1" : e.axis == 1 ? " on q2" : "", e.detail, e.active_mask);
  } else if (frame.channel == static_cast<uint8_t>(hal::Channel::servo_status)) {
    aamsg::servo_status_t status;
    if (status.decode(frame.bytes.data(), 0, len) < 0) return;
    if (status.relay_axis != relay_axis_ && relay_axis_ >= 0) {
      std::fprintf(out_, "%9.3f s  relay: driver now on %s (switch %d)\n", t_s,
                   status.relay_axis == 0 ? "q1 horizontal" : "q2 vertical", status.relay_switches);
    }
    relay_axis_ = status.relay_axis;
  }
}

}  // namespace aa::sim
