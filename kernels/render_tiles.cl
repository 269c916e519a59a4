/* Tile rendering (thesis 5.4-5.5): one work-group per tile. Work-groups
   take tiles from a global atomic counter in the task order (largest first).
   A tile's faces are staged through local memory in chunks: each triangle's
   screen-space edge setup and its sample span inside the tile are computed
   once per face per tile (the face/edge/span cache); then every cached
   triangle is scanned over the samples of its span, and each crossing goes
   to its sample's intersection list. Finally each pixel's samples' lists are
   sorted by SPEC 6's total order and composited (the scans and the pixels
   are loops the work-group shares: GL_SHARE_LOOP).

   Build options: GL_TILE (tile side), GL_SPP_SIDE (sqrt of samples per
   pixel), GL_CHUNK (faces staged at once), GL_PERSPECTIVE, GL_DOUBLE,
   GL_TWO_PHASE (1: also write per-sample list lengths; 2: store the sorted
   lists instead of compositing; 3: only write the lengths; 4: store the
   sorted lists where an atomic cursor allocates them, writing each sample's
   length and offset: one pass instead of 3 then 2, for a render in batches),
   GL_SERIAL_WORK_GROUPS (GL_GROUP_INC in shared/view.h; used at LIST_APPEND). */
#include "shared/frame.h"
#include "shared/hit.h"
#include "shared/real.h"
#include "shared/view.h"
#include "composite.h"

#ifndef GL_TWO_PHASE
#define GL_TWO_PHASE 0
#endif
#define L_SIZE (GL_TILE * GL_TILE)
#define SPP (GL_SPP_SIDE * GL_SPP_SIDE)
/* Triangle slots of the cache: two per staged face, rounded up to a multiple
   of 8 (the edge set-up runs eight at a time, stale slots included). */
#define TRIS ((2 * GL_CHUNK + 7) / 8 * 8)
#define TS (GL_TILE * GL_SPP_SIDE) /* tile side in samples */

/* The staged triangles, structure of arrays. Edges k = 0, 1, 2 are (a,b),
   (b,c), (a,c) over the vertices in ascending global index, each evaluated
   with the lower index first so a shared edge gives the same bits in both of
   its triangles (SPEC 5). The orientation (+1/-1) is folded into the stored
   direction, which negates exactly: inside means o_k > 0, or o_k == 0 with
   tie bit k (top-left rule). */
typedef struct {
  real ax[3][TRIS], ay[3][TRIS]; /* ortho: edge start; perspective: a, b of E = a x + b y - c */
  real dx[3][TRIS], dy[3][TRIS]; /* ortho: oriented edge direction; perspective: dx = oriented c */
  real vz[3][TRIS];              /* depth of a, b, c (ortho, from the centre plane); camera z (persp) */
  real vx[3][TRIS], vy[3][TRIS]; /* perspective: camera x, y of a, b, c */
  real vs[3][TRIS];              /* scalars of a, b, c */
  gl_u32 key[TRIS], meta[TRIS], tie[TRIS];
  int spanx[TRIS], spany[TRIS];  /* sample span in the tile: lo | hi << 16; empty: spanx = -1 */
} TriCache;

/* A crossing's slot in its sample's list. Work-items of a tile append to
   the same lists: GL_GROUP_INC (shared/view.h), a local atomic except where
   a work-group's work-items run one after another (GL_SERIAL_WORK_GROUPS);
   the scan loop that appends (with loops inside it) is not vectorized
   across work-items. The locked instruction was 44 % of this kernel's time
   at depth ~200 (perf, 192^3 shell). A lost count would lose a crossing;
   the image tests against the host reference would show it. */
#ifdef GL_EXPERIMENT_ATOMIC_APPEND /* the experiment: atomics anyway */
#define LIST_APPEND(p) atomic_inc(p)
#else
#define LIST_APPEND(p) GL_GROUP_INC(p)
#endif

/* Where the tile being rendered lies, and where its samples' lists are. */
typedef struct {
  int tile_sx, tile_sy; /* the tile's first sample column and row */
  __global Hit* lists;  /* sample ls (local index) has its list at lists + ls * GL_LIST_STRIDE(capacity) */
} TileFrame;

