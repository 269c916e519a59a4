/* Exclusive prefix sum of uint, work-efficient (Blelloch) per work-group over
   2 * local_size elements; block totals go to `sums`, which the host scans
   recursively and adds back with scan_add. */
#pragma OPENCL FP_CONTRACT OFF

__kernel void scan_blocks(__global const uint* in, __global uint* out, __global uint* sums, const uint n,
                          __local uint* tmp) {
  const uint lid = get_local_id(0), L = get_local_size(0), grp = get_group_id(0);
  const uint base = grp * 2 * L;
  const uint a = base + lid, b = base + lid + L;
  tmp[lid] = a < n ? in[a] : 0;
  tmp[lid + L] = b < n ? in[b] : 0;
  uint offset = 1;
  for (uint d = L; d > 0; d >>= 1) {
    barrier(CLK_LOCAL_MEM_FENCE);
    if (lid < d) {
      const uint ai = offset * (2 * lid + 1) - 1, bi = offset * (2 * lid + 2) - 1;
      tmp[bi] += tmp[ai];
    }
    offset <<= 1;
  }
  if (lid == 0) {
    sums[grp] = tmp[2 * L - 1];
    tmp[2 * L - 1] = 0;
  }
  for (uint d = 1; d < 2 * L; d <<= 1) {
    offset >>= 1;
    barrier(CLK_LOCAL_MEM_FENCE);
    if (lid < d) {
      const uint ai = offset * (2 * lid + 1) - 1, bi = offset * (2 * lid + 2) - 1;
      const uint t = tmp[ai];
      tmp[ai] = tmp[bi];
      tmp[bi] += t;
    }
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  if (a < n) out[a] = tmp[lid];
  if (b < n) out[b] = tmp[lid + L];
}

__kernel void scan_add(__global uint* out, __global const uint* sums, const uint n) {
  const uint i = get_global_id(0);
  if (i < n) out[i] += sums[i / (2 * get_local_size(0))];
}
