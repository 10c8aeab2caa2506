#include "aa/plant/relay.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aa::plant {

RelayModel::RelayModel(const RelayParams& params) : params_(params) {
  if (!(params.operate_s >= 0.0 && params.release_s >= 0.0 && params.bounce_s >= 0.0 &&
        params.bounce_count >= 0 && params.hot_current_a >= 0.0)) {
    throw std::invalid_argument("RelayParams: times, bounce_count and hot_current_a must be >= 0");
  }
}

int RelayModel::bounce_phase(double elapsed_s) const {
  const int settled = 2 * params_.bounce_count;
  if (elapsed_s >= params_.bounce_s) return settled;
  const double slot_s = params_.bounce_s / settled;
  return std::min(settled, static_cast<int>(std::floor(elapsed_s / slot_s)));
}

bool RelayModel::contact_closed() const {
  return !in_transit_ && (!bouncing_ || bounce_phase(bounce_elapsed_s_) % 2 == 0);
}

hal::RelayContact RelayModel::contact_now() const {
  if (!contact_closed() || fault_ == ContactFault::open) return hal::RelayContact::open;
  return armature_ == 0.0 ? hal::RelayContact::horizontal : hal::RelayContact::vertical;
}

void RelayModel::step(double dt_s, double common_current_a, bool driver_active) {
  if (!(dt_s > 0.0)) throw std::invalid_argument("RelayModel::step: dt_s must be > 0");
  const double target = coil_ ? 1.0 : 0.0;
  const double stroke_s = coil_ ? params_.operate_s : params_.release_s;
  int breaks_and_makes = 0;

  const bool welded = fault_ == ContactFault::welded && !in_transit_;
  if (!in_transit_ && armature_ != target && welded && !weld_held_request_) {
    weld_held_request_ = true;
    ++transfers_refused_by_weld_;
  }
  if (!in_transit_ && armature_ != target && !welded) {
    if (weld_held_request_) ++transfers_after_weld_;
    weld_held_request_ = false;
    // Leaving a contact starts a transfer; it breaks now unless in a bounce gap.
    if (contact_closed()) ++breaks_and_makes;
    in_transit_ = true;
    ++transfers_;
    transfer_hot_ = false;
    bouncing_ = false;
  }

  double remaining_s = dt_s;
  if (in_transit_) {
    const double distance = std::abs(target - armature_);
    const double moved = stroke_s > 0.0 ? remaining_s / stroke_s : distance;
    // Any position that rounds onto the contact is an arrival (and a make).
    const double next =
        target > armature_ ? std::min(1.0, armature_ + moved) : std::max(0.0, armature_ - moved);
    if (next == target) {
      armature_ = target;
      in_transit_ = false;
      remaining_s = std::max(0.0, remaining_s - distance * stroke_s);
      ++breaks_and_makes;  // first make
      bouncing_ = params_.bounce_count > 0 && params_.bounce_s > 0.0;
      bounce_elapsed_s_ = 0.0;
    } else {
      armature_ = next;
      remaining_s = 0.0;
    }
  }

  if (bouncing_) {
    const int before = bounce_phase(bounce_elapsed_s_);
    bounce_elapsed_s_ += remaining_s;
    const int after = bounce_phase(bounce_elapsed_s_);
    breaks_and_makes += after - before;
    bouncing_ = after < 2 * params_.bounce_count;
  }

  const bool hot = std::abs(common_current_a) > params_.hot_current_a || driver_active;
  if (breaks_and_makes > 0 && hot && !transfer_hot_) {
    transfer_hot_ = true;
    ++hot_switches_;
  }
  contact_ = contact_now();
}

}  // namespace aa::plant
