#pragma once
// Host wrappers of the view-sort building blocks (kernels/scan.cl and
// kernels/task_order.cl), separate so each has its own host-reference test.
#include <cstdint>

#include "host/cl_runtime.h"

namespace gridlight {

// out[i] = in[0] + ... + in[i-1]; recursive over work-group block sums.
void exclusive_scan(ClRuntime& rt, DeviceBuffer<uint32_t>& in, DeviceBuffer<uint32_t>& out, size_t n);

// order = tile indices 0..n-1 sorted by counts descending, ties by index.
void order_tasks(ClRuntime& rt, DeviceBuffer<uint32_t>& counts, size_t n, DeviceBuffer<uint32_t>& order);

}  // namespace gridlight
