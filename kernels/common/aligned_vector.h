// std::vector whose storage starts on a 64-byte boundary (a cache line, an AVX-512 vector):
// rows of a multiple of 16 floats (or 8 doubles) laid out from it all start on one, so vector
// loads of them never split across cache lines (a split load costs about twice an aligned one
// on this project's x86 machines).
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace irtrack {

template <class T>
struct CacheAlignedAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlignment{64};
  CacheAlignedAllocator() = default;
  template <class U>
  CacheAlignedAllocator(const CacheAlignedAllocator<U>&) {}  // NOLINT: rebinding, as std::allocator
  T* allocate(size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlignment)); }
  void deallocate(T* p, size_t) { ::operator delete(p, kAlignment); }
  template <class U>
  bool operator==(const CacheAlignedAllocator<U>&) const { return true; }
  template <class U>
  bool operator!=(const CacheAlignedAllocator<U>&) const { return false; }
};

template <class T>
using AlignedVector = std::vector<T, CacheAlignedAllocator<T>>;

}  // namespace irtrack
