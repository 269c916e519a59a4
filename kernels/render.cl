/* Tile rendering (thesis 5.4-5.5): one work-group per tile, one work-item per
   pixel. Work-groups take tiles from a global atomic counter in the task
   order (largest first). A tile's faces are staged through local memory in
   chunks, with the edge setup of each triangle computed once per face per
   tile (the face/edge cache). Each sample's crossings go to its intersection
   list; the list is sorted by SPEC 6's total order and composited.

   Build options: GL_TILE (tile side), GL_SPP_SIDE (sqrt of samples per
   pixel), GL_CHUNK (faces staged at once), GL_PERSPECTIVE, GL_DOUBLE. */
#include "shared/frame.h"
#include "shared/real.h"

#define L_SIZE (GL_TILE * GL_TILE)
#define SPP (GL_SPP_SIDE * GL_SPP_SIDE)

/* One staged triangle. Edges k = 0, 1, 2 are (a,b), (b,c), (a,c) over the
   vertices in ascending global index, each evaluated with the lower index
   first so a shared edge gives the same bits in both triangles (SPEC 5).
   mul[k] orients them: inside means mul[k] * E_k > 0 (or 0 with tie bit k). */
typedef struct {
  real e0[3], e1[3], e2[3]; /* ortho: xa, ya, dx, dy split over e0..e2 + ed; persp: a, b, c */
  real ed[3];
  real z[3];                /* ortho: depth of a, b, c from the centre plane */
  real px[3], py[3];        /* perspective: camera coordinates x, y of a, b, c (z in z[]) */
  real s[3];
  real mul[3];
  gl_u32 key, meta, tie, valid;
} Tri;

typedef struct {
  real t, s;
  gl_u32 key, meta;
} Hit;

inline void sort3(uint* v, int* p) {
  /* ascending global index; p tracks the original corner */
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2 - i; ++j)
      if (v[j] > v[j + 1]) {
        uint t = v[j]; v[j] = v[j + 1]; v[j + 1] = t;
        int q = p[j]; p[j] = p[j + 1]; p[j + 1] = q;
      }
}

inline int top_left(real gx, real gy) { return gx > 0 || (gx == 0 && gy < 0); }

/* Edge function of edge k at sample (x, y); pixel units (ortho) or
   normalized image coordinates (perspective). */
inline real edge_value(__local const Tri* tr, int k, real x, real y) {
#ifdef GL_PERSPECTIVE
  return tr->e0[k] * x + tr->e1[k] * y - tr->e2[k];
#else
  /* (xa, ya) = (e0, e1), (dx, dy) = (e2, ed) */
  return tr->e2[k] * (y - tr->e1[k]) - tr->ed[k] * (x - tr->e0[k]);
#endif
}

inline void setup_tri(__local Tri* tr, const GlFace f, const int which, const uint face_index,
                      __global const real* nodes, const GlFrame fr) {
  uint v[3];
  v[0] = f.v[0];
  v[1] = f.v[which == 0 ? 1 : 2];
  v[2] = f.v[which == 0 ? 2 : 3];
  int p[3] = {0, 1, 2};
  sort3(v, p);
  real X[3], Y[3], Z[3];
  for (int c = 0; c < 3; ++c) {
    X[c] = nodes[4 * v[c]];
    Y[c] = nodes[4 * v[c] + 1];
    Z[c] = nodes[4 * v[c] + 2];
    tr->s[c] = nodes[4 * v[c] + 3];
    tr->z[c] = Z[c];
    tr->px[c] = X[c];
    tr->py[c] = Y[c];
  }
  const int ea[3] = {0, 1, 0}, eb[3] = {1, 2, 2};
  const real sgn[3] = {1, 1, -1}; /* cyclic a->b->c->a: edge (a,c) runs backwards */
  real sigma;
#ifdef GL_PERSPECTIVE
  real nx[3], ny[3], nz[3];
  for (int k = 0; k < 3; ++k) {
    const int a = ea[k], b = eb[k];
    nx[k] = Y[a] * Z[b] - Z[a] * Y[b];
    ny[k] = Z[a] * X[b] - X[a] * Z[b];
    nz[k] = X[a] * Y[b] - Y[a] * X[b];
    tr->e0[k] = nx[k] * (real)fr.persp_w;
    tr->e1[k] = ny[k] * (real)fr.persp_h;
    tr->e2[k] = nz[k];
  }
  const real det = nx[0] * X[2] + ny[0] * Y[2] + nz[0] * Z[2];
  sigma = det > 0 ? 1 : det < 0 ? -1 : 0;
#else
  for (int k = 0; k < 3; ++k) {
    const int a = ea[k], b = eb[k];
    tr->e0[k] = X[a];
    tr->e1[k] = Y[a];
    tr->e2[k] = X[b] - X[a];
    tr->ed[k] = Y[b] - Y[a];
  }
  const real area = tr->e2[0] * (Y[2] - Y[0]) - tr->ed[0] * (X[2] - X[0]);
  sigma = area > 0 ? 1 : area < 0 ? -1 : 0;
#endif
  uint tie = 0;
  for (int k = 0; k < 3; ++k) {
    tr->mul[k] = sigma * sgn[k];
#ifdef GL_PERSPECTIVE
    const real gx = tr->mul[k] * tr->e0[k], gy = tr->mul[k] * tr->e1[k];
#else
    const real gx = -tr->mul[k] * tr->ed[k], gy = tr->mul[k] * tr->e2[k];
#endif
    if (top_left(gx, gy)) tie |= 1u << k;
  }
  tr->tie = tie;
  tr->valid = sigma != 0;
  tr->key = face_index * 2u + (uint)which;
  tr->meta = (f.block & 0xffffu) | ((uint)(f.kind & 0xffff) << 16);
}

