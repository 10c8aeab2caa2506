// The four C library functions the images call (-nostdlib: nothing else of a
// C library is linked), written for size: newlib-nano's are tuned for speed
// (794 B for these four; these take about 300 B). memset moves words, four a
// pass, when its end is word-aligned; memcpy words to an aligned
// destination from any source; strlen reads words once aligned; the callers are
// the LCM encoder (a reason's strlen and copy), struct copies the
// compiler did not inline, and start-up clearing of static objects.
// No pattern of these loops may be turned back into a call to itself: the
// loop-distribution pass that does that is off for them.
#include <cstddef>
#include <cstdint>

namespace {
using Word [[gnu::may_alias]] = uint32_t;
struct [[gnu::packed, gnu::may_alias]] UnalignedWord {
  uint32_t w;
};
constexpr uintptr_t kWordMask = sizeof(Word) - 1;
}  // namespace

extern "C" {

[[gnu::optimize("no-tree-loop-distribute-patterns")]] void* memcpy(void* __restrict dst, const void* __restrict src,
                                                                  std::size_t n) {
  auto* d = static_cast<unsigned char*>(dst);
  const auto* s = static_cast<const unsigned char*>(src);
  if (n >= 2 * sizeof(Word)) {
    for (; (reinterpret_cast<uintptr_t>(d) & kWordMask) != 0; --n) *d++ = *s++;
    // dst aligned, src anywhere: the Cortex-M4 loads a word from any address
    // with LDR (not LDM or LDRD, which a packed type keeps the compiler from).
    auto* dw = reinterpret_cast<Word*>(d);
    for (; n >= sizeof(Word); n -= sizeof(Word), s += sizeof(Word)) *dw++ = reinterpret_cast<const UnalignedWord*>(s)->w;
    d = reinterpret_cast<unsigned char*>(dw);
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

// A word at a time once aligned: a word has a zero byte iff
// (w - 0x01010101) & ~w & 0x80808080 is not 0. The aligned words read past
// the NUL stay within its word.
[[gnu::optimize("no-tree-loop-distribute-patterns")]] std::size_t strlen(const char* s) {
  const char* p = s;
  for (; (reinterpret_cast<uintptr_t>(p) & kWordMask) != 0; ++p) {
    if (*p == '\0') return static_cast<std::size_t>(p - s);
  }
  const auto* w = reinterpret_cast<const Word*>(p);
  while (((*w - 0x01010101u) & ~*w & 0x80808080u) == 0) ++w;
  for (p = reinterpret_cast<const char*>(w); *p != '\0'; ++p) {
  }
  return static_cast<std::size_t>(p - s);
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
