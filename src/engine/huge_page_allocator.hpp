#pragma once
// Allocator for the engine's large per-sphere arrays: blocks of 2 MB and more are aligned to 2 MB
// and (on Linux) marked for transparent huge pages, so that the random accesses of an event
// (a sphere's record, its neighbours', its event node) do not each miss the TLB. With 4 kB pages
// the TLB covers a few MB; a 10^6-sphere system has ~200 MB of such arrays. Smaller blocks use
// plain operator new. No effect on results.
#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace granshear {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kHuge = std::size_t{2} << 20;  // 2 MB
  static constexpr std::size_t kMinBytes = kHuge;

  HugePageAllocator() = default;
  template <class U>
  constexpr HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kMinBytes) {
      return static_cast<T*>(
          ::operator new (bytes, std::align_val_t{alignof(T) > 64 ? alignof(T) : 64}));
    }
    const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
    void* p = std::aligned_alloc(kHuge, rounded);
    if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    ::madvise(p, rounded, MADV_HUGEPAGE);  // a hint: failure only costs speed
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kMinBytes) {
      ::operator delete (p, std::align_val_t{alignof(T) > 64 ? alignof(T) : 64});
    } else {
      std::free(p);
    }
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
};

template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace granshear
