#pragma once
#include <new>

namespace aa::port::cm4 {

// Static storage for an object that lives as long as the image runs and is
// never destroyed. Constructed in main() with placement new: a plain global
// of a type with a non-trivial destructor (every board class has a virtual
// one) would have that destructor registered with __cxa_atexit, which pulls
// in newlib's exit machinery (and its malloc). The storage is .bss, so the
// map shows each object with its real size.
template <typename T>
class Forever {
 public:
  template <typename... Args>
  T& emplace(Args&... args) {
    return *::new (static_cast<void*>(storage_)) T(args...);
  }

 private:
  alignas(T) unsigned char storage_[sizeof(T)];
};

}  // namespace aa::port::cm4
