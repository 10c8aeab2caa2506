#include "aa/fw/lcm_record.hpp"

#include <cstring>

namespace aa::fw {
namespace {

// value's low size bytes, big-endian, at out.
void put_big_endian(uint8_t* out, uint64_t value, std::size_t size) {
  for (std::size_t i = size; i-- > 0; value >>= 8) out[i] = static_cast<uint8_t>(value & 0xFFu);
}

// The element at p, size bytes, as an unsigned value (its two's complement bits).
uint64_t element_bits(const uint8_t* p, std::size_t size) {
  switch (size) {
    case 1: return static_cast<uint8_t>(*reinterpret_cast<const int8_t*>(p));
    case 2: return static_cast<uint16_t>(*reinterpret_cast<const int16_t*>(p));
    case 4: return static_cast<uint32_t>(*reinterpret_cast<const int32_t*>(p));
    default: return static_cast<uint64_t>(*reinterpret_cast<const int64_t*>(p));
  }
}

}  // namespace

int lcm_encode(uint8_t* buf, int maxlen, int64_t fingerprint, const void* message, const LcmField* fields,
               std::size_t field_count) {
  const auto room = static_cast<std::size_t>(maxlen < 0 ? 0 : maxlen);
  std::size_t pos = 8;
  if (room < pos) return -1;
  put_big_endian(buf, static_cast<uint64_t>(fingerprint), 8);
  const auto* base = static_cast<const uint8_t*>(message);
  for (std::size_t f = 0; f < field_count; ++f) {
    const LcmField& field = fields[f];
    const uint8_t* p = base + field.offset;
    if (field.size == 0) {  // a string: int32 length with the NUL, then the bytes with it
      const char* text = *reinterpret_cast<const char* const*>(p);
      const std::size_t length = std::strlen(text) + 1;
      if (room - pos < 4 + length) return -1;
      put_big_endian(buf + pos, length, 4);
      std::memcpy(buf + pos + 4, text, length);
      pos += 4 + length;
      continue;
    }
    if (room - pos < std::size_t{field.size} * field.count) return -1;
    for (std::size_t i = 0; i < field.count; ++i, p += field.size, pos += field.size) {
      put_big_endian(buf + pos, element_bits(p, field.size), field.size);
    }
  }
  return static_cast<int>(pos);
}

}  // namespace aa::fw
