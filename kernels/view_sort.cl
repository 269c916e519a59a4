/* Parallel view sort (thesis 5.3): every existing face goes into the bucket
   of each image tile its screen bounding box touches. Faces outside the image,
   or whose box holds no sample point, are culled: only sample rays count, so
   the cull loses nothing. Counting uses atomics; an exclusive prefix sum
   (scan.cl) turns counts into bucket offsets; the fill pass writes face
   references. The kernels see faces only as GlFace records in a range of the
   face list: they work the same for every face source. */
#include "shared/real.h"
#include "shared/view.h"

/* The helpers below are scalar and their loops have fixed trip counts
   (unrolled): the count pass calls them in a loop over a chunk of faces that
   vectorizes only so (no vector types, no branches that cannot become
   selects). */

/* A face's four nodes as the count pass needs them, read once: image-plane
   position (perspective: projected), list depth (orthographic: from the
   centre plane; perspective: -camera z), its box in the image plane, and
   whether its projection is unbounded (a node on or across the eye plane,
   or not finite). */
typedef struct {
  real x[4], y[4];
  real depth[4];
  real xmin, xmax, ymin, ymax; /* the box of x and y */
  int whole;    /* its box is the whole image */
  int in_front; /* every node in front of the eye (always, orthographic) */
} FaceScreen;

/* An inclusive rectangle of sample (or tile) indices; empty when x0 > x1. */
typedef struct {
  int x0, y0, x1, y1;
} IndexRect;

GL_INLINE FaceScreen face_screen(const uint v[4], __global const real* nodes, const GlFrame fr) {
  FaceScreen s;
  s.whole = 0;
#ifdef GL_PERSPECTIVE
  int front = 0, back = 0;
#endif
#pragma unroll
  for (int c = 0; c < 4; ++c) {
    const uint n = v[c];
    real X = nodes[4 * n], Y = nodes[4 * n + 1];
    const real z = nodes[4 * n + 2];
#ifdef GL_PERSPECTIVE
    front += z < 0;
    back += z > 0;
    s.whole |= !(z < 0) & !(z > 0); /* on the eye plane, or not a number */
    X = gl_project_x(X, z, fr);
    Y = gl_project_y(Y, z, fr);
    s.whole |= !isfinite(X) | !isfinite(Y);
    s.depth[c] = -z;
#else
    s.depth[c] = z;
#endif
    s.x[c] = X;
    s.y[c] = Y;
  }
#ifdef GL_PERSPECTIVE
  /* Straddling the eye plane: its projection is unbounded. */
  s.whole |= front > 0 && back > 0;
  s.in_front = front == 4;
#else
  s.in_front = 1;
#endif
  s.xmin = REAL_MAX, s.xmax = -REAL_MAX, s.ymin = REAL_MAX, s.ymax = -REAL_MAX;
#pragma unroll
  for (int c = 0; c < 4; ++c) {
    s.xmin = fmin(s.xmin, s.x[c]);
    s.xmax = fmax(s.xmax, s.x[c]);
    s.ymin = fmin(s.ymin, s.y[c]);
    s.ymax = fmax(s.ymax, s.y[c]);
  }
  return s;
}

/* Sample-index rectangle of a face, inclusive, or empty (x0 > x1). */
GL_INLINE IndexRect face_sample_rect(const FaceScreen* s, const GlFrame fr) {
  const int q = fr.spp_side;
  const int sw = fr.width * q, sh = fr.height * q;
  real fx0, fx1, fy0, fy1;
  gl_sample_box(s->xmin, s->xmax, s->ymin, s->ymax, q, fr, &fx0, &fx1, &fy0, &fy1);
  const int empty = fx1 < 0 | fy1 < 0 | fx0 > sw - 1 | fy0 > sh - 1 | fx0 > fx1 | fy0 > fy1;
  IndexRect r;
  r.x0 = (int)fmax(fx0, (real)0);
  r.y0 = (int)fmax(fy0, (real)0);
  r.x1 = (int)fmin(fx1, (real)(sw - 1));
  r.y1 = (int)fmin(fy1, (real)(sh - 1));
  r.x0 = s->whole ? 0 : empty ? 1 : r.x0;
  r.y0 = s->whole ? 0 : empty ? 1 : r.y0;
  r.x1 = s->whole ? sw - 1 : empty ? 0 : r.x1;
  r.y1 = s->whole ? sh - 1 : empty ? 0 : r.y1;
  return r;
}