/* Sample ls's list (local index). */
GL_INLINE __global Hit* sample_list(const TileFrame tf, const int ls, const GlFrame fr) {
  return tf.lists + (size_t)ls * GL_LIST_STRIDE(fr.capacity);
}

/* A chunk of a tile's faces gathered from global memory before their edge
   setup: the face records and their four nodes. Gathering first, in short
   loops whose loads do not wait on each other, lets the loads of many faces
   overlap (in front-to-back order the faces of a tile lie all over the face
   list, so each is a cache miss). */
typedef struct {
  GlFace face[TRIS / 2]; /* GL_CHUNK faces, and the slots the set-up of stale triangles reads */
  uint index[TRIS / 2];
  real node[TRIS / 2][4][4]; /* per face, per slot: x, y, z, scalar */
} FaceChunk;

GL_INLINE int top_left(real gx, real gy) { return gx > 0 || (gx == 0 && gy < 0); }

/* Edge setup of triangle q (face slot q / 2, triangle q & 1) into slot q of
   the cache. Written without branches, arrays indexed by loop counters or
   aggregate loads, so that the loop over eight triangles that calls it
   (stage_chunk) vectorizes: every value is computed and the right one
   selected, which gives the bits a branch would. */
GL_INLINE void setup_tri(__local TriCache* restrict tc, const int q, __local const FaceChunk* restrict fc,
                         const GlFrame fr, const int tile_sx, const int tile_sy) {
  const int slot = q >> 1, which = q & 1;
  /* (global node index << 2 | node slot) of the triangle's three nodes, sorted ascending */
  const ulong k0 = ((ulong)fc->face[slot].v[0] << 2) | 0;
  const ulong k1 = which == 0 ? (((ulong)fc->face[slot].v[1] << 2) | 1) : (((ulong)fc->face[slot].v[2] << 2) | 2);
  const ulong k2 = which == 0 ? (((ulong)fc->face[slot].v[2] << 2) | 2) : (((ulong)fc->face[slot].v[3] << 2) | 3);
  const ulong lo01 = min(k0, k1), hi01 = max(k0, k1);
  const ulong s0 = min(lo01, k2), s2 = max(hi01, k2), s1 = max(lo01, min(hi01, k2));
  const int n0 = (int)(s0 & 3), n1 = (int)(s1 & 3), n2 = (int)(s2 & 3);
  const real X0 = fc->node[slot][n0][0], Y0 = fc->node[slot][n0][1], Z0 = fc->node[slot][n0][2];
  const real X1 = fc->node[slot][n1][0], Y1 = fc->node[slot][n1][1], Z1 = fc->node[slot][n1][2];
  const real X2 = fc->node[slot][n2][0], Y2 = fc->node[slot][n2][1], Z2 = fc->node[slot][n2][2];
  tc->vs[0][q] = fc->node[slot][n0][3];
  tc->vs[1][q] = fc->node[slot][n1][3];
  tc->vs[2][q] = fc->node[slot][n2][3];
  tc->vz[0][q] = Z0;
  tc->vz[1][q] = Z1;
  tc->vz[2][q] = Z2;
  tc->vx[0][q] = X0;
  tc->vx[1][q] = X1;
  tc->vx[2][q] = X2;
  tc->vy[0][q] = Y0;
  tc->vy[1][q] = Y1;
  tc->vy[2][q] = Y2;
  /* edges k = 0, 1, 2: (a, b), (b, c), (a, c); cyclic a->b->c->a, so edge (a, c) runs backwards */
#ifdef GL_PERSPECTIVE
  const real ca0 = (Y0 * Z1 - Z0 * Y1) * (real)fr.persp_w, cb0 = (Z0 * X1 - X0 * Z1) * (real)fr.persp_h,
             cc0 = X0 * Y1 - Y0 * X1;
  const real ca1 = (Y1 * Z2 - Z1 * Y2) * (real)fr.persp_w, cb1 = (Z1 * X2 - X1 * Z2) * (real)fr.persp_h,
             cc1 = X1 * Y2 - Y1 * X2;
  const real ca2 = (Y0 * Z2 - Z0 * Y2) * (real)fr.persp_w, cb2 = (Z0 * X2 - X0 * Z2) * (real)fr.persp_h,
             cc2 = X0 * Y2 - Y0 * X2;
  const real det = (Y0 * Z1 - Z0 * Y1) * X2 + (Z0 * X1 - X0 * Z1) * Y2 + (X0 * Y1 - Y0 * X1) * Z2;
  const real sigma = det > 0 ? (real)1 : det < 0 ? (real)-1 : (real)0;
  /* o = m (a x + b y - c): store m a, m b, m c (exact negations). */
  const real m0 = sigma, m1 = sigma, m2 = -sigma;
  tc->ax[0][q] = m0 * ca0;
  tc->ay[0][q] = m0 * cb0;
  tc->dx[0][q] = m0 * cc0;
  tc->dy[0][q] = 0;
  tc->ax[1][q] = m1 * ca1;
  tc->ay[1][q] = m1 * cb1;
  tc->dx[1][q] = m1 * cc1;
  tc->dy[1][q] = 0;
  tc->ax[2][q] = m2 * ca2;
  tc->ay[2][q] = m2 * cb2;
  tc->dx[2][q] = m2 * cc2;
  tc->dy[2][q] = 0;
  const real gx0 = m0 * ca0, gy0 = m0 * cb0, gx1 = m1 * ca1, gy1 = m1 * cb1, gx2 = m2 * ca2, gy2 = m2 * cb2;
#else
  const real cc0 = X1 - X0, cd0 = Y1 - Y0, cc1 = X2 - X1, cd1 = Y2 - Y1, cc2 = X2 - X0, cd2 = Y2 - Y0;
  const real area = cc0 * (Y2 - Y0) - cd0 * (X2 - X0);
  const real sigma = area > 0 ? (real)1 : area < 0 ? (real)-1 : (real)0;
  const real m0 = sigma, m1 = sigma, m2 = -sigma;
  /* o = m (dx (y - ya) - dy (x - xa)) = (m dx)(y - ya) - (m dy)(x - xa) exactly. */
  tc->ax[0][q] = X0;
  tc->ay[0][q] = Y0;
  tc->dx[0][q] = m0 * cc0;
  tc->dy[0][q] = m0 * cd0;
  tc->ax[1][q] = X1;
  tc->ay[1][q] = Y1;
  tc->dx[1][q] = m1 * cc1;
  tc->dy[1][q] = m1 * cd1;
  tc->ax[2][q] = X0;
  tc->ay[2][q] = Y0;
  tc->dx[2][q] = m2 * cc2;
  tc->dy[2][q] = m2 * cd2;
  const real gx0 = -m0 * cd0, gy0 = m0 * cc0, gx1 = -m1 * cd1, gy1 = m1 * cc1, gx2 = -m2 * cd2, gy2 = m2 * cc2;
#endif
  tc->tie[q] = (top_left(gx0, gy0) ? 1u : 0u) | (top_left(gx1, gy1) ? 2u : 0u) | (top_left(gx2, gy2) ? 4u : 0u);
  tc->key[q] = GL_HIT_KEY(fc->index[slot], which);
  tc->meta[q] = fc->face[slot].meta;

  /* Sample span inside the tile (conservative by GL_CULL_MARGIN). */
#ifdef GL_PERSPECTIVE
  const int straddle = !((Z0 < 0 && Z1 < 0 && Z2 < 0) || (Z0 > 0 && Z1 > 0 && Z2 > 0));
  const real px0 = gl_project_x(X0, Z0, fr), py0 = gl_project_y(Y0, Z0, fr);
  const real px1 = gl_project_x(X1, Z1, fr), py1 = gl_project_y(Y1, Z1, fr);
  const real px2 = gl_project_x(X2, Z2, fr), py2 = gl_project_y(Y2, Z2, fr);
  const int ok = isfinite(px0) && isfinite(py0) && isfinite(px1) && isfinite(py1) && isfinite(px2) && isfinite(py2);
  const int boxed = !straddle && ok; /* else: the whole tile */
  const real xmin = fmin(fmin(fmin(REAL_MAX, px0), px1), px2), xmax = fmax(fmax(fmax(-REAL_MAX, px0), px1), px2);
  const real ymin = fmin(fmin(fmin(REAL_MAX, py0), py1), py2), ymax = fmax(fmax(fmax(-REAL_MAX, py0), py1), py2);
#else
  const int boxed = 1;
  const real xmin = fmin(X0, fmin(X1, X2)), xmax = fmax(X0, fmax(X1, X2));
  const real ymin = fmin(Y0, fmin(Y1, Y2)), ymax = fmax(Y0, fmax(Y1, Y2));
#endif
  real fx0, fx1, fy0, fy1;
  gl_sample_box(xmin, xmax, ymin, ymax, GL_SPP_SIDE, fr, &fx0, &fx1, &fy0, &fy1);
  fx0 -= tile_sx;
  fx1 -= tile_sx;
  fy0 -= tile_sy;
  fy1 -= tile_sy;
  const int outside = fx1 < 0 || fy1 < 0 || fx0 > TS - 1 || fy0 > TS - 1;
  const int x0 = boxed ? (int)fmax(fx0, (real)0) : 0, y0 = boxed ? (int)fmax(fy0, (real)0) : 0;
  const int x1 = boxed ? (outside ? -1 : (int)fmin(fx1, (real)(TS - 1))) : TS - 1;
  const int y1 = boxed ? (int)fmin(fy1, (real)(TS - 1)) : TS - 1;
  const int live = sigma != 0 && x0 <= x1 && y0 <= y1;
  tc->spanx[q] = live ? (x0 | (x1 << 16)) : -1;
  tc->spany[q] = live ? (y0 | (y1 << 16)) : -1;
}

