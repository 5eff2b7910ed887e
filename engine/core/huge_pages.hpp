#pragma once
// Storage for the solvers' large per-face and per-factor arrays (tens of megabytes at 200k vertices),
// backed by transparent huge pages where the kernel offers them on request (madvise mode): the first
// touch of a fresh 4 KiB page is a page fault, and on virtual machines like the project's measuring ones
// those faults cost as much as the arithmetic that fills the array (docs/solver.md, "Memory and
// locality"). Smaller arrays come from the ordinary allocator. A HugeVector's resize()
// does not zero what it adds: fill it before reading.
#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace plushie {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

// At least `bytes` (rounded up to whole huge pages) on 2 MiB-aligned memory marked for huge pages, or
// nullptr when there is none; std::free releases it.
inline void* allocate_huge(std::size_t bytes) {
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (p) madvise(p, rounded, MADV_HUGEPAGE);  // a hint: without huge pages the memory works as usual
  return p;
}

template <class T>
struct HugePageAllocator {
  using value_type = T;

  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) return std::allocator<T>().allocate(n);
    void* p = allocate_huge(bytes);
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kHugePage) std::allocator<T>().deallocate(p, n);
    else std::free(p);
  }
  // resize() leaves new elements default-initialized (for numbers: not written): every user fills its
  // arrays right after, in parallel loops, so the fresh pages are first touched there instead of in a
  // one-thread memset (a measurable share of a 200k create went to zeroing the rounded factor's copies).
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept { return true; }
};

template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace plushie
