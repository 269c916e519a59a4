#pragma once
// Large arrays on transparent huge pages (Linux): the first write to fresh
// memory costs a page fault and a page clear per 4 KiB page, which on the
// VMs this project is measured on runs at ~1.5 GB/s per thread; on 2 MiB
// pages it runs at ~4 GB/s (bench/README.md, "Scale, fourth round"). An
// advice only: where the kernel has THP off, or on other systems, nothing
// changes. Used for the reader's arrays, which are filled densely (node
// coordinates, solution variables). Not for the device buffers of a CPU
// device: advised the same way (through a map), they made a 192^3 first
// frame's set-up ~10 % faster but the 10^8-cell grid's warm frames in
// batches 3-6 s slower (bench/README.md, "Scale, fourth round").
#include <cstddef>
#include <vector>

namespace gridlight {

// Below this, an array is left on small pages.
constexpr size_t kHugePageMinBytes = size_t(4) << 20;
// Below this, an array is faulted in by the thread that first writes it.
constexpr size_t kParallelPopulateMinBytes = size_t(1) << 20;

// Advises the 2 MiB-aligned part of [p, p + bytes) onto huge pages when
// bytes >= kHugePageMinBytes; does nothing otherwise. Call it before the
// memory is first written.
void advise_huge_pages(const void* p, size_t bytes);

// Faults [p, p + bytes) in, writable, on every core at once (Linux 5.14's
// MADV_POPULATE_WRITE, one range per thread): the kernel clears fresh pages
// as it maps them, and that clearing is otherwise done by whichever single
// thread writes first. Does nothing below kParallelPopulateMinBytes or where the
// kernel lacks the advice.
void populate_in_parallel(const void* p, size_t bytes);

// v resized to n, its new storage advised onto huge pages and faulted in on
// every core before the resize's first write (v's capacity is allocated here
// when it is short).
template <class T>
void resize_on_huge_pages(std::vector<T>& v, size_t n) {
  if (n > v.capacity()) {
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
    populate_in_parallel(v.data(), n * sizeof(T));
  }
  v.resize(n);
}

}  // namespace gridlight