/* Stages faces refs[first + base ...] (chunk of them) into the cache: one
   triangle per work-item at a time. */
GL_INLINE void stage_chunk(__local TriCache* tc, __local FaceChunk* fc, const uint lid, const uint chunk,
                           const uint first_ref, __global const uint* refs, __global const GlFace* faces,
                           __global const real* nodes, const GlFrame fr, const TileFrame tf) {
  for (uint q = lid; q < chunk; q += L_SIZE) {
    const uint fi = refs[first_ref + q];
    fc->index[q] = fi;
    fc->face[q] = faces[fi];
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint q = lid; q < 4 * chunk; q += L_SIZE) {
    const uint n = fc->face[q / 4].v[q % 4];
    for (int c = 0; c < 4; ++c) fc->node[q / 4][q % 4][c] = nodes[4 * n + c];
  }
  barrier(CLK_LOCAL_MEM_FENCE);
#ifdef GL_EXPERIMENT_NO_SETUP
  for (uint q = lid; q < 2 * chunk; q += L_SIZE) tc->spanx[q] = -1;
  return;
#endif
  /* Eight triangles per work-item in one loop that vectorizes; past the
     chunk's last triangle the loop sets up stale slots that no scan reads
     (TRIS is a multiple of 8; their inputs may be uninitialized local
     memory, which only their own unread outputs see). */
  for (uint q8 = 8 * lid; q8 < 2 * chunk; q8 += 8 * L_SIZE)
    for (int i = 0; i < 8; ++i) setup_tri(tc, (int)q8 + i, fc, fr, tf.tile_sx, tf.tile_sy);
}

