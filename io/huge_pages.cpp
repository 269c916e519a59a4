#include "io/huge_pages.h"

#include <algorithm>
#include <cstdint>

#include "io/parallel.h"
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace gridlight {

void advise_huge_pages(const void* p, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (!p || bytes < kHugePageMinBytes) return;
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t a = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t b = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (b > a) ::madvise(reinterpret_cast<void*>(a), size_t(b - a), MADV_HUGEPAGE);  // advice: a failure changes nothing
#else
  (void)p;
  (void)bytes;
#endif
}

void populate_in_parallel(const void* p, size_t bytes) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  if (!p || bytes < kParallelPopulateMinBytes) return;
  constexpr uintptr_t kPage = uintptr_t(4) << 10, kHuge = uintptr_t(2) << 20;
  const uintptr_t a = reinterpret_cast<uintptr_t>(p) & ~(kPage - 1);
  const uintptr_t b = reinterpret_cast<uintptr_t>(p) + bytes;
  const unsigned threads = io_threads();
  // Ranges split on huge-page bounds, so no huge page is faulted by two threads.
  const uintptr_t base = a & ~(kHuge - 1);
  const uintptr_t step = ((b - base) / threads + kHuge - 1) & ~(kHuge - 1);
  auto populate = [&](unsigned t) {
    const uintptr_t lo = t == 0 ? a : std::min(b, base + t * step);
    const uintptr_t hi = std::min(b, base + (t + 1) * step);
    if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), size_t(hi - lo), MADV_POPULATE_WRITE);  // a failure: faulted later
  };
  run_on_threads(threads, populate);
#else
  (void)p;
  (void)bytes;
#endif
}

}  // namespace gridlight
