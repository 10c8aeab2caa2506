#pragma once
// The bytes aa-bench holds through operator new, counted exactly: glibc's
// mallinfo2 counts chunks parked in its per-thread cache (tcache) as in use,
// so a size freed for the first time steps it up for good, a leak to the
// soak that is none. This binary replaces the global operator new and
// delete to count the blocks it holds (by their usable size).
#include <cstddef>

namespace aa::bench {

std::size_t heap_live_bytes();

}  // namespace aa::bench