/* Whether a face with sample rectangle r may cover a sample: always when r
   holds more than GL_EXACT_CULL_SAMPLES samples, or the face's projection
   is unbounded or not wholly in front of the eye; otherwise if one of them
   may lie in one of its two triangles (v0 v1 v2, v0 v2 v3). The samples are
   walked in a fixed number of steps.

   The inside test is conservative: it keeps every sample within a small
   tolerance of an edge, so the renderer's exact test (SPEC 5, other
   arithmetic) never finds a crossing in a face culled here. The five edges
   (the quad's four and the diagonal v0 v2, which the two triangles share
   with opposite signs) are set up once per face, each with one tolerance:
   for edge function e = d x q (d the edge, q the sample's offset from its
   start), tol = 1e-4 |d| (B + |d| + slack) + slack |d|, where
   |d| = |dx| + |dy| and B bounds |qx| + |qy| for every sample of the box
   (from either end of the edge, where the renderer may evaluate it from):
   the box's width plus height plus one pixel of margin on each axis. */
GL_INLINE int face_may_cover(const FaceScreen* s, const GlFrame fr, const IndexRect r) {
  const int q = fr.spp_side;
  const int w = r.x1 - r.x0 + 1, area = w * (r.y1 - r.y0 + 1);
  const int exact = r.x0 <= r.x1 & area <= GL_EXACT_CULL_SAMPLES & !s->whole & s->in_front;
#ifdef GL_PERSPECTIVE
  /* the projection is arithmetic the renderer does not do: a wider tolerance */
  const real slack = (real)1e-5 * (real)(fr.width + fr.height);
#else
  const real slack = 0;
#endif
  const real B = (s->xmax - s->xmin) + (s->ymax - s->ymin) + (real)2;
  /* edges 0..4: v0 v1, v1 v2, v0 v2, v2 v3, v3 v0 */
  const int from[5] = {0, 1, 0, 2, 3}, to[5] = {1, 2, 2, 3, 0};
  real ox[5], oy[5], ex[5], ey[5], tol[5];
#pragma unroll
  for (int k = 0; k < 5; ++k) {
    ox[k] = s->x[from[k]];
    oy[k] = s->y[from[k]];
    ex[k] = s->x[to[k]] - ox[k];
    ey[k] = s->y[to[k]] - oy[k];
    const real ld = fabs(ex[k]) + fabs(ey[k]);
    tol[k] = (real)1e-4 * ld * (B + ld + slack) + slack * ld;
  }
  int any = 0;
#pragma unroll
  for (int k = 0; k < GL_EXACT_CULL_SAMPLES; ++k) {
    /* sample k of the box, row by row: (k % w, k / w) without a division */
    int dy = 0;
#pragma unroll
    for (int m = 1; m < GL_EXACT_CULL_SAMPLES; ++m) dy += k >= m * w;
    const int dx = k - dy * w;
    const real px = gl_sample_x(r.x0 + dx, q), py = gl_sample_y(r.y0 + dy, q, fr);
    int pos[5], neg[5];
#pragma unroll
    for (int e = 0; e < 5; ++e) {
      const real v = ex[e] * (py - oy[e]) - ey[e] * (px - ox[e]);
      pos[e] = v >= -tol[e];
      neg[e] = v <= tol[e];
    }
    /* v0 v1 v2 runs the diagonal backwards: its side flips */
    const int in = (pos[0] & pos[1] & neg[2]) | (neg[0] & neg[1] & pos[2]) | (pos[2] & pos[3] & pos[4]) |
                   (neg[2] & neg[3] & neg[4]);
    any |= in & (k < area);
  }
  return !exact | any;
}

/* The list depth of a face's nearest node. */
GL_INLINE float face_near_depth(const FaceScreen* s) {
  return (float)fmin(fmin(s->depth[0], s->depth[1]), fmin(s->depth[2], s->depth[3]));
}

