/* Parallel view sort (thesis 5.3): every existing face goes into the bucket
   of each image tile its screen bounding box touches. Faces outside the image,
   or whose box holds no sample point, are culled: only sample rays count, so
   the cull loses nothing. Counting uses atomics; an exclusive prefix sum
   (scan.cl) turns counts into bucket offsets; the fill pass writes face
   references. The kernels see faces only as GlFace records in a range of the
   face list: they work the same for every face source. */
#include "shared/real.h"
#include "shared/view.h"

/* A face's four nodes as the count pass needs them, read once: image-plane
   position (perspective: projected), list depth (orthographic: from the
   centre plane; perspective: -camera z), and whether its projection is
   unbounded (a node on or across the eye plane, or not finite). */
typedef struct {
  real2 p[4];
  real depth[4];
  int whole;    /* its box is the whole image */
  int in_front; /* every node in front of the eye (always, orthographic) */
} FaceScreen;

GL_INLINE FaceScreen face_screen(const GlFace f, __global const real* nodes, const GlFrame fr) {
  FaceScreen s;
  s.whole = 0;
#ifdef GL_PERSPECTIVE
  int front = 0, back = 0;
#endif
  for (int c = 0; c < 4; ++c) {
    const uint n = f.v[c];
    real X = nodes[4 * n], Y = nodes[4 * n + 1];
    const real z = nodes[4 * n + 2];
#ifdef GL_PERSPECTIVE
    if (z < 0) ++front;
    else if (z > 0) ++back;
    else s.whole = 1;
    X = gl_project_x(X, z, fr);
    Y = gl_project_y(Y, z, fr);
    if (!isfinite(X) || !isfinite(Y)) s.whole = 1;
    s.depth[c] = -z;
#else
    s.depth[c] = z;
#endif
    s.p[c] = (real2)(X, Y);
  }
#ifdef GL_PERSPECTIVE
  /* Straddling the eye plane: its projection is unbounded. */
  if (front && back) s.whole = 1;
  s.in_front = front == 4;
#else
  s.in_front = 1;
#endif
  return s;
}

/* Sample-index rectangle of a face, inclusive, or empty (x0 > x1). */
GL_INLINE int4 face_sample_rect(const FaceScreen* s, const GlFrame fr) {
  real xmin = REAL_MAX, xmax = -REAL_MAX, ymin = REAL_MAX, ymax = -REAL_MAX;
  for (int c = 0; c < 4; ++c) {
    xmin = fmin(xmin, s->p[c].x);
    xmax = fmax(xmax, s->p[c].x);
    ymin = fmin(ymin, s->p[c].y);
    ymax = fmax(ymax, s->p[c].y);
  }
  const int q = fr.spp_side;
  const int sw = fr.width * q, sh = fr.height * q;
  if (s->whole) return (int4)(0, 0, sw - 1, sh - 1);
  real fx0, fx1, fy0, fy1;
  gl_sample_box(xmin, xmax, ymin, ymax, q, fr, &fx0, &fx1, &fy0, &fy1);
  if (fx1 < 0 || fy1 < 0 || fx0 > sw - 1 || fy0 > sh - 1 || fx0 > fx1 || fy0 > fy1) return (int4)(1, 1, 0, 0);
  return (int4)((int)fmax(fx0, (real)0), (int)fmax(fy0, (real)0), (int)fmin(fx1, (real)(sw - 1)),
                (int)fmin(fy1, (real)(sh - 1)));
}

/* Whether sample point (px, py) may lie in triangle a, b, c (image-plane
   pixels): a conservative test, which keeps every point within a small
   tolerance of an edge, so the renderer's exact test (SPEC 5, other
   arithmetic) never finds a crossing in a face culled here. */
GL_INLINE int maybe_inside(const real2 a, const real2 b, const real2 c, const real px, const real py, const real slack) {
  const real2 P[3] = {a, b, c};
  int pos = 1, neg = 1;
  for (int k = 0; k < 3; ++k) {
    const real2 p0 = P[k], p1 = P[k == 2 ? 0 : k + 1];
    const real dx = p1.x - p0.x, dy = p1.y - p0.y, qx = px - p0.x, qy = py - p0.y;
    const real e = dx * qy - dy * qx;
    /* |q| + |d| bounds the offset from either end of the edge, where the
       renderer may evaluate it from */
    const real ld = fabs(dx) + fabs(dy);
    const real tol = (real)1e-4 * ld * (fabs(qx) + fabs(qy) + ld + slack) + slack * ld;
    pos = pos && e >= -tol;
    neg = neg && e <= tol;
  }
  return pos || neg;
}