/* Sort key order of SPEC 6: t, then walls first, then face index. */
inline int hit_before(const Hit a, const Hit b) {
  if (a.t != b.t) return a.t < b.t;
  const int wa = ((a.meta >> 16) & 0xf) == GL_FACE_WALL, wb = ((b.meta >> 16) & 0xf) == GL_FACE_WALL;
  if (wa != wb) return wa;
  return a.key < b.key;
}

/* Piecewise-linear lookup; at a step the value after the step holds. */
inline float tf_scalar(__constant const float* pts, const int n, const int stride, const int comp, const float u) {
  if (u < pts[0]) return pts[comp];
  int i = 0;
  while (i + 1 < n && pts[(i + 1) * stride] <= u) ++i;
  if (i + 1 >= n) return pts[i * stride + comp];
  const float u0 = pts[i * stride], u1 = pts[(i + 1) * stride];
  const float f = (u - u0) / (u1 - u0);
  return pts[i * stride + comp] + f * (pts[(i + 1) * stride + comp] - pts[i * stride + comp]);
}

inline void tf_eval(__constant const float* color, __constant const float* opacity, const GlFrame fr,
                    const real s, real* rho, real* c) {
  float u = (float)((s - (real)fr.range0) * (real)fr.inv_range);
  u = fr.inv_range == 0 ? 0.0f : clamp(u, 0.0f, 1.0f);
  const float a = tf_scalar(opacity, fr.n_opacity, 2, 1, u);
  *rho = -log((real)1 - (real)fmin(a, 1.0f - 1e-6f)) * (real)fr.inv_unit_distance;
  c[0] = tf_scalar(color, fr.n_color, 4, 1, u);
  c[1] = tf_scalar(color, fr.n_color, 4, 2, u);
  c[2] = tf_scalar(color, fr.n_color, 4, 3, u);
}