/* A tile rectangle packed in 8 bytes (tile indices stay below 2^16): x0 | y0 << 16, x1 | y1 << 16. */
GL_INLINE uint2 pack_rect(const int x0, const int y0, const int x1, const int y1) {
  return (uint2)((uint)x0 | ((uint)y0 << 16), (uint)x1 | ((uint)y1 << 16));
}
GL_INLINE int4 unpack_rect(const uint2 p) {
  return (int4)((int)(p.x & 0xffffu), (int)(p.x >> 16), (int)(p.y & 0xffffu), (int)(p.y >> 16));
}

/* The count and order passes share one division of the work: the face
   ranges' chunks of GL_COUNT_CHUNK faces, numbered across the ranges in
   order, go in stripes of stripe_chunks consecutive chunks, one stripe per
   work-group, whose work-items share its chunks (stripe_chunks_of). ranges[r]: x its
   first face, y its face count, z its first chunk (ranges in chunk order). */

/* Work-item lid's chunks of stripe s: [*begin, end) in steps of *step.
   Where a work-group's work-items run one after another (a CPU), each takes
   a run of consecutive chunks, so that the group walks its stripe in order
   (neighbouring faces share nodes: in the cache still); elsewhere they take
   chunks in turn (neighbouring work-items, neighbouring chunks). */
GL_INLINE uint stripe_chunks_of(const uint s, const uint lid, const uint n_chunks, const uint stripe_chunks,
                                uint* begin, uint* step) {
  const uint end = min(n_chunks, (s + 1) * stripe_chunks);
#ifdef GL_SERIAL_WORK_GROUPS
  const uint per = (stripe_chunks + GL_COUNT_GROUP - 1) / GL_COUNT_GROUP;
  *begin = s * stripe_chunks + lid * per;
  *step = 1;
  return min(end, *begin + per);
#else
  *begin = s * stripe_chunks + lid;
  *step = GL_COUNT_GROUP;
  return end;
#endif
}

/* The range of chunk c: the last r with ranges[r].z <= c (an empty range
   shares its z with the next, and holds no chunk). */
