#include "aa/fw/param_store.hpp"

#include <array>

#include "aa/fw/le_bytes.hpp"
#include "aa/fw/nv_position.hpp"

namespace aa::fw {
namespace {

constexpr uint16_t kMagic = 0x5041;  // "AP"
constexpr std::size_t kCrcAt = ParamStore::kSlotBytes - 2;

}  // namespace

ParamStore::Slot ParamStore::read_slot(std::size_t index, StoredParams& out, uint32_t& seq) {
  std::array<uint8_t, kSlotBytes> b{};
  if (nv_.read(base_ + index * kSlotBytes, b.data(), b.size()) != hal::Status::ok) return Slot::corrupt;
  bool erased = true;
  for (const uint8_t byte : b) erased = erased && byte == 0xFF;
  if (erased) return Slot::blank;
  if (get_u16(&b[0]) != kMagic) return Slot::corrupt;
  // A record of another layout: its CRC covers other bytes.
  if (b[2] != kVersion || b[3] != kParamCount) return Slot::other_version;
  if (get_u16(&b[kCrcAt]) != NvPosition::crc16(b.data(), kCrcAt)) return Slot::corrupt;
  seq = get_u32(&b[4]);
  out.set = get_u32(&b[8]);
  for (std::size_t i = 0; i < kParamCount; ++i) out.value[i] = static_cast<int32_t>(get_u32(&b[12 + 4 * i]));
  return Slot::valid;
}

ParamStoreState ParamStore::load(StoredParams& out) {
  StoredParams slot[2]{};
  uint32_t seq[2] = {0, 0};
  const Slot state[2] = {read_slot(0, slot[0], seq[0]), read_slot(1, slot[1], seq[1])};
  const bool valid[2] = {state[0] == Slot::valid, state[1] == Slot::valid};
  out = StoredParams{};
  const int newest = slots_.pick(valid, seq);
  if (newest < 0) {
    if (state[0] == Slot::other_version || state[1] == Slot::other_version) return ParamStoreState::other_version;
    if (state[0] == Slot::blank && state[1] == Slot::blank) return ParamStoreState::blank;
    return ParamStoreState::corrupt;
  }
  out = slot[newest];
  return ParamStoreState::loaded;
}

hal::Status ParamStore::save(const StoredParams& params) {
  std::array<uint8_t, kSlotBytes> b{};
  put_u16(&b[0], kMagic);
  b[2] = kVersion;
  b[3] = static_cast<uint8_t>(kParamCount);
  put_u32(&b[4], slots_.next_seq());
  put_u32(&b[8], params.set);
  for (std::size_t i = 0; i < kParamCount; ++i) put_u32(&b[12 + 4 * i], static_cast<uint32_t>(params.value[i]));
  put_u16(&b[kCrcAt], NvPosition::crc16(b.data(), kCrcAt));
  return slots_.write(nv_, base_, b.data(), b.size());
}

}  // namespace aa::fw
