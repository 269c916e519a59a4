#include "host/scan.h"

namespace gridlight {

void exclusive_scan(ClQueue& q, DeviceBuffer<uint32_t>& in, DeviceBuffer<uint32_t>& out, size_t n) {
  const size_t L = 128, per = 2 * L;
  const size_t groups = (n + per - 1) / per;
  DeviceBuffer<uint32_t> sums(q, groups, "scan block sums");
  cl::Kernel k = q.runtime().kernel("scan", "scan_blocks");
  set_args(k, "scan_blocks", in, out, sums, cl_uint(n), cl::Local(per * sizeof(uint32_t)));
  run_1d(q, k, groups * L, L, "scan_blocks");
  if (groups > 1) {
    DeviceBuffer<uint32_t> scanned(q, groups, "scan block offsets");
    exclusive_scan(q, sums, scanned, groups);
    cl::Kernel add = q.runtime().kernel("scan", "scan_add");
    set_args(add, "scan_add", out, scanned, cl_uint(n));
    run_1d(q, add, n, L, "scan_add");
  }
}

uint64_t scan_total(ClQueue& q, const DeviceBuffer<uint32_t>& in, const DeviceBuffer<uint32_t>& out, size_t n,
                    const char* what) {
  if (n == 0) return 0;
  auto last = [&](const DeviceBuffer<uint32_t>& b) {
    uint32_t v = 0;
    q.runtime().count_enqueue("clEnqueueReadBuffer", what);
    cl_check(q.queue().enqueueReadBuffer(b.buffer(), CL_TRUE, (n - 1) * sizeof(uint32_t), sizeof(uint32_t), &v),
             "clEnqueueReadBuffer", what);
    return uint64_t(v);
  };
  return last(out) + last(in);
}

}  // namespace gridlight