/* A hint that the cache line at p will be read soon: on PoCL's CPU devices
   (where the host sets GL_SERIAL_WORK_GROUPS) the compiler's prefetch
   instruction, elsewhere OpenCL's own (whose pointer must be to a built-in
   type: a char, for any record). */
#ifdef GL_SERIAL_WORK_GROUPS
#define GL_PREFETCH(p) __builtin_prefetch(p)
#else
#define GL_PREFETCH(p) prefetch((__global const char*)(p), 1)
#endif

/* Prefetches ahead of the staging, a few addresses per work-item, issued
   after the chunk's scans (between them, where each work-item scans its own
   triangles) so that the misses overlap other work instead of stalling the
   staging loops (in front-to-back order a tile's faces, and their nodes,
   lie all over memory: at depth ~200 staging them is a fifth of the
   render). The face records of the chunk after next, and the nodes of the
   next chunk, whose records the step before prefetched. With GL_SHARE_LOOP's
   one scan loop they still paid: 192^3 render 1018 / 1094 / 1116 ms against
   1098 / 1116 / 1177 without (GL_EXPERIMENT_NO_PREFETCH). */
GL_INLINE void prefetch_ahead(const uint lid, const uint first_ref, const uint base, const uint nf,
                              __global const uint* refs, __global const GlFace* faces, __global const real* nodes) {
#ifndef GL_EXPERIMENT_NO_PREFETCH
  const uint a = base + 2 * GL_CHUNK + lid;
  if (lid < GL_CHUNK && a < nf) GL_PREFETCH(&faces[refs[first_ref + a]]);
  const uint b = base + GL_CHUNK + (lid >> 1);
  if (lid < 2 * GL_CHUNK && b < nf) {
    __global const GlFace* f = &faces[refs[first_ref + b]];
    const uint k = 2 * (lid & 1);
    GL_PREFETCH(&nodes[4 * (size_t)f->v[k]]);
    GL_PREFETCH(&nodes[4 * (size_t)f->v[k + 1]]);
  }
#endif
}