GL_INLINE uint chunk_range(__global const uint4* ranges, const uint n_ranges, const uint c) {
  uint lo = 0, hi = n_ranges; /* ranges[lo].z <= c, and ranges[hi].z > c where hi < n_ranges */
  while (hi - lo > 1) {
    const uint mid = (lo + hi) / 2;
    if (ranges[mid].z <= c)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

/* x / ts for x >= 0 without an integer division (four per face in the
   image were a tenth of the count pass's time on a CPU):
   floor(x * ceil(2^32 / ts) / 2^32), exact while x * ts < 2^32. The count
   pass divides sample indices by the tile side in samples (width <= 65536
   pixels, 8 samples a side, tile <= 256: x * ts < 2^30), the fill tile rows
   by its group count (both below 2^16). */
GL_INLINE ulong tile_magic(const int ts) { return (((ulong)1 << 32) + (ulong)ts - 1) / (ulong)ts; }
GL_INLINE int div_ts(const int x, const ulong magic) { return (int)(((ulong)(uint)x * magic) >> 32); }

/* The count pass's screen box and cull of face f: returns its sample
   rectangle (empty when culled) and depth bin. Scalar loads only, no
   stores: the loop over a chunk that calls it vectorizes. */
GL_INLINE IndexRect count_face(__global const GlFace* restrict faces, const uint f,
                               __global const real* restrict nodes, const GlFrame fr, const float depth_lo,
                               const float depth_scale, uint* bin, int* exists) {
  *exists = GL_META_KIND(faces[f].meta) != GL_FACE_NONE;
  /* a slot of no face reads node 0 */
  const uint v[4] = {*exists ? faces[f].v[0] : 0u, *exists ? faces[f].v[1] : 0u, *exists ? faces[f].v[2] : 0u,
                     *exists ? faces[f].v[3] : 0u};
  const FaceScreen sc = face_screen(v, nodes, fr);
  IndexRect r = face_sample_rect(&sc, fr);
  const int keep = *exists & (r.x0 <= r.x1) & face_may_cover(&sc, fr, r);
  const float bf = (face_near_depth(&sc) - depth_lo) * depth_scale;
  *bin = isfinite(bf) ? (uint)clamp(bf, 0.0f, (float)(GL_DEPTH_BINS - 1)) : 0u;
  r.x0 = keep ? r.x0 : 1;
  r.x1 = keep ? r.x1 : 0;
  return r;
}

/* Per face in the image: its tile rectangle (x0, y0, x1, y1 in tiles,
   packed; written only for the faces in the image, which the chunk masks
   name), one count per touched tile, the samples of its box inside each
   (areas: summed over a tile's faces, divided by the tile's samples, a
   tile's mean list length before the coverage test, which the renderer
   sizes its lists by; both kept per work-group in local memory up to
   GL_LOCAL_TILES tiles, then added to counts and areas with one atomic
   per tile and group), its bin of nearest depth (bins[f]) and one count
   in that bin: bin (d - depth_lo) * depth_scale of GL_DEPTH_BINS, clamped, where
   the host spans the data's depth range with the bins. The bin counts are
   kept per work-group (stripe s of S) in local memory and written out
   whole, bin_counts[b * S + s]: no atomics, and an exclusive scan of them
   gives each stripe its own run of every bin for the order pass. stats:
   [0] faces in image, [1] faces culled, [2] references; summed per
   work-group first, so the shared counters see one atomic per group, not
   per face. A work-item takes a chunk: first its boxes and culls, in a loop
   that vectorizes on a CPU when the chunk is whole, then the counts of the
   faces kept, one by one. masks[chunk]: bit c set when the chunk's face c
   is in the image (for the order pass). */
#if GL_COUNT_CHUNK > 32
#error "a chunk's faces in the image are one 32-bit mask"
#endif
#if GL_DEPTH_BINS > 65536
#error "a face's depth bin is stored in 16 bits"
#endif
/* Adds nf faces and a samples of box area to tile t: in the group's local
   counts (local_tiles), else in the global ones. */
#define TILE_ADD(t, nf, a)                       \
  do {                                           \
    if (local_tiles) {                           \
      GL_GROUP_ADD(&l_tile_faces[(t)], (nf));    \
      GL_GROUP_ADD(&l_tile_area[(t)], (a));      \
    } else {                                     \
      atomic_add(&counts[(t)], (nf));            \
      atomic_add(&areas[(t)], (a));              \
    }                                            \
  } while (0)

/* The vectorize_width hint below is for PoCL's work-group compile; clang's
   own first pass cannot apply it and would say so on every kernel build. */
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wpass-failed"
__kernel __attribute__((reqd_work_group_size(GL_COUNT_GROUP, 1, 1)))
void view_sort_count(__global const GlFace* restrict faces, __global const uint4* restrict ranges,
                     const uint n_ranges, const uint n_chunks, const uint stripe_chunks,
                     __global const real* restrict nodes, const GlFrame fr, __global uint2* restrict rects,
                     __global uint* restrict counts, __global uint* restrict stats, const float depth_lo,
                     const float depth_scale, __global ushort* restrict bins, __global uint* restrict bin_counts,
                     __global uint* restrict areas, __global uint* restrict masks) {
  /* per work-item statistics, summed by work-item 0 (no local atomics: on a
     CPU each is a locked instruction, three per face) */
  __local uint l_stats[3][GL_COUNT_GROUP];
  __local uint l_bins[GL_DEPTH_BINS];
  /* the group's tile counts and areas (GL_LOCAL_TILES): a plain or local
     increment instead of a global atomic per face and tile, which was a
     sixth of this pass's time on a CPU (the locked instruction waits for
     the stores before it, and both threads hit the same tiles) */
  __local uint l_tile_faces[GL_LOCAL_TILES], l_tile_area[GL_LOCAL_TILES];
  const uint lid = (uint)get_local_id(0), s = (uint)get_group_id(0), S = (uint)get_num_groups(0);
  const uint n_tiles = (uint)fr.tiles_x * (uint)fr.tiles_y;
  const int local_tiles = n_tiles <= GL_LOCAL_TILES;
  for (uint b = lid; b < GL_DEPTH_BINS; b += GL_COUNT_GROUP) l_bins[b] = 0;
  if (local_tiles)
    for (uint t = lid; t < n_tiles; t += GL_COUNT_GROUP) l_tile_faces[t] = l_tile_area[t] = 0;
  barrier(CLK_LOCAL_MEM_FENCE);
  uint in_image = 0, culled = 0, refs = 0;
  const int ts = fr.tile * fr.spp_side;
  const ulong ts_magic = tile_magic(ts);
  uint chunk0, step;
  const uint chunk_end = stripe_chunks_of(s, lid, n_chunks, stripe_chunks, &chunk0, &step);
  for (uint chunk = chunk0; chunk < chunk_end; chunk += step) {
    const uint4 range = ranges[chunk_range(ranges, n_ranges, chunk)];
    const uint first = (chunk - range.z) * GL_COUNT_CHUNK;
    const uint f0 = range.x + first;
    const int n = (int)min((uint)GL_COUNT_CHUNK, range.y - first);
    IndexRect rect[GL_COUNT_CHUNK]; /* sample rectangle of each face kept, else empty */
    uint bin[GL_COUNT_CHUNK];
    int exists[GL_COUNT_CHUNK];
    if (n == GL_COUNT_CHUNK) {
#pragma clang loop vectorize_width(8)
      for (int c = 0; c < GL_COUNT_CHUNK; ++c)
        rect[c] = count_face(faces, f0 + (uint)c, nodes, fr, depth_lo, depth_scale, &bin[c], &exists[c]);
    } else {
      for (int c = 0; c < n; ++c)
        rect[c] = count_face(faces, f0 + (uint)c, nodes, fr, depth_lo, depth_scale, &bin[c], &exists[c]);
    }
    /* The kept faces' tile counts, box areas and depth bins. Neighbouring
       faces of a chunk mostly fall in one tile: a run of them adds its
       counts at once. */
    int run_tile = -1;
    uint run_faces = 0, run_area = 0, kept = 0;
    for (int c = 0; c < n; ++c) {
      const IndexRect r = rect[c];
      if (r.x0 > r.x1) {
        culled += (uint)exists[c];
        continue;
      }
      in_image += 1;
      kept |= 1u << c;
      GL_GROUP_INC(&l_bins[bin[c]]);
      const int tx0 = div_ts(r.x0, ts_magic), ty0 = div_ts(r.y0, ts_magic), tx1 = div_ts(r.x1, ts_magic),
                ty1 = div_ts(r.y1, ts_magic);
      const uint f = f0 + (uint)c;
      rects[f] = pack_rect(tx0, ty0, tx1, ty1);
      bins[f] = (ushort)bin[c]; /* GL_DEPTH_BINS <= 65536 */
      refs += (uint)((tx1 - tx0 + 1) * (ty1 - ty0 + 1));
      if (tx0 == tx1 && ty0 == ty1) { /* one tile: the box lies inside it */
        const int tile = ty0 * fr.tiles_x + tx0;
        if (tile != run_tile) {
          if (run_faces) TILE_ADD(run_tile, run_faces, run_area);
          run_tile = tile;
          run_faces = run_area = 0;
        }
        ++run_faces;
        run_area += (uint)((r.x1 - r.x0 + 1) * (r.y1 - r.y0 + 1));
        continue;
      }
      for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx) {
          /* the samples of the face's box inside the tile */
          const int w = min(r.x1, tx * ts + ts - 1) - max(r.x0, tx * ts) + 1;
          const int h = min(r.y1, ty * ts + ts - 1) - max(r.y0, ty * ts) + 1;
          TILE_ADD(ty * fr.tiles_x + tx, 1u, (uint)(w * h));
        }
    }
    if (run_faces) TILE_ADD(run_tile, run_faces, run_area);
    masks[chunk] = kept;
  }
  l_stats[0][lid] = in_image;
  l_stats[1][lid] = culled;
  l_stats[2][lid] = refs;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint b = lid; b < GL_DEPTH_BINS; b += GL_COUNT_GROUP) bin_counts[b * S + s] = l_bins[b];
  if (local_tiles)
    for (uint t = lid; t < n_tiles; t += GL_COUNT_GROUP)
      if (l_tile_faces[t]) {
        atomic_add(&counts[t], l_tile_faces[t]);
        atomic_add(&areas[t], l_tile_area[t]);
      }
  if (lid == 0) {
    uint sum[3] = {0, 0, 0};
    for (uint i = 0; i < GL_COUNT_GROUP; ++i)
      for (int k = 0; k < 3; ++k) sum[k] += l_stats[k][i];
    atomic_add(&stats[0], sum[0]);
    atomic_add(&stats[1], sum[1]);
    atomic_add(&stats[2], sum[2]);
  }
}

