#include "aa/fw/nv_position.hpp"

#include <array>

#include "aa/fw/le_bytes.hpp"

namespace aa::fw {
namespace {

constexpr uint16_t kMagic = 0x4141;  // "AA"

}  // namespace

uint16_t NvPosition::crc16(const uint8_t* data, std::size_t len) {
  uint16_t crc = 0xFFFF;
  for (std::size_t i = 0; i < len; ++i) {
    uint32_t c = crc ^ (uint32_t{data[i]} << 8);
    for (int bit = 0; bit < 8; ++bit) c = (c & 0x8000u) ? (c << 1) ^ 0x1021u : c << 1;
    crc = static_cast<uint16_t>(c & 0xFFFFu);
  }
  return crc;
}

bool NvPosition::read_slot(std::size_t index, StoredPosition& out) {
  std::array<uint8_t, kSlotBytes> b{};
  if (nv_.read(base_ + index * kSlotBytes, b.data(), b.size()) != hal::Status::ok) return false;
  if (get_u16(&b[0]) != kMagic || get_u16(&b[14]) != crc16(b.data(), 14)) return false;
  out.seq = get_u32(&b[2]);
  out.q_mdeg[0] = static_cast<int32_t>(get_u32(&b[6]));
  out.q_mdeg[1] = static_cast<int32_t>(get_u32(&b[10]));
  return true;
}

bool NvPosition::load(StoredPosition& out) {
  StoredPosition slot[2]{};
  const bool valid[2] = {read_slot(0, slot[0]), read_slot(1, slot[1])};
  if (!valid[0] && !valid[1]) return false;
  // Newer by wrap-safe sequence comparison.
  const bool first_newer = valid[0] && (!valid[1] || static_cast<int32_t>(slot[0].seq - slot[1].seq) > 0);
  const std::size_t newest = first_newer ? 0 : 1;
  out = slot[newest];
  last_seq_ = out.seq;
  next_slot_ = 1 - newest;
  return true;
}

hal::Status NvPosition::save(const int32_t (&q_mdeg)[2]) {
  std::array<uint8_t, kSlotBytes> b{};
  put_u16(&b[0], kMagic);
  put_u32(&b[2], last_seq_ + 1);
  put_u32(&b[6], static_cast<uint32_t>(q_mdeg[0]));
  put_u32(&b[10], static_cast<uint32_t>(q_mdeg[1]));
  put_u16(&b[14], crc16(b.data(), 14));
  const hal::Status status = nv_.write(base_ + next_slot_ * kSlotBytes, b.data(), b.size());
  if (status == hal::Status::ok) {
    ++last_seq_;
    next_slot_ = 1 - next_slot_;
  }
  return status;
}

}  // namespace aa::fw