/* The crossings of cached triangle q by the rays of eight tile samples of a
   row (x: their x, as the perspective camera takes it; y: the row's), from
   their oriented edge values o (a crossing's are all positive): each lane
   computes what one scalar crossing would, in the same order. */
GL_INLINE void crossings8(__local const TriCache* tc, const int q, const real8 o0, const real8 o1,
                          const real8 o2, const real8 sum, const real8 x, const real y, const GlFrame fr,
                          real8* t, real8* sv) {
  /* o1 is opposite vertex a, o2 opposite b, o0 opposite c. */
  const real8 inv = (real8)(1) / sum;
  const real8 ba = o1 * inv, bb = o2 * inv, bc = o0 * inv;
  *sv = ba * tc->vs[0][q] + bb * tc->vs[1][q] + bc * tc->vs[2][q];
#ifdef GL_PERSPECTIVE
  const real8 Px = ba * tc->vx[0][q] + bb * tc->vx[1][q] + bc * tc->vx[2][q];
  const real8 Py = ba * tc->vy[0][q] + bb * tc->vy[1][q] + bc * tc->vy[2][q];
  const real8 Pz = ba * tc->vz[0][q] + bb * tc->vz[1][q] + bc * tc->vz[2][q];
  const real8 ddx = x * (real)fr.persp_w;
  const real ddy = y * (real)fr.persp_h;
  *t = (Px * ddx + Py * ddy - Pz) / sqrt(ddx * ddx + ddy * ddy + (real)1);
#else
  *t = ba * tc->vz[0][q] + bb * tc->vz[1][q] + bc * tc->vz[2][q];
#endif
}

/* Scans cached triangle q over the samples of its span, eight samples of a
   row at a time (explicit vectors: PoCL does not vectorize this loop by
   itself), and appends each crossing to its sample's list. Each lane
   computes exactly what a scalar test would, so shared edges still give the
   same bits. */