#undef TILE_ADD
#pragma clang diagnostic pop

/* Front-to-back order of the faces in the image (thesis 5.4's coherence:
   a tile's faces in this order make each sample's crossings arrive nearly
   sorted): a counting sort by depth bin. The count pass counted per bin
   and stripe, a scan allocated (bin-major: bin b's faces of stripe s start
   at bin_offsets[b * S + s]); this pass scatters, over the count pass's
   stripes, with a local cursor per bin: no global atomic (on a CPU a
   locked instruction that waited for the scattered stores before it, 86 %
   of this kernel's time at depth ~200). The order inside a bin is that of
   the work-items' turns in a stripe (fixed where they run one after
   another, as on a CPU; else timing); the images do not depend on it
   (every sample's list is sorted by SPEC 6's total order), only the
   sorting work does. */
__kernel __attribute__((reqd_work_group_size(GL_COUNT_GROUP, 1, 1)))
void view_sort_order(__global const uint4* restrict ranges, const uint n_ranges, const uint n_chunks,
                     const uint stripe_chunks, __global const uint* restrict masks,
                     __global const uint2* restrict rects, __global const ushort* restrict bins,
                     __global const uint* restrict bin_offsets, __global uint* restrict order,
                     __global uint2* restrict order_rects) {
  __local uint l_cursor[GL_DEPTH_BINS];
  const uint lid = (uint)get_local_id(0), s = (uint)get_group_id(0), S = (uint)get_num_groups(0);
  for (uint b = lid; b < GL_DEPTH_BINS; b += GL_COUNT_GROUP) l_cursor[b] = bin_offsets[b * S + s];
  barrier(CLK_LOCAL_MEM_FENCE);
  uint chunk0, step;
  const uint chunk_end = stripe_chunks_of(s, lid, n_chunks, stripe_chunks, &chunk0, &step);
  for (uint chunk = chunk0; chunk < chunk_end; chunk += step) {
    const uint mask = masks[chunk];
    if (!mask) continue;
    const uint4 range = ranges[chunk_range(ranges, n_ranges, chunk)];
    const uint f0 = range.x + (chunk - range.z) * GL_COUNT_CHUNK;
    for (int c = 0; c < GL_COUNT_CHUNK; ++c) {
      if (!((mask >> c) & 1u)) continue;
      const uint f = f0 + (uint)c;
      const uint i = GL_GROUP_INC(&l_cursor[bins[f]]);
      order[i] = f;
      order_rects[i] = rects[f]; /* beside it, so the fill reads both in sequence */
    }
  }
}

