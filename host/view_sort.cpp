#include "host/view_sort.h"

namespace gridlight {

void exclusive_scan(ClRuntime& rt, DeviceBuffer<uint32_t>& in, DeviceBuffer<uint32_t>& out, size_t n) {
  const size_t L = 128, per = 2 * L;
  const size_t groups = (n + per - 1) / per;
  DeviceBuffer<uint32_t> sums(rt, groups, "scan block sums");
  cl::Kernel k = rt.kernel("scan", "scan_blocks");
  set_args(k, "scan_blocks", in, out, sums, cl_uint(n), cl::Local(per * sizeof(uint32_t)));
  run_1d(rt, k, groups * L, L, "scan_blocks");
  if (groups > 1) {
    DeviceBuffer<uint32_t> scanned(rt, groups, "scan block offsets");
    exclusive_scan(rt, sums, scanned, groups);
    cl::Kernel add = rt.kernel("scan", "scan_add");
    set_args(add, "scan_add", out, scanned, cl_uint(n));
    run_1d(rt, add, n, L, "scan_add");
  }
}

void order_tasks(ClRuntime& rt, DeviceBuffer<uint32_t>& counts, size_t n, DeviceBuffer<uint32_t>& order) {
  size_t padded = 1;
  while (padded < n) padded <<= 1;
  DeviceBuffer<cl_ulong> keys(rt, padded, "task keys");
  cl::Kernel kk = rt.kernel("task_order", "task_keys");
  set_args(kk, "task_keys", counts, cl_uint(n), keys, cl_uint(padded));
  run_1d(rt, kk, padded, 0, "task_keys");
  cl::Kernel bs = rt.kernel("task_order", "bitonic_step");
  set_arg(bs, 0, keys, "bitonic_step");
  for (size_t k = 2; k <= padded; k <<= 1)
    for (size_t j = k >> 1; j > 0; j >>= 1) {
      set_arg(bs, 1, cl_uint(j), "bitonic_step");
      set_arg(bs, 2, cl_uint(k), "bitonic_step");
      run_1d(rt, bs, padded, 0, "bitonic_step");
    }
  cl::Kernel ex = rt.kernel("task_order", "task_extract");
  set_args(ex, "task_extract", keys, cl_uint(n), order);
  run_1d(rt, ex, n, 0, "task_extract");
}

}  // namespace gridlight