GL_INLINE void scan_triangle(__local const TriCache* tc, const int q, __local uint* lcnt, const GlFrame fr,
                             const TileFrame tf) {
  const int spanx = tc->spanx[q], spany = tc->spany[q];
  if (spanx < 0) return;
  const int x0 = spanx & 0xffff, y0 = spany & 0xffff;
  const int x1 = min(spanx >> 16, fr.width * GL_SPP_SIDE - 1 - tf.tile_sx);
  const int y1 = min(spany >> 16, fr.height * GL_SPP_SIDE - 1 - tf.tile_sy);
  const uint tie = tc->tie[q];
  const int8 lane = (int8)(0, 1, 2, 3, 4, 5, 6, 7);
  for (int sy = y0; sy <= y1; ++sy) {
    const real Yup = gl_sample_y(tf.tile_sy + sy, GL_SPP_SIDE, fr);
#ifdef GL_PERSPECTIVE
    const real y = Yup / (real)fr.height - (real)0.5;
#else
    const real y = Yup;
#endif
    for (int sx8 = x0; sx8 <= x1; sx8 += 8) {
      const int8 sxv = (int8)(sx8) + lane;
      const real8 Xv = (convert_real8(sxv + (int8)(tf.tile_sx)) + (real)0.5) / (real)GL_SPP_SIDE;
#ifdef GL_PERSPECTIVE
      const real8 xv = Xv / (real)fr.width - (real)0.5;
#else
      const real8 xv = Xv;
#endif
      real8 ov[3];
      intr8 front = (intr8)(-1), back = (intr8)(-1);
#pragma unroll /* else PoCL kept ov[] on the stack and tested the tie bits with bt */
      for (int k = 0; k < 3; ++k) {
#ifdef GL_PERSPECTIVE
        ov[k] = tc->ax[k][q] * xv + tc->ay[k][q] * y - tc->dx[k][q];
#else
        ov[k] = tc->dx[k][q] * (y - tc->ay[k][q]) - tc->dy[k][q] * (xv - tc->ax[k][q]);
#endif
        const intr8 tk = (intr8)(((tie >> k) & 1) ? -1 : 0);
        const intr8 zero = ov[k] == (real8)(0);
        front = front & ((ov[k] > (real8)(0)) | (zero & tk));
        back = back & ((ov[k] < (real8)(0)) | (zero & ~tk));
      }
#ifndef GL_PERSPECTIVE
      back = (intr8)(0);
#endif
      const intr8 valid = convert_intr8(sxv <= (int8)(x1));
      intr8 hit = (front | back) & valid;
      if (!any(hit)) continue;
      /* Oriented: a back face's edge values negated (exact). */
      const real8 o0 = select(-ov[0], ov[0], front), o1 = select(-ov[1], ov[1], front),
                  o2 = select(-ov[2], ov[2], front);
      const real8 sum = o0 + o1 + o2;
      hit &= sum > (real8)(0);
      real8 tv, sv;
      crossings8(tc, q, o0, o1, o2, sum, xv, y, fr, &tv, &sv);
      real t8[8], s8[8];
      intr hv[8];
      vstore8(tv, 0, t8);
      vstore8(sv, 0, s8);
      vstore8(hit, 0, hv);
      const gl_u32 key = tc->key[q], meta = tc->meta[q];
      for (int l = 0; l < 8; ++l) {
        if (!hv[l]) continue;
        const int sx = sx8 + l;
#ifdef GL_EXPERIMENT_NO_STORE
        lcnt[0] += 1;
        continue;
#endif
        Hit h;
        h.t = t8[l];
        h.s = s8[l];
        h.key = key;
        h.meta = meta;
        /* The local sample index keeps a pixel's samples together. */
        const int px = sx / GL_SPP_SIDE, py = sy / GL_SPP_SIDE;
        const int ls = (py * GL_TILE + px) * SPP + (sy % GL_SPP_SIDE) * GL_SPP_SIDE + (sx % GL_SPP_SIDE);
        const uint c = LIST_APPEND(&lcnt[ls]);
        if (c < (uint)fr.capacity) sample_list(tf, ls, fr)[c] = h;
      }
    }
  }
}

/* Insertion sort of one sample's list by SPEC 6's order. */
GL_INLINE void sort_list(__global Hit* list, const int n) {
  for (int a = 1; a < n; ++a) {
    const Hit h = list[a];
    int b = a - 1;
    while (b >= 0 && hit_before(h, list[b])) {
      list[b + 1] = list[b];
      --b;
    }
    list[b + 1] = h;
  }
}

/* Per-pixel statistics of a tile: crossings, non-empty samples, and the
   longest list that did not fit (0: all fitted). */
typedef struct {
  uint hits, nonempty, need;
} PixelCounts;

/* Sorts and composites (or, in two-phase mode, counts or stores) the
   samples of pixel (pi, pj), tile-local pixel lid. */
