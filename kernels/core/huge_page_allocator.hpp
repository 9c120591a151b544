// An allocator for large, short-lived, densely written arrays (a per-call tree, sort keys):
// blocks of 1 MiB or more are rounded up to whole 2 MiB, aligned to 2 MiB and advised as
// transparent huge pages, so they are backed by one page fault per 2 MiB instead of 512. Why: on the project's machine (a
// virtual machine) a 4 KiB first-touch fault costs several microseconds, and a fresh 24 MB box
// array took 60-90 ms of faults against 10 ms of work (FaceBoxTree on 1M faces). Smaller blocks
// and kernels that touch sparse pages (IndexScratch) keep ordinary pages.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>

namespace lode::kernels {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kHuge = std::size_t{1} << 21;
  static constexpr std::size_t kDirect = std::size_t{4} << 20;
  // From 1 MiB: a per-vertex array of a 1M-face mesh (500k vertices, 2.0 MB) fell just short of
  // 2 MiB and took ~490 faults of ~12 us each on the project's VM (3 ms per MB), where one huge
  // page costs 0.1-2.4 ms; rounding up wastes at most half the block.
  static constexpr std::size_t kLarge = std::size_t{1} << 20;

  HugePageAllocator() noexcept = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}  // NOLINT: rebinding, as std::allocator

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kLarge) return static_cast<T*>(::operator new(bytes, std::align_val_t{alignof(T)}));
    const std::size_t rounded = (bytes + kHuge - 1) & ~(kHuge - 1);
    if (bytes < kDirect) {
      void* p = std::aligned_alloc(kHuge, rounded);
      if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
      ::madvise(p, rounded, MADV_HUGEPAGE);  // a hint: without THP the pages are ordinary
#endif
      return static_cast<T*>(p);
    }
    // Blocks of kDirect or more are mapped directly, not through malloc: glibc raises its mmap
    // threshold to the size of any mapped block it frees, after which blocks up to that size
    // come from its heap and stay with the process when freed (a 1M-face update then kept ~10
    // MB of freed sort keys). Smaller ones stay with malloc, whose raised threshold then lets
    // the next arrays of a run reuse pages already touched (mapping every 2 MiB block afresh
    // made the Table-1 snap 20 ms slower). A 2 MiB-aligned block is cut from a mapping 2 MiB
    // longer, the ends given back.
    void* raw = ::mmap(nullptr, rounded + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const auto start = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t aligned = (start + kHuge - 1) & ~static_cast<std::uintptr_t>(kHuge - 1);
    if (aligned > start) ::munmap(raw, aligned - start);
    const std::uintptr_t end = start + rounded + kHuge;
    if (end > aligned + rounded) ::munmap(reinterpret_cast<void*>(aligned + rounded), end - (aligned + rounded));
    void* p = reinterpret_cast<void*>(aligned);
#ifdef MADV_HUGEPAGE
    ::madvise(p, rounded, MADV_HUGEPAGE);  // a hint: without THP the pages are ordinary
#endif
    return static_cast<T*>(p);
  }

  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kLarge) ::operator delete(p, std::align_val_t{alignof(T)});
    else if (bytes < kDirect) std::free(p);
    else ::munmap(p, (bytes + kHuge - 1) & ~(kHuge - 1));
  }

  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
};

/// A HugePageAllocator whose vectors leave new elements of trivial types unwritten (vector(n) and
/// resize(n) do not zero them; an explicit value, as in vector(n, 0), is still written): for
/// arrays written whole by a parallel loop right after. Their pages are then first touched by
/// the threads that fill them instead of by one thread's zeroing (which on the project's VM
/// costs as much as the work that follows: a 50 MB array is ~12,000 faults when THP is short).
template <class T>
struct HugePageNoInitAllocator : HugePageAllocator<T> {
  HugePageNoInitAllocator() noexcept = default;
  template <class U>
  HugePageNoInitAllocator(const HugePageNoInitAllocator<U>&) noexcept {}  // NOLINT: rebinding

  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;  // default-initialized: nothing written for a trivial U
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

}  // namespace lode::kernels
