// The four C library functions the images call (-nostdlib: nothing else of a
// C library is linked), written for size: newlib-nano's are tuned for speed
// (794 B for these four; these take about 150 B). memcpy and memset move
// words when both ends are word-aligned, bytes otherwise; the callers are
// the LCM encoders, the telemetry's strncpy of a reason, struct copies the
// compiler did not inline, and start-up clearing of static objects.
// No pattern of these loops may be turned back into a call to itself: the
// loop-distribution pass that does that is off for them.
#include <cstddef>
#include <cstdint>

namespace {
using Word [[gnu::may_alias]] = uint32_t;
constexpr uintptr_t kWordMask = sizeof(Word) - 1;
}  // namespace

extern "C" {

[[gnu::optimize("no-tree-loop-distribute-patterns")]] void* memcpy(void* __restrict dst, const void* __restrict src,
                                                                  std::size_t n) {
  auto* d = static_cast<unsigned char*>(dst);
  const auto* s = static_cast<const unsigned char*>(src);
  if (((reinterpret_cast<uintptr_t>(d) | reinterpret_cast<uintptr_t>(s)) & kWordMask) == 0) {
    for (; n >= sizeof(Word); n -= sizeof(Word), d += sizeof(Word), s += sizeof(Word)) {
      *reinterpret_cast<Word*>(d) = *reinterpret_cast<const Word*>(s);
    }
  }
  for (; n != 0; --n) *d++ = *s++;
  return dst;
}

[[gnu::optimize("no-tree-loop-distribute-patterns")]] void* memset(void* dst, int value, std::size_t n) {
  auto* d = static_cast<unsigned char*>(dst);
  const auto byte = static_cast<unsigned char>(value);
  if ((reinterpret_cast<uintptr_t>(d) & kWordMask) == 0) {
    const Word word = byte * 0x01010101u;
    for (; n >= sizeof(Word); n -= sizeof(Word), d += sizeof(Word)) *reinterpret_cast<Word*>(d) = word;
  }
  for (; n != 0; --n) *d++ = byte;
  return dst;
}

[[gnu::optimize("no-tree-loop-distribute-patterns")]] std::size_t strlen(const char* s) {
  std::size_t n = 0;
  while (s[n] != '\0') ++n;
  return n;
}

// Copies up to n characters of src and pads the rest of dst's n with NULs
// (dst is not terminated when src has n or more), as ISO C's strncpy.
[[gnu::optimize("no-tree-loop-distribute-patterns")]] char* strncpy(char* __restrict dst, const char* __restrict src,
                                                                   std::size_t n) {
  std::size_t i = 0;
  for (; i < n && src[i] != '\0'; ++i) dst[i] = src[i];
  for (; i < n; ++i) dst[i] = '\0';
  return dst;
}

}  // extern "C"