__kernel __attribute__((reqd_work_group_size(L_SIZE, 1, 1)))
void render_tiles(__global const GlFace* faces, __global const real* nodes, const GlFrame fr,
                  const real t_center, const real pix_per_unit,
                  __global const uint* tasks, const uint task_base, const uint task_end, __global uint* next_task,
                  __global const uint* counts, __global const uint* offsets, __global const uint* refs,
                  __constant const float* tf_color, __constant const float* tf_opacity,
                  __constant const float* wall_colors,
                  __global Hit* scratch, __global float* rgba, __global float* zbuf, __global float* nbuf,
                  __global uint* tile_need, __global uint* tile_stats, __global uint* group_work) {
  __local Tri tris[2 * GL_CHUNK];
  __local uint slot;
  __local uint l_hits, l_nonempty, l_need;
  const uint lid = get_local_id(0);
  const int lx = (int)(lid % GL_TILE), ly = (int)(lid / GL_TILE);
  __global Hit* mylists = scratch + ((size_t)get_group_id(0) * L_SIZE + lid) * SPP * (size_t)fr.capacity;
  const real t0 = -t_center; /* t = 0 in list coordinates */
  uint work = 0;

  for (;;) {
    if (lid == 0) {
      slot = task_base + atomic_inc(next_task);
      l_hits = 0;
      l_nonempty = 0;
      l_need = 0;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    const uint my_slot = slot;
    if (my_slot >= task_end) break;
    const uint tile = tasks[my_slot];
    const int tx = (int)(tile % (uint)fr.tiles_x), ty = (int)(tile / (uint)fr.tiles_x);
    const int pi = tx * GL_TILE + lx, pj = ty * GL_TILE + ly;
    const int in_image = pi < fr.width && pj < fr.height;
    const uint nf = counts[tile], first = offsets[tile];
    int cnt[SPP];
    for (int q = 0; q < SPP; ++q) cnt[q] = 0;
    work += nf;

    for (uint base = 0; base < nf; base += GL_CHUNK) {
      const uint chunk = min((uint)GL_CHUNK, nf - base);
      barrier(CLK_LOCAL_MEM_FENCE);
      for (uint q = lid; q < 2 * chunk; q += L_SIZE) {
        const uint fi = refs[first + base + q / 2];
        setup_tri(&tris[q], faces[fi], (int)(q & 1), fi, nodes, fr);
      }
      barrier(CLK_LOCAL_MEM_FENCE);
      if (!in_image) continue;
      for (uint q = 0; q < 2 * chunk; ++q) {
        __local const Tri* tr = &tris[q];
        if (!tr->valid) continue;
        for (int sm = 0; sm < SPP; ++sm) {
          const real X = (real)pi + ((real)(sm % GL_SPP_SIDE) + (real)0.5) / (real)GL_SPP_SIDE;
          const real Yup = (real)fr.height - ((real)pj + ((real)(sm / GL_SPP_SIDE) + (real)0.5) / (real)GL_SPP_SIDE);
#ifdef GL_PERSPECTIVE
          const real x = X / (real)fr.width - (real)0.5, y = Yup / (real)fr.height - (real)0.5;
#else
          const real x = X, y = Yup;
#endif
          real o[3];
          int front = 1, back = 1;
          for (int k = 0; k < 3; ++k) {
            o[k] = tr->mul[k] * edge_value(tr, k, x, y);
            const int tk = (tr->tie >> k) & 1;
            front = front && (o[k] > 0 || (o[k] == 0 && tk));
            back = back && (o[k] < 0 || (o[k] == 0 && !tk));
          }
#ifndef GL_PERSPECTIVE
          back = 0;
#endif
          if (!front && !back) continue;
          if (back) {
            o[0] = -o[0];
            o[1] = -o[1];
            o[2] = -o[2];
          }
          const real sum = o[0] + o[1] + o[2];
          if (!(sum > 0)) continue;
          /* o[1] is opposite vertex a, o[2] opposite b, o[0] opposite c. */
          const real ba = o[1] / sum, bb = o[2] / sum, bc = o[0] / sum;
          Hit h;
          h.s = ba * tr->s[0] + bb * tr->s[1] + bc * tr->s[2];
#ifdef GL_PERSPECTIVE
          const real Px = ba * tr->px[0] + bb * tr->px[1] + bc * tr->px[2];
          const real Py = ba * tr->py[0] + bb * tr->py[1] + bc * tr->py[2];
          const real Pz = ba * tr->z[0] + bb * tr->z[1] + bc * tr->z[2];
          const real dx = x * (real)fr.persp_w, dy = y * (real)fr.persp_h;
          h.t = (Px * dx + Py * dy - Pz) / sqrt(dx * dx + dy * dy + (real)1);
#else
          h.t = ba * tr->z[0] + bb * tr->z[1] + bc * tr->z[2];
#endif
          h.key = tr->key;
          h.meta = tr->meta;
          const int c = cnt[sm]++;
          if (c < fr.capacity) mylists[(size_t)sm * fr.capacity + c] = h;
        }
      }
    }

    /* Composite each sample; the pixel is the mean of its samples. */
    if (in_image) {
      real acc[4] = {0, 0, 0, 0};
      real zmin = INFINITY;
      real ncross = 0;
      uint hits = 0, nonempty = 0, need = 0;
      for (int sm = 0; sm < SPP; ++sm) {
        const int n = cnt[sm];
        hits += (uint)n;
        nonempty += n > 0;
        if (n > fr.capacity) {
          need = max(need, (uint)n);
          continue;
        }
        __global Hit* list = mylists + (size_t)sm * fr.capacity;
        for (int a = 1; a < n; ++a) { /* insertion sort: lists arrive nearly ordered */
          const Hit h = list[a];
          int b = a - 1;
          while (b >= 0 && hit_before(h, list[b])) {
            list[b + 1] = list[b];
            --b;
          }
          list[b + 1] = h;
        }
        const real X = (real)pi + ((real)(sm % GL_SPP_SIDE) + (real)0.5) / (real)GL_SPP_SIDE;
        const real Yup = (real)fr.height - ((real)pj + ((real)(sm / GL_SPP_SIDE) + (real)0.5) / (real)GL_SPP_SIDE);
        real T = 1, C[3] = {0, 0, 0};
        real z = INFINITY;
        int odd = 0, stopped = 0;
        ulong parity = 0;
        real pt = 0, ps = 0, prho = 0, pc[3] = {0, 0, 0};
        for (int k = 0; k < n; ++k) {
          const Hit h = list[k];
          const uint kind = (h.meta >> 16) & 0xf, blk = h.meta & 0xffff;
          real rho = 0, c[3] = {0, 0, 0};
          if (!stopped) tf_eval(tf_color, tf_opacity, fr, h.s, &rho, c);
          if (!stopped && k > 0 && odd > 0 && h.t > t0) {
            real ts = pt, r0 = prho, c0[3] = {pc[0], pc[1], pc[2]};
            if (pt < t0) { /* clip the segment at t = 0 */
              const real fs = (t0 - pt) / (h.t - pt);
              tf_eval(tf_color, tf_opacity, fr, ps + (h.s - ps) * fs, &r0, c0);
              ts = t0;
            }
            const real len = h.t - ts;
            if (len > 0) {
              const real alpha = (real)1 - exp(-(r0 + rho) * (real)0.5 * len);
              for (int ch = 0; ch < 3; ++ch) C[ch] += T * (c0[ch] + c[ch]) * (real)0.5 * alpha;
              T *= (real)1 - alpha;
              z = fmin(z, ts);
              if ((real)1 - T >= (real)fr.termination) stopped = 1;
            }
          }
          if (!stopped && kind == GL_FACE_WALL && h.t > t0) {
            /* Shade with the triangle's unit normal: refetch its nodes. */
            const GlFace f = faces[h.key >> 1];
            const uint i0 = f.v[0], i1 = f.v[(h.key & 1) ? 2 : 1], i2 = f.v[(h.key & 1) ? 3 : 2];
            real A[3], B[3], D[3];
            for (int c3 = 0; c3 < 3; ++c3) {
              A[c3] = nodes[4 * i0 + c3];
              B[c3] = nodes[4 * i1 + c3] - A[c3];
              D[c3] = nodes[4 * i2 + c3] - A[c3];
            }
            real dir[3];
#ifdef GL_PERSPECTIVE
            const real dx = (X / (real)fr.width - (real)0.5) * (real)fr.persp_w;
            const real dy = (Yup / (real)fr.height - (real)0.5) * (real)fr.persp_h;
            const real dl = sqrt(dx * dx + dy * dy + (real)1);
            dir[0] = dx / dl; dir[1] = dy / dl; dir[2] = (real)-1 / dl;
#else
            for (int c3 = 0; c3 < 2; ++c3) { B[c3] /= pix_per_unit; D[c3] /= pix_per_unit; }
            B[2] = -B[2]; D[2] = -D[2]; /* depth back to camera z */
            dir[0] = 0; dir[1] = 0; dir[2] = -1;
#endif
            const real nx = B[1] * D[2] - B[2] * D[1], ny = B[2] * D[0] - B[0] * D[2], nz = B[0] * D[1] - B[1] * D[0];
            const real nl = sqrt(nx * nx + ny * ny + nz * nz);
            const real shade = nl > 0 ? (real)0.2 + (real)0.8 * fabs(nx * dir[0] + ny * dir[1] + nz * dir[2]) / nl : (real)0.2;
            const uint wi = h.meta >> 20;
            for (int ch = 0; ch < 3; ++ch) C[ch] += T * (real)wall_colors[3 * wi + ch] * shade;
            T = 0;
            z = fmin(z, h.t);
            stopped = 1;
          }
          if (kind == GL_FACE_EXTERNAL || kind == GL_FACE_WALL) {
            if (fr.n_blocks <= 64) {
              parity ^= (ulong)1 << blk;
              odd += ((parity >> blk) & 1) ? 1 : -1;
            } else { /* many blocks: parity of this block from the list so far */
              int before = 0;
              for (int m = 0; m < k; ++m) {
                const uint km = (list[m].meta >> 16) & 0xf;
                before ^= (km == GL_FACE_EXTERNAL || km == GL_FACE_WALL) && (list[m].meta & 0xffff) == blk;
              }
              odd += before ? -1 : 1;
            }
          }
          if (h.t > t0) ncross += 1;
          pt = h.t;
          ps = h.s;
          prho = rho;
          pc[0] = c[0];
          pc[1] = c[1];
          pc[2] = c[2];
        }
        acc[0] += C[0];
        acc[1] += C[1];
        acc[2] += C[2];
        acc[3] += (real)1 - T;
        zmin = fmin(zmin, z);
      }
      const size_t pix = (size_t)pj * fr.width + pi;
      for (int ch = 0; ch < 4; ++ch) rgba[4 * pix + ch] = (float)(acc[ch] / (real)SPP);
      zbuf[pix] = (float)(zmin + t_center);
      nbuf[pix] = (float)(ncross / (real)SPP);
      atomic_add(&l_hits, hits);
      atomic_add(&l_nonempty, nonempty);
      if (need) atomic_max(&l_need, need);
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
