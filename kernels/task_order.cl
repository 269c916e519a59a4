/* Task order (thesis 5.4): tiles sorted by face count, largest first, ties by
   tile index, so the schedule is the same every run. Keys are
   ((~count) << 32 | tile), sorted ascending by a bitonic network over a
   power-of-two array; one launch per network step. */
#pragma OPENCL FP_CONTRACT OFF

__kernel void task_keys(__global const uint* counts, const uint n, __global ulong* keys, const uint padded) {
  const uint i = get_global_id(0);
  if (i >= padded) return;
  keys[i] = i < n ? (((ulong)(~counts[i])) << 32) | (ulong)i : ~(ulong)0;
}

__kernel void bitonic_step(__global ulong* keys, const uint j, const uint k) {
  const uint i = get_global_id(0);
  const uint p = i ^ j;
  if (p <= i) return;
  const ulong a = keys[i], b = keys[p];
  const int ascending = (i & k) == 0;
  if ((a > b) == ascending) {
    keys[i] = b;
    keys[p] = a;
  }
}

__kernel void task_extract(__global const ulong* keys, const uint n, __global uint* order) {
  const uint i = get_global_id(0);
  if (i < n) order[i] = (uint)(keys[i] & 0xffffffffu);
}