/* Per face of the image, in front-to-back order: write its index into each
   touched tile's bucket. Work-group g of G fills the tiles of the tile rows
   ty with ty % G == g, and its work-items take the order a local-size step
   at a time behind a barrier: only faces of one step can pass each other,
   so each bucket keeps the front-to-back order up to a step (exactly, where
   a group's work-items run in turn, as on a CPU). Nothing downstream depends
   on that order for the image (the per-sample lists are sorted by a total
   order), only the sorting work does. A tile's cursor is only this group's:
   GL_GROUP_INC, a plain increment where the work-items run in turn (the
   atomic was half of this kernel's time on a CPU, waiting for the scattered
   stores before it). */
__kernel void view_sort_fill(__global const uint* order, const uint n_faces, __global const uint2* order_rects,
                             const int tiles_x, __global const uint* offsets, __global uint* cursors,
                             __global uint* refs) {
  const int g = (int)get_group_id(0), G = (int)get_num_groups(0);
  const uint W = (uint)get_local_size(0);
  const ulong g_magic = tile_magic(G); /* t.y % G without a division */
  for (uint base = 0; base < n_faces; base += W) {
    const uint i = base + (uint)get_local_id(0);
    if (i < n_faces) {
      const uint f = order[i];
      const int4 t = unpack_rect(order_rects[i]);
      const int lag = g - (t.y - div_ts(t.y, g_magic) * G); /* the first of its rows this group owns: t.y + lag, mod G */
      for (int ty = t.y + (lag < 0 ? lag + G : lag); ty <= t.w; ty += G)
        for (int tx = t.x; tx <= t.z; ++tx) {
          const int tile = ty * tiles_x + tx;
          refs[offsets[tile] + GL_GROUP_INC(&cursors[tile])] = f;
        }
    }
    barrier(CLK_GLOBAL_MEM_FENCE);
  }
}