GL_INLINE PixelCounts finish_pixel(const uint lid, const int pi, const int pj, __local const uint* lcnt,
                                   const TileFrame tf, const CompositeArgs* args, __global float* rgba,
                                   __global float* zbuf, __global float* nbuf, __global uint* sample_counts,
                                   __global uint* sample_offsets, __global Hit* store,
                                   __global uint* store_cursor) {
  const GlFrame fr = args->fr;
  PixelCounts pc = {0, 0, 0};
  real acc[4] = {0, 0, 0, 0};
  real zmin = INFINITY;
  real ncross = 0;
  for (int sm = 0; sm < SPP; ++sm) {
    const int ls = (int)lid * SPP + sm;
    const int n = (int)lcnt[ls];
    pc.hits += (uint)n;
    pc.nonempty += n > 0;
    if (n > fr.capacity) {
      pc.need = max(pc.need, (uint)n);
      continue;
    }
    __global Hit* list = sample_list(tf, ls, fr);
    const size_t gs = gl_sample_index(pi, pj, sm, GL_SPP_SIDE, fr);
#if GL_TWO_PHASE == 1 || GL_TWO_PHASE == 3
    sample_counts[gs] = (uint)n;
#endif
#if GL_TWO_PHASE == 3
    continue; /* counts only: a batch's first pass (merge_lists.cl) */
#endif
#ifdef GL_EXPERIMENT_NO_COMPOSITE
    continue;
#endif
#ifdef GL_EXPERIMENT_COUNT_SHIFTS
    /* Diagnostics, not an image: the statistics' intersections count the
       list's inversions (=1) or descents (=0) before the sort instead. */
    {
      uint inv = 0, desc = 0;
      for (int a = 0; a < n; ++a) {
        desc += (uint)(a > 0 && hit_before(list[a], list[a - 1]));
        for (int b = a + 1; b < n; ++b) inv += (uint)hit_before(list[b], list[a]);
      }
      pc.hits = GL_EXPERIMENT_COUNT_SHIFTS ? inv : desc;
    }
#endif
#ifndef GL_EXPERIMENT_NO_SORT
    sort_list(list, n);
#endif
#if GL_TWO_PHASE == 2
    /* Two-phase sampling: keep the sorted list for re-compositing. */
    for (int a = 0; a < n; ++a) store[sample_offsets[gs] + a] = list[a];
    continue;
#endif
#if GL_TWO_PHASE == 4
    /* store_cursor: {entries taken, entries the store holds}. The host reads
       how many were taken; when they did not fit it runs the pass again with
       a store that large. The offsets depend on scheduling, the lists do not. */
    {
      const uint off = n > 0 ? atomic_add(&store_cursor[0], (uint)n) : 0u;
      sample_counts[gs] = (uint)n;
      sample_offsets[gs] = off;
      if ((ulong)off + (ulong)n <= (ulong)store_cursor[1])
        for (int a = 0; a < n; ++a) store[off + a] = list[a];
    }
    continue;
#endif
#ifdef GL_EXPERIMENT_NO_SHADE
    continue;
#endif
    const real X = gl_sample_x(pi * GL_SPP_SIDE + sm % GL_SPP_SIDE, GL_SPP_SIDE);
    const real Yup = gl_sample_y(pj * GL_SPP_SIDE + sm / GL_SPP_SIDE, GL_SPP_SIDE, fr);
    pixel_add(acc, &zmin, &ncross, composite_sample(list, n, args, X, Yup));
  }
#if GL_TWO_PHASE != 2 && GL_TWO_PHASE != 3 && GL_TWO_PHASE != 4
  /* The image buffers hold the rows from fr.band_y0 on (a band, when the
     whole image does not fit the device). */
  pixel_write(rgba, zbuf, nbuf, (size_t)(pj - fr.band_y0) * fr.width + pi, acc, zmin, ncross, args->t_center, SPP);
#endif
  return pc;
}

