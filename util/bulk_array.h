// Storage for the solver's bulk arrays: tens of millions of links, candidates and their
// per-pass answers, each element written before it is read.
//
// BulkVector<T> is a std::vector whose growth default-initializes new elements instead of
// value-initializing them: for a trivial T the size constructor and resize() write nothing, so
// the first write to each page is the parallel loop that fills the array, not a serial memset
// on the thread that sized it (with the page faults of first touch, split between the threads).
// A value given (resize(n, x), assign, the (n, x) constructor) is written as by std::vector.
//
// Tried and not kept: such arrays on transparent huge pages (madvise MADV_HUGEPAGE). Through
// malloc (posix_memalign) the advice outlived the arrays, and malloc's small objects in that
// memory then faulted in 2 MiB a touch (the 10^5-face scale hall's peak resident size 3.1 ->
// 4.2-4.4 GB); as mappings of their own every array came back zeroed from the kernel where
// malloc had reused freed memory (7.8 GB zeroed on the 3 x 10^4 hall; 2.6 to 3.7 times the
// system time), for no gain in wall time.
#pragma once

#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace hrad {

template <class T>
struct BulkAllocator : std::allocator<T> {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = BulkAllocator<U>;
  };
  BulkAllocator() noexcept = default;
  template <class U>
  BulkAllocator(const BulkAllocator<U>&) noexcept {}

  // Default-initialization where std::allocator would value-initialize.
  template <class U>
  void construct(U* p) noexcept(noexcept(::new (static_cast<void*>(p)) U)) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

template <class T>
using BulkVector = std::vector<T, BulkAllocator<T>>;

}  // namespace hrad
