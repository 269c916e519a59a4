/* Grid setup for structured (curvilinear) blocks: one work-item per face slot
   of a block, numbered as kernels/shared/structured.h says (SPEC 6's face
   index). A face's kind comes from how many of the cells beside it are live
   (SPEC 2): a cell is live when all eight of its nodes are live. */
#include "shared/structured.h"

#pragma OPENCL FP_CONTRACT OFF

/* live[n - live_first]: the flag of block-local node n. */
GL_SHARED int cell_live(__global const uchar* live, const long live_first, int ni, int nj, int nk, int ci, int cj,
                        int ck) {
  if (ci < 0 || cj < 0 || ck < 0 || ci >= ni - 1 || cj >= nj - 1 || ck >= nk - 1) return 0;
  const long n0 = (long)ci + (long)ni * ((long)cj + (long)nj * ck) - live_first;
  const int di = 1, dj = ni, dk = ni * nj;
  return live[n0] & live[n0 + di] & live[n0 + dj] & live[n0 + di + dj] & live[n0 + dk] &
         live[n0 + di + dk] & live[n0 + dj + dk] & live[n0 + di + dj + dk];
}

/* One work-item per face slot of the block or slab b (its i-, j- and k-face
   runs, structured.h). live: one flag per node of the block from block-local
   node live_first on (a slab's: the planes k0 - 1 .. k1 + 1 that exist). */
__kernel void structured_faces(const GlBlock b, __global const uchar* live, const ulong live_first,
                               __global GlFace* faces) {
  const int ni = b.ni, nj = b.nj, nk = b.nk;
  const long f = get_global_id(0);
  const long ni_slots = gl_slab_family_slots(GL_FAMILY_I, ni, nj, nk, b.k0, b.k1);
  const long nj_slots = gl_slab_family_slots(GL_FAMILY_J, ni, nj, nk, b.k0, b.k1);
  if (f >= gl_slab_slots(ni, nj, nk, b.k0, b.k1)) return;

  const int family = f < ni_slots ? GL_FAMILY_I : f < ni_slots + nj_slots ? GL_FAMILY_J : GL_FAMILY_K;
  const long run_first = family == GL_FAMILY_I ? 0 : family == GL_FAMILY_J ? ni_slots : ni_slots + nj_slots;
  const long local_index = gl_slab_family_first(family, ni, nj, nk, b.k0) - gl_family_first(family, ni, nj, nk) +
                           (f - run_first);
  const long ei = gl_family_extent(family, 0, ni, nj, nk), ej = gl_family_extent(family, 1, ni, nj, nk);
  const int i = (int)(local_index % ei);
  const int j = (int)((local_index / ei) % ej);
  const int k = (int)(local_index / (ei * ej));

  /* The two in-plane axes, in (i, j, k) order, and the cells on each side. */
  int du0, du1; /* node index steps along the two in-plane axes */
  int lo_live, hi_live;
  const int si = 1, sj = ni, sk = ni * nj;
  if (family == GL_FAMILY_I) {
    du0 = sj; du1 = sk;
    lo_live = cell_live(live, (long)live_first, ni, nj, nk, i - 1, j, k);
  } else if (family == GL_FAMILY_J) {
    du0 = si; du1 = sk;
    lo_live = cell_live(live, (long)live_first, ni, nj, nk, i, j - 1, k);
  } else {
    du0 = si; du1 = sj;
    lo_live = cell_live(live, (long)live_first, ni, nj, nk, i, j, k - 1);
  }
  hi_live = cell_live(live, (long)live_first, ni, nj, nk, i, j, k);
  const gl_u32 n0 = b.node_offset + (gl_u32)(i + ni * (j + nj * k));
  GlFace out;
  /* Cyclic order around the quad; its lowest node (n0) comes first. */
  out.v[0] = n0;
  out.v[1] = n0 + (gl_u32)du0;
  out.v[2] = n0 + (gl_u32)(du0 + du1);
  out.v[3] = n0 + (gl_u32)du1;
  out.block = b.block;
  const int nlive = lo_live + hi_live;
  out.kind = nlive == 2 ? GL_FACE_INTERNAL : nlive == 1 ? GL_FACE_EXTERNAL : GL_FACE_NONE;
  faces[b.face_offset + f] = out;
}

/* Face kinds counted on the device (a batch's statistics, host/batches.cpp):
   counts[GL_KIND] += faces of that kind among faces[0, n). Each work-item
   sums a strided share privately, then adds once per kind. */
__kernel void count_face_kinds(__global const GlFace* faces, const ulong n, __global uint* counts) {
  uint c[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (ulong f = get_global_id(0); f < n; f += get_global_size(0)) c[GL_KIND(faces[f].kind) & 7]++;
  for (int k = 0; k < 8; ++k)
    if (c[k]) atomic_add(&counts[k], c[k]);
}