/* Whether a face with sample rectangle r may cover a sample: always when r
   holds more than GL_EXACT_CULL_SAMPLES samples, or the face's projection
   is unbounded or not wholly in front of the eye; otherwise if one of them
   may lie in one of its two triangles (v0 v1 v2, v0 v2 v3). */
GL_INLINE int face_may_cover(const FaceScreen* s, const GlFrame fr, const int4 r) {
  const int q = fr.spp_side;
  if ((r.z - r.x + 1) * (r.w - r.y + 1) > GL_EXACT_CULL_SAMPLES || s->whole || !s->in_front) return 1;
#ifdef GL_PERSPECTIVE
  /* the projection is arithmetic the renderer does not do: a wider tolerance */
  const real slack = (real)1e-5 * (real)(fr.width + fr.height);
#else
  const real slack = 0;
#endif
  for (int gy = r.y; gy <= r.w; ++gy)
    for (int gx = r.x; gx <= r.z; ++gx) {
      const real px = gl_sample_x(gx, q), py = gl_sample_y(gy, q, fr);
      if (maybe_inside(s->p[0], s->p[1], s->p[2], px, py, slack) ||
          maybe_inside(s->p[0], s->p[2], s->p[3], px, py, slack))
        return 1;
    }
  return 0;
}

/* The list depth of a face's nearest node. */
GL_INLINE float face_near_depth(const FaceScreen* s) {
  return (float)fmin(fmin(s->depth[0], s->depth[1]), fmin(s->depth[2], s->depth[3]));
}

/* A tile rectangle packed in 8 bytes (tile indices stay below 2^16): x0 | y0 << 16, x1 | y1 << 16. */
GL_INLINE uint2 pack_rect(const int4 t) {
  return (uint2)((uint)t.x | ((uint)t.y << 16), (uint)t.z | ((uint)t.w << 16));
}
GL_INLINE int4 unpack_rect(const uint2 p) {
  return (int4)((int)(p.x & 0xffffu), (int)(p.x >> 16), (int)(p.y & 0xffffu), (int)(p.y >> 16));
}

/* The count pass's work-group size (the host launches it so). */
#define GL_COUNT_GROUP 128

/* Per face: its tile rectangle (x0, y0, x1, y1 in tiles, packed; empty when culled: x0 > x1),
   one atomic count per touched tile, the samples of its box inside each
   (areas: summed over a tile's faces, divided by the tile's samples, a
   tile's mean list length before the coverage test, which the renderer
   sizes its lists by), and, for a face in the image, its bin
   of nearest depth (bins[f]) and one count in that bin: bin
   (d - depth_lo) * depth_scale of n_bins, clamped, where the host
   spans the data's depth range with the bins. stats: [0] faces in image,
   [1] faces culled, [2] references; summed per work-group in local memory
   first, so the shared counters see one atomic per group, not per face. */
