#pragma once
// Two slots of one record in NV storage, written alternately with a rising
// sequence number: a write torn by a power loss leaves the other slot
// intact, and the newer valid slot (by wrap-safe comparison) wins on load.
// The record's layout and CRC are its owner's (NvPosition, ParamStore).
#include <cstddef>
#include <cstdint>

#include "aa/hal/nv_storage.hpp"

namespace aa::fw {

class NvSlotPair {
 public:
  // The slot to load, given which are valid and their sequence numbers;
  // -1 if neither is. Writes go on from it (into the other slot).
  int pick(const bool (&valid)[2], const uint32_t (&seq)[2]) {
    if (!valid[0] && !valid[1]) {
      last_seq_ = 0;
      next_slot_ = 0;
      return -1;
    }
    const bool first_newer = valid[0] && (!valid[1] || static_cast<int32_t>(seq[0] - seq[1]) > 0);
    const std::size_t newest = first_newer ? 0 : 1;
    last_seq_ = seq[newest];
    next_slot_ = 1 - newest;
    return static_cast<int>(newest);
  }
  // The sequence number the next write carries.
  uint32_t next_seq() const { return last_seq_ + 1; }
  // One slot's bytes into the older slot of the pair at base; on success it
  // is the newer one. io_error / out_of_range from the storage.
  hal::Status write(hal::NvStorage& nv, std::size_t base, const uint8_t* bytes, std::size_t slot_bytes) {
    const hal::Status status = nv.write(base + next_slot_ * slot_bytes, bytes, slot_bytes);
    if (status == hal::Status::ok) {
      ++last_seq_;
      next_slot_ = 1 - next_slot_;
    }
    return status;
  }

 private:
  uint32_t last_seq_ = 0;
  std::size_t next_slot_ = 0;
};

}  // namespace aa::fw
