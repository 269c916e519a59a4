#pragma once
// Exclusive prefix sum on the device (kernels/scan.cl): the view sort's
// bucket allocation and the two-phase list offsets.
#include <cstdint>

#include "host/cl_runtime.h"

namespace gridlight {

// out[i] = in[0] + ... + in[i-1] (mod 2^32); recursive over work-group block sums.
void exclusive_scan(ClQueue& q, DeviceBuffer<uint32_t>& in, DeviceBuffer<uint32_t>& out, size_t n);

// After exclusive_scan(in, out, n): the sum of in[0..n), as out[n-1] + in[n-1]
// read back (two small blocking reads; 0 when n is 0). Only the last partial
// sum is mod 2^32: a total past 2^32 reads low.
uint64_t scan_total(ClQueue& q, const DeviceBuffer<uint32_t>& in, const DeviceBuffer<uint32_t>& out, size_t n,
                    const char* what);

}  // namespace gridlight