__kernel __attribute__((reqd_work_group_size(GL_COUNT_GROUP, 1, 1)))
void view_sort_count(__global const GlFace* faces, const uint face_base, const uint n_faces,
                     __global const real* nodes, const GlFrame fr, __global uint2* rects, __global uint* counts,
                     __global uint* stats, const float depth_lo, const float depth_scale, const uint n_bins,
                     __global uint* bins, __global uint* bin_counts, __global uint* areas) {
  /* per work-item statistics, summed by work-item 0 (no local atomics: on a
     CPU each is a locked instruction, three per face) */
  __local uint l_stats[3][GL_COUNT_GROUP];
  uint in_image = 0, culled = 0, refs = 0;
  const uint f = face_base + get_global_id(0);
  if (f < face_base + n_faces) {
    const GlFace face = faces[f];
    int4 t = (int4)(1, 1, 0, 0);
    if (face.kind != GL_FACE_NONE) {
      const FaceScreen sc = face_screen(face, nodes, fr);
      const int4 r = face_sample_rect(&sc, fr);
      if (r.x > r.z || !face_may_cover(&sc, fr, r)) {
        culled = 1;
      } else {
        const int ts = fr.tile * fr.spp_side;
        t = (int4)(r.x / ts, r.y / ts, r.z / ts, r.w / ts);
        for (int ty = t.y; ty <= t.w; ++ty)
          for (int tx = t.x; tx <= t.z; ++tx) {
            atomic_inc(&counts[ty * fr.tiles_x + tx]);
            /* the samples of the face's box inside the tile */
            const int w = min(r.z, tx * ts + ts - 1) - max(r.x, tx * ts) + 1;
            const int h = min(r.w, ty * ts + ts - 1) - max(r.y, ty * ts) + 1;
            atomic_add(&areas[ty * fr.tiles_x + tx], (uint)(w * h));
          }
        in_image = 1;
        refs = (uint)((t.z - t.x + 1) * (t.w - t.y + 1));
        const float bf = (face_near_depth(&sc) - depth_lo) * depth_scale;
        const uint bin = isfinite(bf) ? (uint)clamp(bf, 0.0f, (float)(n_bins - 1)) : 0u;
        bins[f] = bin;
        atomic_inc(&bin_counts[bin]);
      }
    }
    rects[f] = pack_rect(t);
  }
  const uint lid = get_local_id(0);
  l_stats[0][lid] = in_image;
  l_stats[1][lid] = culled;
  l_stats[2][lid] = refs;
  barrier(CLK_LOCAL_MEM_FENCE);
  if (lid == 0) {
    uint sum[3] = {0, 0, 0};
    for (uint i = 0; i < get_local_size(0); ++i)
      for (int k = 0; k < 3; ++k) sum[k] += l_stats[k][i];
    atomic_add(&stats[0], sum[0]);
    atomic_add(&stats[1], sum[1]);
    atomic_add(&stats[2], sum[2]);
  }
}

/* Front-to-back order of the faces in the image (thesis 5.4's coherence:
   a tile's faces in this order make each sample's crossings arrive nearly
   sorted): a counting sort by depth bin. The count pass counted per bin, a
   scan allocated; this pass scatters. The order inside a bin depends on
   atomic timing; the images do not (every sample's list is sorted by
   SPEC 6's total order), only the sorting work does. */
__kernel void view_sort_order(const uint face_base, const uint n_faces, __global const uint2* rects,
                              __global const uint* bins, __global const uint* bin_offsets, __global uint* bin_cursors,
                              __global uint* order, __global uint2* order_rects) {
  const uint f = face_base + get_global_id(0);
  if (f >= face_base + n_faces) return;
  const uint2 pr = rects[f];
  const int4 t = unpack_rect(pr);
  if (t.x > t.z) return;
  const uint b = bins[f];
  const uint i = bin_offsets[b] + atomic_inc(&bin_cursors[b]);
  order[i] = f;
  order_rects[i] = pr; /* beside it, so the fill reads both in sequence */
}

/* Per face of the image, in front-to-back order: write its index into each
   touched tile's bucket. Work-group g of G fills the tiles of the tile rows
   ty with ty % G == g, and its work-items take the order a local-size step
   at a time behind a barrier: only faces of one step can pass each other,
   so each bucket keeps the front-to-back order up to a step (exactly, where
   a group's work-items run in turn, as on a CPU). Nothing downstream depends
   on that order for the image (the per-sample lists are sorted by a total
   order), only the sorting work does. */
__kernel void view_sort_fill(__global const uint* order, const uint n_faces, __global const uint2* order_rects,
                             const int tiles_x, __global const uint* offsets, __global uint* cursors,
                             __global uint* refs) {
  const int g = (int)get_group_id(0), G = (int)get_num_groups(0);
  const uint W = (uint)get_local_size(0);
  for (uint base = 0; base < n_faces; base += W) {
    const uint i = base + (uint)get_local_id(0);
    if (i < n_faces) {
      const uint f = order[i];
      const int4 t = unpack_rect(order_rects[i]);
      for (int ty = t.y + ((g - t.y % G) % G + G) % G; ty <= t.w; ty += G)
        for (int tx = t.x; tx <= t.z; ++tx) {
          const int tile = ty * tiles_x + tx;
          refs[offsets[tile] + atomic_inc(&cursors[tile])] = f;
        }
    }
    barrier(CLK_GLOBAL_MEM_FENCE);
  }
}
