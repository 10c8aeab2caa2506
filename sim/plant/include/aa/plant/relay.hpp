#pragma once
// The SPDT relay that routes the one motor driver: coil off, common on NC
// (horizontal pair); coil on, common on NO (vertical motor).
#include <cstdint>

#include "aa/hal/relay.hpp"

namespace aa::plant {

struct RelayParams {
  /** Coil on until the NO contact makes, s (max operate time of an Omron G5V-2-class relay). */
  double operate_s = 0.007;
  /** Coil off until the NC contact makes, s. */
  double release_s = 0.003;
  /** After the first make the contact chatters for this long, s. */
  double bounce_s = 0.001;
  /** Open gaps during bounce_s, count (0: no bounce). */
  int bounce_count = 3;
  /** A break or make with more than this through the common contact is hot, A. */
  double hot_current_a = 0.010;
};

// The armature moves at constant speed between the contacts: a full stroke
// takes operate_s towards NO and release_s towards NC, so a coil toggled
// mid-transit turns the armature back from where it is. The closed contact
// breaks as soon as the armature leaves it. On arrival the contact makes, then
// opens bounce_count times in equal slots over bounce_s, then stays closed.
//
// A transfer starts each time the armature leaves a contact. It counts as hot
// (at most once) if any of its breaks or makes, bounces included, happens in a
// step where |common current| > hot_current_a or the driver is active.
class RelayModel {
 public:
  // Throws std::invalid_argument on negative times or bounce_count.
  explicit RelayModel(const RelayParams& params = {});

  // Takes effect in the next step().
  void set_coil(bool energized) {
    if (energized != coil_) {
      weld_held_request_ = false;  // a new request: not yet refused
      ++coil_changes_;
    }
    coil_ = energized;
  }

  // Fault injection: welded (the armature stays on the contact it rests on,
  // whatever the coil does) or open (the common never makes: reads and
  // conducts as open).
  enum class ContactFault : uint8_t { none, welded, open };
  void set_fault(ContactFault fault) {
    fault_ = fault;
    contact_ = contact_now();
  }

  // Advances by dt_s (> 0). common_current_a: current through the common
  // contact during the step; driver_active: the bridge drives its output
  // (forward, reverse or brake), as opposed to coasting.
  void step(double dt_s, double common_current_a, bool driver_active);

  // Contact state at the end of the last step (kept: read several times a step).
  hal::RelayContact contact() const { return contact_; }
  bool coil() const { return coil_; }
  int transfers() const { return transfers_; }
  // Coil requests a weld held the armature against (each counted once), and
  // transfers made after a weld released it towards a request it had held:
  // with them the plant's transfers reconcile exactly with the coil changes
  // the firmware made (transfers + refused - after_weld).
  int transfers_refused_by_weld() const { return transfers_refused_by_weld_; }
  int transfers_after_weld() const { return transfers_after_weld_; }
  int hot_switches() const { return hot_switches_; }
  // Every change of the coil, whoever made it (the firmware, or its supply
  // lost): what the firmware's switch count plus its coil drops must equal,
  // transfers or not (a weld, a request reversed in transit).
  int coil_changes() const { return coil_changes_; }

 private:
  // Bounce phase: even = closed, odd = open gap; 2*bounce_count = settled.
  int bounce_phase(double elapsed_s) const;
  bool contact_closed() const;
  hal::RelayContact contact_now() const;

  RelayParams params_;
  bool coil_ = false;
  ContactFault fault_ = ContactFault::none;
  bool in_transit_ = false;  // armature off both contacts
  double armature_ = 0.0;    // position: 0 on NC, 1 on NO
  bool bouncing_ = false;
  double bounce_elapsed_s_ = 0.0;
  int transfers_ = 0;
  int transfers_refused_by_weld_ = 0;
  int transfers_after_weld_ = 0;
  bool weld_held_request_ = false;  // the coil's present request was refused by a weld
  int hot_switches_ = 0;
  int coil_changes_ = 0;
  bool transfer_hot_ = false;
  hal::RelayContact contact_ = hal::RelayContact::horizontal;  // contact_now() after the last change
};

}  // namespace aa::plant