__kernel __attribute__((reqd_work_group_size(L_SIZE, 1, 1)))
void render_tiles(__global const GlFace* faces, __global const real* nodes, const GlFrame fr,
                  const real t_center, const real pix_per_unit,
                  __global const uint* tasks, const uint task_base, const uint task_end, __global uint* next_task,
                  __global const uint* counts, __global const uint* offsets, __global const uint* refs,
                  __constant const float* tf_color, __constant const float* tf_opacity,
                  __constant const float* wall_colors,
                  __global Hit* scratch, __global float* rgba, __global float* zbuf, __global float* nbuf,
                  __global uint* tile_need, __global uint* tile_stats, __global uint* group_work,
                  __global uint* sample_counts, __global uint* sample_offsets, __global Hit* store,
                  __global const float* knots, __global const int* knot_grid, __global uint* store_cursor) {
  __local TriCache tc;
  __local FaceChunk fc;
  __local uint lcnt[L_SIZE * SPP];
  __local uint slot;
  __local uint l_hits, l_nonempty, l_need;
  const uint lid = get_local_id(0);
  const CompositeArgs args = composite_args(fr, t_center, pix_per_unit, faces, nodes, tf_color, tf_opacity,
                                            wall_colors, knots, knot_grid);
  TileFrame tf;
  tf.lists = scratch + (size_t)get_group_id(0) * L_SIZE * SPP * (size_t)GL_LIST_STRIDE(fr.capacity);
  uint work = 0;

  for (;;) {
    /* The next task of the order, and a clean slate for its tile. */
    if (lid == 0) {
      slot = task_base + atomic_inc(next_task);
      l_hits = 0;
      l_nonempty = 0;
      l_need = 0;
    }
    for (int sm = 0; sm < SPP; ++sm) lcnt[lid * SPP + sm] = 0;
    barrier(CLK_LOCAL_MEM_FENCE);
    const uint my_slot = slot;
    if (my_slot >= task_end) break;
    const uint tile = tasks[my_slot];
    const int tx = (int)(tile % (uint)fr.tiles_x), ty = (int)(tile / (uint)fr.tiles_x);
    tf.tile_sx = tx * TS;
    tf.tile_sy = ty * TS;
    const uint nf = counts[tile], first = offsets[tile];
    work += nf;

    /* Coverage: the tile's faces, a chunk at a time. */
    for (uint base = 0; base < nf; base += GL_CHUNK) {
      const uint chunk = min((uint)GL_CHUNK, nf - base);
      barrier(CLK_LOCAL_MEM_FENCE);
      stage_chunk(&tc, &fc, lid, chunk, first + base, refs, faces, nodes, fr, tf);
      barrier(CLK_LOCAL_MEM_FENCE);
#ifndef GL_EXPERIMENT_NO_SCAN
      /* shared/view.h; the lists are sorted before use, so the order crossings arrive in does not matter */
      GL_SHARE_LOOP(q, 2 * chunk, lid, L_SIZE) scan_triangle(&tc, (int)q, lcnt, fr, tf);
#endif
      prefetch_ahead(lid, first, base, nf, refs, faces, nodes);
    }
    barrier(CLK_LOCAL_MEM_FENCE);

    /* Compositing, a pixel per iteration (GL_SHARE_LOOP); the pixel is the mean of its samples. */
    GL_SHARE_LOOP(l, L_SIZE, lid, L_SIZE) {
      const int pi = tx * GL_TILE + (int)(l % GL_TILE), pj = ty * GL_TILE + (int)(l / GL_TILE);
      if (!(pi < fr.width && pj < fr.height)) continue;
      const PixelCounts pc =
          finish_pixel(l, pi, pj, lcnt, tf, &args, rgba, zbuf, nbuf, sample_counts, sample_offsets, store,
                       store_cursor);
      /* GL_GROUP_ADD: the instructions after the locked adds of every pixel
         held ~7 % of this kernel's samples (perf, bluntfin_anchor); this
         loop holds the walk's loops, so it is never vectorized across
         pixels. */
      GL_GROUP_ADD(&l_hits, pc.hits);
      GL_GROUP_ADD(&l_nonempty, pc.nonempty);
      if (pc.need) atomic_max(&l_need, pc.need);
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    if (lid == 0) {
      tile_stats[2 * tile] = l_hits;
      tile_stats[2 * tile + 1] = l_nonempty;
      tile_need[tile] = l_need;
    }
  }
  if (lid == 0) group_work[get_group_id(0)] += work;
}
