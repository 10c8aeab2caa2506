// The four C library functions the images call (-nostdlib: nothing else of a
// C library is linked), written for size: newlib-nano's are tuned for speed
// (794 B for these four; these take 264 B). memcpy and memset move
// words, four a pass, when both ends are word-aligned, bytes otherwise; the callers are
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
    auto* dw = reinterpret_cast<Word*>(d);
    const auto* sw = reinterpret_cast<const Word*>(s);
    for (; n >= 4 * sizeof(Word); n -= 4 * sizeof(Word), dw += 4, sw += 4) {  // four words a pass
      dw[0] = sw[0];
      dw[1] = sw[1];
      dw[2] = sw[2];
      dw[3] = sw[3];
    }
    for (; n >= sizeof(Word); n -= sizeof(Word)) *dw++ = *sw++;
    d = reinterpret_cast<unsigned char*>(dw);
    s = reinterpret_cast<const unsigned char*>(sw);
  }
  for (; n != 0; --n) *d++ = *s++;
  return dst;
}

[[gnu::optimize("no-tree-loop-distribute-patterns")]] void* memset(void* dst, int value, std::size_t n) {
  auto* d = static_cast<unsigned char*>(dst);
  const auto byte = static_cast<unsigned char>(value);
  if ((reinterpret_cast<uintptr_t>(d) & kWordMask) == 0) {
    const Word word = byte * 0x01010101u;
    auto* dw = reinterpret_cast<Word*>(d);
    for (; n >= 4 * sizeof(Word); n -= 4 * sizeof(Word), dw += 4) {  // four words a pass
      dw[0] = word;
      dw[1] = word;
      dw[2] = word;
      dw[3] = word;
    }
    for (; n >= sizeof(Word); n -= sizeof(Word)) *dw++ = word;
    d = reinterpret_cast<unsigned char*>(dw);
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
  memset(dst + i, 0, n - i);
  return dst;
}

}  // extern "C"
