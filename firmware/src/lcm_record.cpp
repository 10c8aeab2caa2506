#include "aa/fw/lcm_record.hpp"

#include <cstring>

namespace aa::fw {
namespace {

// v big-endian at out: LCM's byte order.
void put32(uint8_t* out, uint32_t v) {
  out[0] = static_cast<uint8_t>(v >> 24);
  out[1] = static_cast<uint8_t>(v >> 16);
  out[2] = static_cast<uint8_t>(v >> 8);
  out[3] = static_cast<uint8_t>(v);
}

// count integers of size bytes from p, big-endian, at out (32-bit words
// only: an int64 as its two halves, as lcm-gen's encoder does on a 32-bit core).
void put_integers(uint8_t* out, const uint8_t* p, std::size_t size, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i, p += size, out += size) {
    switch (size) {
      case 1: *out = *p; break;
      case 2: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        out[0] = static_cast<uint8_t>(v >> 8);
        out[1] = static_cast<uint8_t>(v);
        break;
      }
      case 4: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        put32(out, v);
        break;
      }
      default: {
        uint64_t v;
        std::memcpy(&v, p, 8);
        put32(out, static_cast<uint32_t>(v >> 32));
        put32(out + 4, static_cast<uint32_t>(v));
        break;
      }
    }
  }
}

}  // namespace

int lcm_encode(uint8_t* buf, int maxlen, int64_t fingerprint, const void* message, const LcmField* fields,
               std::size_t field_count) {
  const auto room = static_cast<std::size_t>(maxlen < 0 ? 0 : maxlen);
  std::size_t pos = 8;
  if (room < pos) return -1;
  put_integers(buf, reinterpret_cast<const uint8_t*>(&fingerprint), 8, 1);
  const auto* base = static_cast<const uint8_t*>(message);
  for (std::size_t f = 0; f < field_count; ++f) {
    const LcmField& field = fields[f];
    const uint8_t* p = base + field.offset;
    if (field.size == 0) {  // a string: int32 length with the NUL, then the bytes with it
      const char* text;
      std::memcpy(&text, p, sizeof text);
      const std::size_t length = std::strlen(text) + 1;
      if (room - pos < 4 + length) return -1;
      put32(buf + pos, static_cast<uint32_t>(length));
      std::memcpy(buf + pos + 4, text, length);
      pos += 4 + length;
      continue;
    }
    const std::size_t bytes = std::size_t{field.size} * field.count;
    if (room - pos < bytes) return -1;
    put_integers(buf + pos, p, field.size, field.count);
    pos += bytes;
  }
  return static_cast<int>(pos);
}

}  // namespace aa::fw
