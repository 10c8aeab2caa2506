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
  const uint32_t seq[2] = {slot[0].seq, slot[1].seq};
  const int newest = slots_.pick(valid, seq);
  if (newest < 0) return false;
  out = slot[newest];
  return true;
}

hal::Status NvPosition::save(const int32_t (&q_mdeg)[2]) {
  std::array<uint8_t, kSlotBytes> b{};
  put_u16(&b[0], kMagic);
  put_u32(&b[2], slots_.next_seq());
  put_u32(&b[6], static_cast<uint32_t>(q_mdeg[0]));
  put_u32(&b[10], static_cast<uint32_t>(q_mdeg[1]));
  put_u16(&b[14], crc16(b.data(), 14));
  return slots_.write(nv_, base_, b.data(), b.size());
}

}  // namespace aa::fw
