#pragma once
// The last good (aligned) position, kept in non-volatile storage so that a
// reset or a power loss resumes from it. Two slots written alternately, each
// with a sequence number and a CRC-16: a write torn by a power loss leaves the
// other slot intact, and the newer valid slot wins on load.
//
// Slot layout (16 bytes, little endian): magic u16 'AA', seq u32,
// q1_mdeg i32, q2_mdeg i32, crc16 u16 (CRC-16/CCITT-FALSE over the first 14 bytes).
#include <cstddef>
#include <cstdint>

#include "aa/fw/nv_slot_pair.hpp"
#include "aa/hal/nv_storage.hpp"

namespace aa::fw {

struct StoredPosition {
  int32_t q_mdeg[2];
  uint32_t seq;
};

class NvPosition {
 public:
  static constexpr std::size_t kSlotBytes = 16;
  explicit NvPosition(hal::NvStorage& nv) : nv_(nv) {}
  // Where the two slots start in the storage (32 bytes used); before load().
  void set_offset(std::size_t base_offset) { base_ = base_offset; }

  // The newer valid slot; false if neither is valid (a blank or corrupt store).
  bool load(StoredPosition& out);
  // Writes into the older slot. io_error / out_of_range from the storage.
  hal::Status save(const int32_t (&q_mdeg)[2]);

  static uint16_t crc16(const uint8_t* data, std::size_t len);

 private:
  bool read_slot(std::size_t index, StoredPosition& out);

  hal::NvStorage& nv_;
  std::size_t base_ = 0;
  NvSlotPair slots_;
};

}  // namespace aa::fw
