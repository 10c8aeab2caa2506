#include "aa/sil/settled_stop.hpp"

namespace aa::sil {

bool SettledStop::observe(double t_s, fw::AlignMode mode, bool relook_pending, bool powered) {
  const bool resting = (mode == fw::AlignMode::monitor || mode == fw::AlignMode::parked || mode == fw::AlignMode::fault) &&
                       !relook_pending;
  triggered_ = triggered_ || (t_s >= armed_from_s_ && !resting);
  if (!triggered_ || !resting || !powered || t_s < events_end_s_) quiet_since_s_ = -1.0;
  else if (quiet_since_s_ < 0) quiet_since_s_ = t_s;
  return quiet_since_s_ >= 0 && t_s - quiet_since_s_ > settle_s_;
}

}  // namespace aa::sil
