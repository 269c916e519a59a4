/* Grid setup for structured (curvilinear) blocks: one work-item per face slot
   of a block, numbered as kernels/shared/structured.h says (SPEC 6's face
   index). A face's kind comes from how many of the cells beside it are live
   (SPEC 2): a cell is live when all eight of its nodes are live. */
#include "shared/structured.h"

#pragma OPENCL FP_CONTRACT OFF

/* live[n - live_first]: the flag of block-local node n; every node is live
   when live_first is GL_ALL_LIVE (a block without iblank: no flags). */
#define GL_ALL_LIVE (-1L)
GL_SHARED int cell_live(__global const uchar* live, const long live_first, int ni, int nj, int nk, int ci, int cj,
                        int ck) {
  if (ci < 0 || cj < 0 || ck < 0 || ci >= ni - 1 || cj >= nj - 1 || ck >= nk - 1) return 0;
  if (live_first == GL_ALL_LIVE) return 1;
  const long n0 = (long)ci + (long)ni * ((long)cj + (long)nj * ck) - live_first;
  const int di = 1, dj = ni, dk = ni * nj;
  return live[n0] & live[n0 + di] & live[n0 + dj] & live[n0 + di + dj] & live[n0 + dk] &
         live[n0 + di + dk] & live[n0 + dj + dk] & live[n0 + di + dj + dk];
}

/* One work-item per run of up to GL_FACE_RUN face slots along i of the block
   or slab b (its i-, j- and k-face runs, structured.h): launched with
   gl_slab_runs(b) work-items. live: one flag per node of the
   block from block-local node live_first on (a slab's: the planes
   k0 - 1 .. k1 + 1 that exist), or none with live_first GL_ALL_LIVE (as a
   ulong: 2^64 - 1). */
__kernel void structured_faces(const GlBlock b, __global const uchar* live, const ulong live_first,
                               __global GlFace* faces) {
  const int ni = b.ni, nj = b.nj, nk = b.nk;
  long r = get_global_id(0);
  int family = GL_FAMILY_I;
  long run_first = 0; /* the family's first slot in the slab */
  for (; family < GL_FAMILY_K; ++family) {
    const long runs = gl_family_runs(family, b);
    if (r < runs) break;
    r -= runs;
    run_first += gl_slab_family_slots(family, ni, nj, nk, b.k0, b.k1);
  }
  if (family == GL_FAMILY_K && r >= gl_family_runs(GL_FAMILY_K, b)) return;
  const int ei = (int)gl_family_extent(family, 0, ni, nj, nk), ej = (int)gl_family_extent(family, 1, ni, nj, nk);
  const int per_row = (ei + GL_FACE_RUN - 1) / GL_FACE_RUN;
  const long row = r / per_row; /* row of the slab's family: (j, k - k0) */
  const int i0 = (int)(r - row * per_row) * GL_FACE_RUN;
  const int j = (int)(row % ej);
  const int k = b.k0 + (int)(row / ej);
  const int i1 = min(i0 + GL_FACE_RUN, ei);
  const long slot0 = (long)b.face_offset + run_first + row * ei;

  /* The two in-plane axes, in (i, j, k) order (node index steps), and the
     cells on each side: the low cell steps back along the family's axis. */
  const int si = 1, sj = ni, sk = ni * nj;
  const int du0 = family == GL_FAMILY_I ? sj : si;
  const int du1 = family == GL_FAMILY_K ? sj : sk;
  const int li = family == GL_FAMILY_I, lj = family == GL_FAMILY_J, lk = family == GL_FAMILY_K;
  const long live0 = (long)live_first;
  /* i-faces: face i's low cell is face i - 1's high cell */
  int prev_hi = li ? cell_live(live, live0, ni, nj, nk, i0 - 1, j, k) : 0;
  for (int i = i0; i < i1; ++i) {
    const int hi_live = cell_live(live, live0, ni, nj, nk, i, j, k);
    const int lo_live = li ? prev_hi : cell_live(live, live0, ni, nj, nk, i, j - lj, k - lk);
    prev_hi = hi_live;
    const gl_u32 n0 = b.node_offset + (gl_u32)(i + ni * (j + nj * k));
    GlFace out;
    /* Cyclic order around the quad; its lowest node (n0) comes first. */
    out.v[0] = n0;
    out.v[1] = n0 + (gl_u32)du0;
    out.v[2] = n0 + (gl_u32)(du0 + du1);
    out.v[3] = n0 + (gl_u32)du1;
    const int nlive = lo_live + hi_live;
    out.meta = GL_META(b.block, nlive == 2 ? GL_FACE_INTERNAL : nlive == 1 ? GL_FACE_EXTERNAL : GL_FACE_NONE);
    faces[slot0 + i] = out;
  }
}

/* Face kinds counted on the device (a batch's statistics, host/batches.cpp):
   counts[kind] += faces of that kind among faces[0, n). Each work-item
   sums a strided share privately, then adds once per kind. */
__kernel void count_face_kinds(__global const GlFace* faces, const ulong n, __global uint* counts) {
  uint c[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (ulong f = get_global_id(0); f < n; f += get_global_size(0)) c[GL_META_KIND(faces[f].meta) & 7]++;
  for (int k = 0; k < 8; ++k)
    if (c[k]) atomic_add(&counts[k], c[k]);
}
