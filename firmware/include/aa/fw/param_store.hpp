#pragma once
// The parameter values an operator set (params.hpp), kept in NV storage so
// that they are in force again after a restart or a power loss. Two slots
// written alternately, each with a version, a sequence number and a CRC-16
// (NvPosition's): a write torn by a power loss leaves the other slot intact,
// and the newer valid slot wins on load. A store that is blank, corrupt or
// of another version leaves the configuration's values (the defaults) in
// force, and says which it was (servo_status_t.param_store).
//
// Slot layout (kSlotBytes, little endian): magic u16 'AP', version u8,
// count u8 (kParamCount), seq u32, set u32 (bit i: parameter i was set),
// value i32 x kParamCount (by ParamId), crc16 u16 over the bytes before it.
#include <cstddef>
#include <cstdint>

#include "aa/fw/nv_slot_pair.hpp"
#include "aa/fw/params.hpp"
#include "aa/hal/nv_storage.hpp"

namespace aa::fw {

struct StoredParams {
  uint32_t set = 0;                  // bit i: value[i] was set by command
  int32_t value[kParamCount] = {};   // by ParamId, in the parameter's unit
};

// What the last load or save found; values as in servo_status_t.PARAMS_*.
enum class ParamStoreState : int8_t {
  blank = 0,          // nothing stored: the configuration's values
  loaded = 1,         // stored values in force
  corrupt = 2,        // no valid slot (CRC, or the storage failed): the configuration's values
  other_version = 3,  // written by another firmware's table: the configuration's values
  write_failed = 4,   // the last set value is in force but not stored
  refused = 5,        // a stored value was refused by this configuration: the configuration's value for it
};

class ParamStore {
 public:
  static constexpr uint8_t kVersion = 1;
  static constexpr std::size_t kSlotBytes = 12 + 4 * kParamCount + 2;

  explicit ParamStore(hal::NvStorage& nv) : nv_(nv) {}
  // Where the two slots start (2 x kSlotBytes); before load().
  void set_offset(std::size_t base_offset) { base_ = base_offset; }

  // The newer valid slot into out (blank otherwise): loaded, blank, corrupt or other_version.
  ParamStoreState load(StoredParams& out);
  // Writes into the older slot. io_error / out_of_range from the storage.
  hal::Status save(const StoredParams& params);

 private:
  enum class Slot { valid, blank, corrupt, other_version };
  Slot read_slot(std::size_t index, StoredParams& out, uint32_t& seq);

  hal::NvStorage& nv_;
  std::size_t base_ = 0;
  NvSlotPair slots_;
};

}  // namespace aa::fw
