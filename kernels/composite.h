/* Compositing shared by kernels/render_tiles.cl and kernels/composite.cl:
   the SPEC 6 order of intersection records, the transfer function, the two
   optical models and the per-sample compositing walk. */
#ifndef GRIDLIGHT_COMPOSITE_H
#define GRIDLIGHT_COMPOSITE_H
#include "shared/frame.h"
#include "shared/hit.h"
#include "shared/real.h"
#include "shared/view.h"

#ifndef GL_HIT_CHUNK
#define GL_HIT_CHUNK 32
#endif

/* Sort key order of SPEC 6: t, then walls and geometry first, then face index. */
GL_INLINE int hit_before(const Hit a, const Hit b) {
  if (a.t != b.t) return a.t < b.t;
  const int wa = GL_IS_SURFACE(GL_META_KIND(a.meta)), wb = GL_IS_SURFACE(GL_META_KIND(b.meta));
  if (wa != wb) return wa;
  return a.key < b.key;
}

/* Index of the piecewise-linear interval holding u: the last point with
   u_i <= u (so at a step the value after the step holds), or -1 before the
   first point. */
GL_INLINE int tf_interval(__constant const float* pts, const int n, const int stride, const float u) {
  int i = -1;
  for (int k = 0; k < n; ++k) i = pts[k * stride] <= u ? k : i;
  return i;
}

#ifndef GL_DOUBLE
/* Inlined float log and exp (PoCL's are out-of-line calls that dominated the
   compositing loop): range reduction plus polynomials, accurate to a few ulp,
   well inside SPEC's float tolerances. */
GL_INLINE float gl_log(float x) {
  /* x = m 2^e with m in [sqrt(1/2), sqrt(2)); x is positive and normal here */
  const int bits = as_int(x);
  const float m1 = as_float((bits & 0x007fffff) | 0x3f800000); /* [1, 2) */
  const int big = m1 > 1.41421356f; /* selects, not branches: loops over it vectorize */
  const int e = ((bits >> 23) & 0xff) - 127 + big;
  const float m = big ? m1 * 0.5f : m1;
  const float s = (m - 1.0f) / (m + 1.0f), s2 = s * s;
  const float p = 2.0f * s * (1.0f + s2 * (1.0f / 3.0f + s2 * (0.2f + s2 * (1.0f / 7.0f + s2 * (1.0f / 9.0f)))));
  return p + (float)e * 0.69314718f;
}
GL_INLINE float gl_exp(float x0) {
  /* Both sides computed and one selected (no branch), with x clamped so the
     unused side stays finite: the same bits as the branch would give. */
  const float x = fmax(x0, -87.0f);
  const float n = (float)(int)(x * 1.44269504f - 0.5f); /* x <= 0 here: round to nearest by truncation */
  const float r = (x - n * 0.693359375f) + n * 2.12194440e-4f;
  const float p = 1.0f + r * (1.0f + r * (0.5f + r * (1.0f / 6.0f + r * (1.0f / 24.0f + r * (1.0f / 120.0f + r * (1.0f / 720.0f))))));
  const float v = p * as_float(((int)n + 127) << 23); /* n in [-126, 0] here */
  return x0 < -87.0f ? 0.0f : v;
}
/* 1 - exp(-x) for x >= 0 without cancellation for small x. */
GL_INLINE float gl_one_minus_exp_neg(float x) {
  const float small = x * (1.0f - x * (0.5f - x * (1.0f / 6.0f - x * (1.0f / 24.0f - x * (1.0f / 120.0f - x * (1.0f / 720.0f))))));
  const float large = 1.0f - gl_exp(-x);
  return x < 0.0625f ? small : large;
}
#define GL_LOG gl_log
#define GL_ALPHA gl_one_minus_exp_neg
#else
#define GL_LOG log
#define GL_ALPHA(x) (-expm1(-(x)))
#endif

/* Averaged model lookup through the merged knot table: between two knots
   opacity and colour are both linear; a uniform index over u finds the
   interval in one step (the host sizes it so). */

/* The knot interval holding u through the uniform index (fr.tf_grid > 0);
   the next knot is read at a clamped index, so no load hangs on a branch. */
GL_INLINE int tf_grid_knot(__global const float* knots, __global const int* grid, const GlFrame fr, const float u) {
  const int i = grid[min((int)(u * (float)fr.tf_grid), fr.tf_grid - 1)];
  const int next = min(i + 1, fr.n_knots - 1);
  return (i + 1 < fr.n_knots && knots[GL_KNOT_STRIDE * next] <= u) ? i + 1 : i;
}

/* One knot of the merged table (frame.h: GL_KNOT_STRIDE floats). */
typedef struct {
  float u, a, da, r, dr, g, dg, b, db; /* u, then value and slope per unit u of opacity, red, green, blue */
} KnotVal;

/* Knot i, read at int offsets from the one table pointer (not a pointer per
   hit), so that a vectorized loop gathers with 32-bit indices. */
GL_INLINE KnotVal knot_at(__global const float* knots, const int i) {
  const int o = GL_KNOT_STRIDE * i;
  KnotVal k;
  k.u = knots[o];
  k.a = knots[o + 1];
  k.da = knots[o + 2];
  k.r = knots[o + 3];
  k.dr = knots[o + 4];
  k.g = knots[o + 5];
  k.dg = knots[o + 6];
  k.b = knots[o + 7];
  k.db = knots[o + 8];
  return k;
}

/* c where m, else k, field by field (selects a loop over hits vectorizes;
   a select of the whole struct became a select of its address). */
GL_INLINE KnotVal knot_pick(const int m, const KnotVal c, const KnotVal k) {
  KnotVal v;
  v.u = m ? c.u : k.u;
  v.a = m ? c.a : k.a;
  v.da = m ? c.da : k.da;
  v.r = m ? c.r : k.r;
  v.dr = m ? c.dr : k.dr;
  v.g = m ? c.g : k.g;
  v.dg = m ? c.dg : k.dg;
  v.b = m ? c.b : k.b;
  v.db = m ? c.db : k.db;
  return v;
}

/* The averaged model's values at u in the interval from knot k: rho (from
   the opacity, capped) and colour; 0 where s is not finite. */
GL_INLINE void tf_knot_values(const GlFrame fr, const real s, const int finite, const float u, const KnotVal k,
                              real* rho, real* r, real* g, real* b) {
#ifdef GL_EXPERIMENT_FLAT_TF /* diagnostics: no lookup, rho = s x the flag's value */
  *rho = s * (real)GL_EXPERIMENT_FLAT_TF; *r = s; *g = s; *b = s; return;
#endif
  const float du = u - k.u;
  const float a = k.a + du * k.da;
  const real rr = -GL_LOG((real)1 - (real)fmin(a, 1.0f - (float)GL_OPACITY_CAP_GAP)) * (real)fr.inv_unit_distance;
  *rho = finite ? rr : (real)0;
  *r = finite ? (real)(k.r + du * k.dr) : (real)0;
  *g = finite ? (real)(k.g + du * k.dg) : (real)0;
  *b = finite ? (real)(k.b + du * k.db) : (real)0;
}

GL_INLINE float tf_u(const GlFrame fr, const real s, const int finite) {
  const float u = (float)((s - (real)fr.range0) * (real)fr.inv_range);
  return (fr.inv_range == 0 || !finite) ? 0.0f : clamp(u, 0.0f, 1.0f);
}

GL_INLINE void tf_fast(__global const float* knots, __global const int* grid, const GlFrame fr, const real s, real* rho,
                       real* r, real* g, real* b) {
  const int finite = fabs(s) <= (real)REAL_MAX; /* false for NaN and Inf */
  const float u = tf_u(fr, s, finite);
  int i;
  if (fr.tf_grid > 0) {
    i = tf_grid_knot(knots, grid, fr, u);
  } else {
    i = 0;
    for (int k = 1; k < fr.n_knots; ++k) i = knots[GL_KNOT_STRIDE * k] <= u ? k : i;
  }
  tf_knot_values(fr, s, finite, u, knot_at(knots, i), rho, r, g, b);
}

/* tf_fast with the uniform index (fr.tf_grid > 0): no branch, so a loop
   over a chunk of hits vectorizes; the same bits as tf_fast. */
GL_INLINE void tf_fast_grid(__global const float* knots, __global const int* grid, const GlFrame fr, const real s,
                            real* rho, real* r, real* g, real* b) {
  const int finite = fabs(s) <= (real)REAL_MAX;
  const float u = tf_u(fr, s, finite);
  tf_knot_values(fr, s, finite, u, knot_at(knots, tf_grid_knot(knots, grid, fr, u)), rho, r, g, b);
}

/* tf_fast for a table of at most GL_TF_SELECT_KNOTS knots (the host pads a
   shorter one with knots at u = 2, above every u): the knot with the last
   u_k <= u found by compares and its fields taken by selects, from values
   the same for every hit, instead of gathered per hit (a throwaway C loop
   of the gathered lookup took ~20 cycles a hit on the machine bench/
   measures); a loop over hits of this vectorizes into compares and blends.
   The same knot, so the same bits. */
GL_INLINE void tf_fast_select(__global const float* knots, const GlFrame fr, const real s, real* rho, real* r,
                              real* g, real* b) {
  const int finite = fabs(s) <= (real)REAL_MAX;
  const float u = tf_u(fr, s, finite);
  KnotVal kv = knot_at(knots, 0);
#pragma unroll
  for (int k = 1; k < GL_TF_SELECT_KNOTS; ++k) kv = knot_pick(knots[GL_KNOT_STRIDE * k] <= u, knot_at(knots, k), kv);
  tf_knot_values(fr, s, finite, u, kv, rho, r, g, b);
}

/* ---- The "exact" optical model (SPEC 6) ----
   Along a segment s, and so u, is linear in t. The segment is split where u
   crosses a transfer-function point (or 0, 1, or the opacity cap of frame.h),
   so that on each piece a(u) and c(u) are linear in t. On a piece, with
   g = 1 - a linear, the optical depth has the closed form
   tau = l * mean(-ln g) / unit_distance. The colour integral
   int c rho T dt is taken by Gauss-Legendre over sub-intervals of optical
   depth at most 1/2, directly for thin pieces and, for thicker ones, after
   integration by parts: c0 - c1 T(l) + c' int T dt. */

/* Mean of -ln g over g linear from g0 to g1, both > 0. */
GL_INLINE real mean_neg_log(const real g0, const real g1) {
  const real gm = (g0 + g1) * (real)0.5, e = (g1 - g0) * (real)0.5 / gm;
  if (fabs(e) < (real)0.1) {
    const real e2 = e * e;
    return -GL_LOG(gm) + e2 * ((real)(1.0 / 6.0) + e2 * ((real)(1.0 / 20.0) + e2 * (real)(1.0 / 42.0)));
  }
  return -((g1 * GL_LOG(g1) - g1) - (g0 * GL_LOG(g0) - g0)) / (g1 - g0);
}

#ifndef GL_DOUBLE
#define GL_EXP gl_exp
#else
#define GL_EXP exp
#endif

/* Value of a table (opacity: stride 2, comp 1; colour: stride 4, comp 1..3)
   at u, within the interval `iv` (the one holding the piece's midpoint). */
GL_INLINE real tf_lin(__constant const float* pts, const int n, const int stride, const int comp, const int iv,
                   const real u) {
  if (iv < 0) return (real)pts[comp];
  if (iv + 1 >= n) return (real)pts[iv * stride + comp];
  const real u0 = (real)pts[iv * stride], u1 = (real)pts[(iv + 1) * stride];
  const real v0 = (real)pts[iv * stride + comp], v1 = (real)pts[(iv + 1) * stride + comp];
  return v0 + (u - u0) / (u1 - u0) * (v1 - v0);
}

GL_INLINE void gl_nodes(const int q, const int i, real* x, real* w) {
  /* Gauss-Legendre nodes on [0, 1] and weights summing to 1 */
  if (q <= 2) {
    const real a = (real)0.5773502691896258;
    *x = (real)0.5 * ((real)1 + (i == 0 ? -a : a));
    *w = (real)0.5;
  } else if (q <= 4) {
    const real xs[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
    const real ws[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
    *x = (real)0.5 * ((real)1 + xs[i]);
    *w = (real)0.5 * ws[i];
  } else {
    const real xs[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                        0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
    const real ws[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                        0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    *x = (real)0.5 * ((real)1 + xs[i]);
    *w = (real)0.5 * ws[i];
  }
}

GL_INLINE void segment_exact(__constant const float* tf_color, __constant const float* tf_opacity, const GlFrame fr,
                          const real sa, const real sb, const real len, real* col, real* T_out) {
  const real r0 = (real)fr.range0, ir = (real)fr.inv_range;
  const real ua = ir == 0 ? (real)0 : (sa - r0) * ir, ub = ir == 0 ? (real)0 : (sb - r0) * ir;
  const real du = ub - ua;
  const real amax = (real)1 - (real)GL_OPACITY_CAP_GAP;
  const real inv_ud = (real)fr.inv_unit_distance;
  const int q = fr.quadrature <= 2 ? 2 : fr.quadrature <= 4 ? 4 : 8;
  col[0] = col[1] = col[2] = 0;
  if (!isfinite(sa) || !isfinite(sb)) { /* non-finite scalars are transparent */
    *T_out = 1;
    return;
  }
  real T = 1, f_prev = 0;
  for (int guard = 0; guard < 4 * GL_MAX_TF_POINTS + 8 && f_prev < (real)1; ++guard) {
    /* next breakpoint along the segment */
    real f_next = 1;
    if (du != 0) {
      for (int k = -2; k < fr.n_color + 2 * fr.n_opacity; ++k) {
        real p;
        if (k == -2) p = 0;
        else if (k == -1) p = 1;
        else if (k < fr.n_color) p = (real)tf_color[4 * k];
        else if (k < fr.n_color + fr.n_opacity) p = (real)tf_opacity[2 * (k - fr.n_color)];
        else { /* where a crosses the cap inside opacity interval m */
          const int m = k - fr.n_color - fr.n_opacity;
          if (m + 1 >= fr.n_opacity) continue;
          const real a0 = (real)tf_opacity[2 * m + 1], a1 = (real)tf_opacity[2 * m + 3];
          const real u0 = (real)tf_opacity[2 * m], u1 = (real)tf_opacity[2 * m + 2];
          if (!((a0 < amax) != (a1 < amax)) || u1 == u0) continue;
          p = u0 + (amax - a0) / (a1 - a0) * (u1 - u0);
        }
        const real f = (p - ua) / du;
        if (f > f_prev && f < f_next) f_next = f;
      }
    }
    const real l = len * (f_next - f_prev);
    if (l > 0) {
      const real um = clamp(ua + du * (f_prev + f_next) * (real)0.5, (real)0, (real)1);
      const int io = tf_interval(tf_opacity, fr.n_opacity, 2, (float)um);
      const int ic = tf_interval(tf_color, fr.n_color, 4, (float)um);
      const real u_0 = clamp(ua + du * f_prev, (real)0, (real)1), u_1 = clamp(ua + du * f_next, (real)0, (real)1);
      const real g0 = (real)1 - fmin(tf_lin(tf_opacity, fr.n_opacity, 2, 1, io, u_0), amax);
      const real g1 = (real)1 - fmin(tf_lin(tf_opacity, fr.n_opacity, 2, 1, io, u_1), amax);
      real c0[3], c1[3];
      for (int ch = 0; ch < 3; ++ch) {
        c0[ch] = tf_lin(tf_color, fr.n_color, 4, ch + 1, ic, u_0);
        c1[ch] = tf_lin(tf_color, fr.n_color, 4, ch + 1, ic, u_1);
      }
      const real tau = l * mean_neg_log(g0, g1) * inv_ud;
      const real Tp = GL_EXP(-tau);
      const int m = (int)clamp(ceil(tau / (real)0.5), (real)1, (real)64);
      /* thin pieces: int c rho T directly; thicker ones by parts,
         c0 - c1 T(l) + (c1 - c0)/l int T (no cancellation either way) */
      const int thin = tau <= (real)0.05;
      real piece[3] = {0, 0, 0}, iT = 0;
      for (int sub = 0; sub < m; ++sub)
        for (int i = 0; i < q; ++i) {
          real x, w;
          gl_nodes(q, i, &x, &w);
          const real f = ((real)sub + x) / (real)m;
          const real g = g0 + (g1 - g0) * f;
          const real Tx = GL_EXP(-l * f * mean_neg_log(g0, g) * inv_ud);
          if (thin) {
            const real wt = w * l / (real)m * (-GL_LOG(g) * inv_ud) * Tx;
            for (int ch = 0; ch < 3; ++ch) piece[ch] += wt * (c0[ch] + (c1[ch] - c0[ch]) * f);
          } else {
            iT += w / (real)m * Tx;
          }
        }
      if (!thin)
        for (int ch = 0; ch < 3; ++ch) piece[ch] = c0[ch] - c1[ch] * Tp + (c1[ch] - c0[ch]) * iT;
      for (int ch = 0; ch < 3; ++ch) col[ch] += T * piece[ch];
      T *= Tp;
    }
    f_prev = f_next;
  }
  *T_out = T;
}

/* ---- The "preintegrated" model (docs/SPEC_NOTES.md) ----
   With u linear along a segment from ua to ub, its optical depth is
   tau = L (R(ub) - R(ua)) / (ub - ua), R(u) the integral of rho over [0, u];
   its colour is (c_bar - dc/2) alpha + dc (alpha / tau - T), with the
   opacity-weighted mean colour c_bar = (K(ub) - K(ua)) / (R(ub) - R(ua)),
   K the integral of c rho, and dc = c(ub) - c(ua): exact for tau and for
   c_bar, so splitting a segment changes the result only at third order.
   R and K come from the host's table (cubic Hermite between its points,
   the derivatives rho and c rho exact there); beyond u in [0, 1] rho and c
   are constant, so R and K continue linearly. Segments with |ub - ua| under
   GL_PREINT_MIN_DU use the trapezoid on rho instead (the difference would
   cancel). */
#define GL_PREINT_MIN_DU 1e-4

/* Table values at a group of GL_PRE_GROUP hits: rows of four (R and K, c
   and rho) for the loops per hit, and arrays for the loops over the group,
   which vectorize eight wide. Slot 0 holds the hit before the group, slot
   q + 1 hit q, the last two a clipped segment's ends. 16 hits a group (two
   vectors) ran 14 % faster than 8 (TF-only; 32 no faster than 16): the
   per-group work is paid half as often. Groups stay small: every work-item
   of a tile (up to 1024) has its own copy on PoCL's thread stack, and 32 a
   group overflowed it in double precision with 32 x 32 tiles (so did 32 a
   group with 64-hit chunks in float). Double precision keeps 8 a group,
   which leaves it the margin it had; it is not the fast path. */
#ifndef GL_PRE_GROUP
#ifdef GL_DOUBLE
#define GL_PRE_GROUP 8
#else
#define GL_PRE_GROUP 16
#endif
#endif
#if GL_HIT_CHUNK % GL_PRE_GROUP != 0
#error "GL_HIT_CHUNK must be a multiple of GL_PRE_GROUP: a group's loops read all of its slots"
#endif
#define GL_PRE_SLOTS (GL_PRE_GROUP + 3)
typedef struct {
  real hi[GL_PRE_SLOTS][4], lo[GL_PRE_SLOTS][4]; /* R and K (r, g, b) at u, as hi + lo */
  real rc[GL_PRE_SLOTS][4];                      /* c (r, g, b) and rho at u: the table's last four floats */
  real Rhi[GL_PRE_SLOTS], Rlo[GL_PRE_SLOTS], rho[GL_PRE_SLOTS]; /* R and rho again, one array each: the
                                                                loops over segments read them eight wide */
  real u[GL_PRE_SLOTS];
  int fin[GL_PRE_SLOTS];
} PreChunk;

/* Where value s falls in the table: the cell e, the position f in it, the
   cubic Hermite weights h01, h10, h11 at f, and ext = u - clamp(u, 0, 1);
   u (0 for a non-finite s) and fin go to slot q of v. Branch-free, so the
   loop over a group that calls it vectorizes eight wide. */
typedef struct {
  real f[GL_PRE_GROUP], h01[GL_PRE_GROUP], h10[GL_PRE_GROUP], h11[GL_PRE_GROUP], ext[GL_PRE_GROUP];
  int e[GL_PRE_GROUP];
} PreCoords;

GL_INLINE void preint_coords(const GlFrame fr, const real s, PreCoords* pc, const int i, PreChunk* v, const int q) {
  const int fin = fabs(s) <= (real)REAL_MAX;
  real u = fr.inv_range == 0 ? (real)0 : (s - (real)fr.range0) * (real)fr.inv_range;
  u = fin ? u : (real)0;
  const real uc = clamp(u, (real)0, (real)1);
  const real x = uc * (real)GL_PREINT_CELLS;
  const int e = min((int)x, GL_PREINT_CELLS - 1);
  const real f = x - (real)e, f2 = f * f, f3 = f2 * f;
  pc->e[i] = e;
  pc->f[i] = f;
  pc->h01[i] = (real)3 * f2 - (real)2 * f3;
  pc->h10[i] = f3 - (real)2 * f2 + f;
  pc->h11[i] = f3 - f2;
  pc->ext[i] = u - uc;
  v->u[q] = u;
  v->fin[q] = fin;
}

/* The table values at entry i of pc into slot q of v: four wide per row. */
GL_INLINE void preint_rows(__global const float* tab, const PreCoords* pc, const int i, PreChunk* v, const int q) {
  const real f = pc->f[i], h01 = pc->h01[i], h10 = pc->h10[i], h11 = pc->h11[i], ext = pc->ext[i];
  const real h = (real)1 / (real)GL_PREINT_CELLS;
  __global const float* p0 = tab + GL_PREINT_STRIDE * pc->e[i];
  __global const float* p1 = p0 + GL_PREINT_STRIDE;
  for (int ch = 0; ch < 4; ++ch) {
    const real hi0 = (real)p0[ch], hi1 = (real)p1[ch], lo0 = (real)p0[4 + ch], lo1 = (real)p1[4 + ch];
    const real d0 = (real)p0[8 + ch], d1 = (real)p1[8 + ch];
    const real D = (hi1 - hi0) + (lo1 - lo0);
    v->hi[q][ch] = hi0;
    v->lo[q][ch] = lo0 + (h01 * D + h * (h10 * d0 + h11 * d1)) + ext * (ext < 0 ? d0 : d1);
  }
  for (int c4 = 0; c4 < 4; ++c4) v->rc[q][c4] = (real)p0[12 + c4] + f * ((real)p1[12 + c4] - (real)p0[12 + c4]);
  v->Rhi[q] = v->hi[q][0];
  v->Rlo[q] = v->lo[q][0];
  v->rho[q] = v->rc[q][3];
}

/* One value's table values, into slot q of v. */
GL_INLINE void preint_value(__global const float* tab, const GlFrame fr, const real s, PreChunk* v, const int q) {
  PreCoords pc;
  preint_coords(fr, s, &pc, 0, v, q);
  preint_rows(tab, &pc, 0, v, q);
}

/* A segment from slot a to slot b in four steps, each its own loop over a
   group: its optical depth, alpha = 1 - exp(-tau), the weights of its
   colour (these three vectorize eight wide, over all the slots of the
   group: no scalar remainder), then alpha and colour per segment.
   preint_span: the segment's extent in u and in R, and whether it is long
   enough in u for the divided form (else the trapezoid on rho). */
GL_INLINE int preint_span(const PreChunk* v, const int a, const int b, real* du, real* dR) {
  *du = v->u[b] - v->u[a];
  *dR = (v->Rhi[b] - v->Rhi[a]) + (v->Rlo[b] - v->Rlo[a]);
  return fabs(*du) > (real)GL_PREINT_MIN_DU;
}

GL_INLINE real preint_tau(const PreChunk* v, const int a, const int b, const real len) {
  real du, dR;
  const int diff = preint_span(v, a, b, &du, &dR);
  const real tau = diff ? len * dR / du : len * (v->rho[a] + v->rho[b]) * (real)0.5;
  return fmax(tau, (real)0);
}

/* What a segment's colour needs besides its ends' values, from its optical
   depth tau and alpha al: one loop over a group, which vectorizes eight wide
   (its two divisions included), then the channels per segment. */
typedef struct {
  real fo[GL_PRE_GROUP], inv_dR[GL_PRE_GROUP];
  int weighted[GL_PRE_GROUP], ok[GL_PRE_GROUP];
} PreWeights;

GL_INLINE void preint_weights(const PreChunk* v, const int a, const int b, const real tau, const real al,
                              PreWeights* w, const int i) {
  real du, dR;
  const int diff = preint_span(v, a, b, &du, &dR);
  const real T = (real)1 - al;
  /* alpha / tau - T, by its series for small tau */
  w->fo[i] = tau < (real)0.05
                 ? tau * ((real)0.5 - tau * ((real)(1.0 / 3.0) - tau * ((real)0.125 - tau * ((real)(1.0 / 30.0) - tau * (real)(1.0 / 144.0)))))
                 : al / fmax(tau, (real)0.05) - T;
  w->ok[i] = v->fin[a] && v->fin[b];
  const int weighted = diff && dR != 0;
  w->weighted[i] = weighted;
  w->inv_dR[i] = (real)1 / (weighted ? dR : (real)1); /* one division for the three channels */
}

GL_INLINE void preint_colour(const PreChunk* v, const int a, const int b, const real al, const PreWeights* w,
                             const int i, real* alpha, real* c0, real* c1, real* c2) {
  const real fo = w->fo[i], inv_dR = w->inv_dR[i];
  const int weighted = w->weighted[i], ok = w->ok[i];
  real col[3];
  for (int ch = 0; ch < 3; ++ch) {
    const real dK = (v->hi[b][1 + ch] - v->hi[a][1 + ch]) + (v->lo[b][1 + ch] - v->lo[a][1 + ch]);
    const real mean = (real)0.5 * (v->rc[a][ch] + v->rc[b][ch]);
    const real cbar = weighted ? clamp(dK * inv_dR, (real)0, (real)1) : mean;
    const real dc = v->rc[b][ch] - v->rc[a][ch];
    col[ch] = ok ? (cbar - (real)0.5 * dc) * al + dc * fo : (real)0;
  }
  *c0 = col[0];
  *c1 = col[1];
  *c2 = col[2];
  *alpha = ok ? al : (real)0;
}

/* alpha and premultiplied colour of the segment from slot a to slot b, length len. */
GL_INLINE void preint_segment(const PreChunk* v, const int a, const int b, const real len, real* alpha, real* c0,
                              real* c1, real* c2) {
  const real tau = preint_tau(v, a, b, len), al = GL_ALPHA(tau);
  PreWeights w;
  preint_weights(v, a, b, tau, al, &w, 0);
  preint_colour(v, a, b, al, &w, 0, alpha, c0, c1, c2);
}

/* Everything the compositing walk reads besides the sample's list. */
typedef struct {
  GlFrame fr;
  real t_center;     /* list t of the view's centre plane: t = 0 of SPEC 4 sits at -t_center */
  real pix_per_unit; /* orthographic: image-plane pixels per scene unit */
  __global const GlFace* faces;
  __global const real* nodes; /* transformed nodes (transform.cl) */
  __constant const float* tf_color;
  __constant const float* tf_opacity;
  __constant const float* wall_colors;
  __global const float* knots;
  __global const int* knot_grid;
  real known_shade; /* GL_KNOWN_SHADE: the sample's first wall's shade (merge_lists.cl) */
} CompositeArgs;

GL_INLINE CompositeArgs composite_args(const GlFrame fr, const real t_center, const real pix_per_unit,
                                      __global const GlFace* faces, __global const real* nodes,
                                      __constant const float* tf_color, __constant const float* tf_opacity,
                                      __constant const float* wall_colors, __global const float* knots,
                                      __global const int* knot_grid) {
  CompositeArgs a;
  a.fr = fr;
  a.t_center = t_center;
  a.pix_per_unit = pix_per_unit;
  a.faces = faces;
  a.nodes = nodes;
  a.tf_color = tf_color;
  a.tf_opacity = tf_opacity;
  a.wall_colors = wall_colors;
  a.knots = knots;
  a.knot_grid = knot_grid;
  a.known_shade = 0;
  return a;
}

/* One sample's result: premultiplied colour, transmittance, Z (list t of the
   first contribution) and the crossings with t > 0. */
typedef struct {
  real C[3];
  real T, z, ncross;
} SampleResult;

/* Shading of wall crossing h seen from sample (X, Yup): 0.2 + 0.8 |n . d|
   with the triangle's unit normal n (SPEC 6). */
GL_INLINE real wall_shade(const Hit h, const CompositeArgs* a, const real X, const real Yup) {
#ifdef GL_KNOWN_SHADE
  /* Merged lists of a render in batches: the faces are no longer on the
     device, and the merge kept the shade of the one wall that ends the ray. */
  return a->known_shade;
#endif
  const GlFace f = a->faces[GL_KEY_FACE(h.key)];
  const int second = GL_KEY_TRIANGLE(h.key);
  const uint i0 = f.v[0], i1 = f.v[second ? 2 : 1], i2 = f.v[second ? 3 : 2];
  real A[3], B[3], D[3];
  for (int c3 = 0; c3 < 3; ++c3) {
    A[c3] = a->nodes[4 * i0 + c3];
    B[c3] = a->nodes[4 * i1 + c3] - A[c3];
    D[c3] = a->nodes[4 * i2 + c3] - A[c3];
  }
  real dir[3];
#ifdef GL_PERSPECTIVE
  const real dx = gl_ray_dx(X, a->fr), dy = gl_ray_dy(Yup, a->fr);
  const real dl = sqrt(dx * dx + dy * dy + (real)1);
  dir[0] = dx / dl; dir[1] = dy / dl; dir[2] = (real)-1 / dl;
#else
  for (int c3 = 0; c3 < 2; ++c3) { B[c3] /= a->pix_per_unit; D[c3] /= a->pix_per_unit; }
  B[2] = -B[2]; D[2] = -D[2]; /* depth back to camera z */
  dir[0] = 0; dir[1] = 0; dir[2] = -1;
#endif
  const real nx = B[1] * D[2] - B[2] * D[1], ny = B[2] * D[0] - B[0] * D[2], nz = B[0] * D[1] - B[1] * D[0];
  const real nl = sqrt(nx * nx + ny * ny + nz * nz);
  return nl > 0 ? (real)0.2 + (real)0.8 * fabs(nx * dir[0] + ny * dir[1] + nz * dir[2]) / nl : (real)0.2;
}

/* SPEC 6 parity: each block's count of external (and wall) faces crossed so
   far; the ray is inside the volume while any block's count is odd. Up to 64
   blocks keep one bit each; beyond that a block's parity is recounted from
   the list so far. */
typedef struct {
  ulong bits;
  int odd; /* blocks with an odd count */
} Parity;

GL_INLINE void parity_cross(Parity* p, const Hit h, __global const Hit* list, const int k, const int n_blocks) {
  const uint kind = GL_META_KIND(h.meta), blk = GL_META_BLOCK(h.meta);
  if (kind != GL_FACE_EXTERNAL && kind != GL_FACE_WALL) return;
  if (n_blocks <= 64) {
    p->bits ^= (ulong)1 << blk;
    p->odd += ((p->bits >> blk) & 1) ? 1 : -1;
  } else {
    int before = 0;
    for (int m = 0; m < k; ++m) {
      const uint km = GL_META_KIND(list[m].meta);
      before ^= (km == GL_FACE_EXTERNAL || km == GL_FACE_WALL) && GL_META_BLOCK(list[m].meta) == blk;
    }
    p->odd += before ? -1 : 1;
  }
}

/* A chunk of a list read from global memory once, with (averaged model) the
   transfer function and segment alphas computed in loops without branches
   that vectorize; the walk then only accumulates. Hit q's t and rho are at
   GL_CH_LEAD + q (CH_T, CH_RHO), with the hit before the chunk at q = -1, so
   that the segment ending at every hit, the chunk's first included, comes
   from one loop over whole groups of 8 whose loads stay aligned to the
   vector width. */
#define GL_CH_LEAD 8
typedef struct {
  real t[GL_CH_LEAD + GL_HIT_CHUNK], s[GL_HIT_CHUNK];
  gl_u32 key[GL_HIT_CHUNK], meta[GL_HIT_CHUNK];
  real rho[GL_CH_LEAD + GL_HIT_CHUNK], r[GL_HIT_CHUNK], g[GL_HIT_CHUNK], b[GL_HIT_CHUNK], alpha[GL_HIT_CHUNK];
} HitChunk;
#define CH_T(ch, q) ((ch)->t[GL_CH_LEAD + (q)])
#define CH_RHO(ch, q) ((ch)->rho[GL_CH_LEAD + (q)])

/* Loads list[k .. k + cnt) into ch; with_tf: also rho, colour and the alpha
   of the segment ending at each hit (the first starts at prev_t, prev_rho). */
GL_INLINE void load_chunk(HitChunk* ch, __global const Hit* list, const int k, const int cnt, const int with_tf,
                          const CompositeArgs* a, const real prev_t, const real prev_rho, PreChunk* pre) {
  CH_T(ch, -1) = prev_t;
  CH_RHO(ch, -1) = prev_rho;
  for (int q = 0; q < cnt; ++q) {
    const Hit hq = list[k + q];
    CH_T(ch, q) = hq.t;
    ch->s[q] = hq.s;
    ch->key[q] = hq.key;
    ch->meta[q] = hq.meta;
  }
  if (!with_tf) return;
  if (a->fr.optical_model == GL_MODEL_PREINTEGRATED) {
    /* pre: slot 0 holds the hit before this chunk; on return, its last hit. */
    __global const float* tab = a->knots + GL_KNOT_STRIDE * a->fr.n_knots;
    /* r, g, b: the premultiplied colour of the segment ending at each hit */
    for (int g0 = 0; g0 < cnt; g0 += GL_PRE_GROUP) {
      const int gn = min(GL_PRE_GROUP, cnt - g0);
      /* the loops over all GL_PRE_GROUP slots also compute slots past the
         chunk's hits, from stale values; nothing reads their results */
      PreCoords pc;
      for (int q = 0; q < GL_PRE_GROUP; ++q) preint_coords(a->fr, ch->s[g0 + q], &pc, q, pre, q + 1);
      for (int q = 0; q < gn; ++q) preint_rows(tab, &pc, q, pre, q + 1);
      real tau[GL_PRE_GROUP], al[GL_PRE_GROUP];
      for (int q = 0; q < GL_PRE_GROUP; ++q) tau[q] = preint_tau(pre, q, q + 1, CH_T(ch, g0 + q) - CH_T(ch, g0 + q - 1));
      for (int q = 0; q < GL_PRE_GROUP; ++q) al[q] = GL_ALPHA(tau[q]);
      PreWeights w;
      for (int q = 0; q < GL_PRE_GROUP; ++q) preint_weights(pre, q, q + 1, tau[q], al[q], &w, q);
      for (int q = 0; q < gn; ++q)
        preint_colour(pre, q, q + 1, al[q], &w, q, &ch->alpha[g0 + q], &ch->r[g0 + q], &ch->g[g0 + q], &ch->b[g0 + q]);
      for (int c4 = 0; c4 < 4; ++c4) {
        pre->hi[0][c4] = pre->hi[gn][c4];
        pre->lo[0][c4] = pre->lo[gn][c4];
        pre->rc[0][c4] = pre->rc[gn][c4];
      }
      pre->Rhi[0] = pre->Rhi[gn];
      pre->Rlo[0] = pre->Rlo[gn];
      pre->rho[0] = pre->rho[gn];
      pre->u[0] = pre->u[gn];
      pre->fin[0] = pre->fin[gn];
    }
    return;
  }
  /* Averaged: the loops below run over whole groups of 8 (no scalar
     remainder); slots cnt .. cnt8 - 1 repeat the last hit, a segment of
     length 0, so that they compute on defined values, not on whatever an
     earlier chunk left (nothing reads their results; without this the
     render measured 3-5 % slower in a slow phase, the TF-only no slower) */
  const int cnt8 = (cnt + 7) & ~7;
  for (int q = cnt; q < cnt8; ++q) {
    CH_T(ch, q) = CH_T(ch, cnt - 1);
    CH_RHO(ch, q) = 0;
    ch->s[q] = ch->s[cnt - 1];
  }
#ifndef GL_EXPERIMENT_SCALAR_TF
  if (a->fr.n_knots <= GL_TF_SELECT_KNOTS) {
    /* whole groups of 8 (the vector width), so no hit falls to a scalar
       remainder; nothing reads the results past cnt */
    for (int q = 0; q < cnt8; ++q)
      tf_fast_select(a->knots, a->fr, ch->s[q], &CH_RHO(ch, q), &ch->r[q], &ch->g[q], &ch->b[q]);
  } else if (a->fr.tf_grid > 0) {
    for (int q = 0; q < cnt; ++q)
      tf_fast_grid(a->knots, a->knot_grid, a->fr, ch->s[q], &CH_RHO(ch, q), &ch->r[q], &ch->g[q], &ch->b[q]);
  } else
#endif
    for (int q = 0; q < cnt; ++q)
      tf_fast(a->knots, a->knot_grid, a->fr, ch->s[q], &CH_RHO(ch, q), &ch->r[q], &ch->g[q], &ch->b[q]);
  /* the segment ending at each hit (the first starts at the hit before the
     chunk) in one loop over whole groups of 8 that vectorizes; it ran from
     q = 1 to cnt, so short lists took most of their exps in its scalar
     remainder */
  for (int q = 0; q < cnt8; ++q)
    ch->alpha[q] = GL_ALPHA((CH_RHO(ch, q - 1) + CH_RHO(ch, q)) * (real)0.5 * (CH_T(ch, q) - CH_T(ch, q - 1)));
}

/* The walk of a plain chunk (composite_sample): what it carries from hit to
   hit. */
typedef struct {
  real T, C[3], z;
  real pc0, pc1, pc2; /* averaged: the previous hit's colour */
  Parity parity;
} PlainWalk;

/* Walks a plain chunk's cnt hits, in locals of its own loop (in the
   walk's, PoCL kept T, z and the parity on the stack); returns the hit the
   ray stopped at, or cnt. Per hit: the segment ending at it counts when it
   is inside (parity before the hit) and of length > 0; one that does not
   adds alpha 0 and colour 0, which leave C and T as they were (both finite
   and >= 0), as where the general walk skips it; then the hit's parity (no
   walls here: only external faces flip it). Called with `averaged` a
   constant, so that each model gets a loop of its own. */
GL_INLINE int plain_walk(const HitChunk* ch, const int cnt, const real term, const int averaged, PlainWalk* p) {
  real T = p->T, C0 = p->C[0], C1 = p->C[1], C2 = p->C[2], z = p->z, pc0 = p->pc0, pc1 = p->pc1, pc2 = p->pc2;
  ulong bits = p->parity.bits;
  int odd = p->parity.odd, q = 0;
  for (; q < cnt; ++q) {
    const real tp = CH_T(ch, q - 1);
    const int w = (odd > 0) & (CH_T(ch, q) - tp > 0);
    const real alpha = w ? ch->alpha[q] : (real)0;
    if (averaged) {
      const real c0 = ch->r[q], c1 = ch->g[q], c2 = ch->b[q];
      C0 += T * (pc0 + c0) * (real)0.5 * alpha;
      C1 += T * (pc1 + c1) * (real)0.5 * alpha;
      C2 += T * (pc2 + c2) * (real)0.5 * alpha;
      pc0 = c0;
      pc1 = c1;
      pc2 = c2;
    } else { /* preintegrated: the chunk holds each segment's premultiplied colour */
      C0 += T * (w ? ch->r[q] : (real)0);
      C1 += T * (w ? ch->g[q] : (real)0);
      C2 += T * (w ? ch->b[q] : (real)0);
    }
    T *= (real)1 - alpha;
    z = w ? fmin(z, tp) : z;
    const uint meta = ch->meta[q], blk = GL_META_BLOCK(meta);
    const ulong ext = GL_META_KIND(meta) == GL_FACE_EXTERNAL;
    bits ^= ext << blk;
    odd += ext ? (((bits >> blk) & 1) ? 1 : -1) : 0;
    if (w && (real)1 - T >= term) break;
  }
  p->T = T, p->C[0] = C0, p->C[1] = C1, p->C[2] = C2, p->z = z, p->pc0 = pc0, p->pc1 = pc1, p->pc2 = pc2;
  p->parity.bits = bits, p->parity.odd = odd;
  return q;
}

/* How many of list[k + 1 .. n) N counts (SPEC 8: faces of the data, not
   geometry): after a stop at hit k, every later crossing has t > 0. */
GL_INLINE real ncross_after(__global const Hit* list, const int k, const int n, const int n_geometry) {
  if (n_geometry == 0) return (real)(n - 1 - k);
  real c = 0;
  for (int m = k + 1; m < n; ++m) c += GL_META_KIND(list[m].meta) != GL_FACE_GEOMETRY ? (real)1 : (real)0;
  return c;
}

/* Front-to-back compositing of one sample's sorted intersection list
   (SPEC 6): per-block parity decides inside segments, segments are clipped
   at t = 0, the first wall with t > 0 ends the ray, and the ray stops once
   1 - T reaches the termination. The one routine both the tile renderer and
   the two-phase compositing kernel call, so their images are bit-identical.
   X, Yup: the sample in image-plane pixels (for wall shading). */
GL_INLINE SampleResult composite_sample(__global const Hit* list, int n, const CompositeArgs* a, const real X,
                                        const real Yup) {
  const GlFrame fr = a->fr;
  const real t0 = -a->t_center; /* t = 0 in list coordinates */
  SampleResult out;
  real T = 1, C[3] = {0, 0, 0};
  real z = INFINITY, ncross = 0;
  int stopped = 0;
  Parity parity = {0, 0};
  /* The previous hit's t, s and (averaged) rho and colour: named scalars,
     not an array, so the walk keeps them in registers. */
  real pt = 0, ps = 0, prho = 0, pc0 = 0, pc1 = 0, pc2 = 0;
  HitChunk ch;
  const int averaged = fr.optical_model == GL_MODEL_AVERAGED;
  const int preint = fr.optical_model == GL_MODEL_PREINTEGRATED;
  __global const float* ptab = a->knots + GL_KNOT_STRIDE * fr.n_knots;
  PreChunk pv; /* preintegrated: table values at the chunk's hits */
  if (preint && n > 0) preint_value(ptab, fr, list[0].s, &pv, 0);
#ifdef GL_EXPERIMENT_LOAD_ONLY /* diagnostics, not an image: only read the list */
  for (int k = 0; k < n; ++k) { C[0] += list[k].t; C[1] += list[k].s; ncross += 1; }
  n = 0;
#endif
#ifdef GL_EXPERIMENT_EMPTY_WALK /* diagnostics, not an image: every list taken as empty */
  n = 0;
#endif
  /* plain chunks (below) keep parity in 64 bits */
#ifdef GL_EXPERIMENT_BARE_WALK
  const int plain_ok = 0; /* the experiment is the general walk's bare form */
#else
  const int plain_ok = (averaged || preint) && fr.n_blocks <= 64;
#endif
  for (int k = 0; k < n; ++k) {
    const int j = k % GL_HIT_CHUNK;
    if (j == 0) {
      const int cnt = min(GL_HIT_CHUNK, n - k);
      load_chunk(&ch, list, k, cnt, (averaged || preint) && !stopped, a, pt, prho, &pv);
      /* A plain chunk: no wall or geometry, every hit past t = 0 and no
         segment to clip there (the hit before it, if any, at t >= 0). Its
         hits are walked below without the branches of the general walk
         (the wall stop, the clip, the kinds): the same operations in the
         same order, a segment that is not inside adding alpha 0 and colour
         0, which leave C and T as they were (both finite and >= 0). */
      int plain = plain_ok && !stopped && CH_T(&ch, 0) > t0 && (k == 0 || CH_T(&ch, -1) >= t0);
      if (plain) {
        int surfaces = 0;
        for (int q = 0; q < cnt; ++q) surfaces |= GL_IS_SURFACE(GL_META_KIND(ch.meta[q]));
        plain = !surfaces;
      }
      if (plain) {
        PlainWalk pw = {T, {C[0], C[1], C[2]}, z, pc0, pc1, pc2, parity};
        const real term = (real)fr.termination;
        const int q = averaged ? plain_walk(&ch, cnt, term, 1, &pw) : plain_walk(&ch, cnt, term, 0, &pw);
        T = pw.T;
        C[0] = pw.C[0];
        C[1] = pw.C[1];
        C[2] = pw.C[2];
        z = pw.z;
        pc0 = pw.pc0;
        pc1 = pw.pc1;
        pc2 = pw.pc2;
        parity = pw.parity;
        if (q < cnt) { /* stopped at hit k + q: count the rest as the general walk does */
          ncross += (real)(q + 1);
          stopped = 1;
          ncross += ncross_after(list, k + q, n, fr.n_geometry);
          break;
        }
        ncross += (real)cnt; /* every hit past t = 0, none of geometry: exact, as adding 1 at a time */
        k += cnt - 1;
        pt = CH_T(&ch, cnt - 1);
        ps = ch.s[cnt - 1];
        prho = averaged ? CH_RHO(&ch, cnt - 1) : (real)0; /* preintegrated: pc0..2 stay 0 */
        continue;
      }
    }
    Hit h;
    h.t = CH_T(&ch, j);
    h.s = ch.s[j];
    h.key = ch.key[j];
    h.meta = ch.meta[j];
    real rho = 0, c0 = 0, c1 = 0, c2 = 0;
#ifdef GL_EXPERIMENT_BARE_WALK
    /* diagnostics, not an image: the averaged walk without parity, clipping,
       walls or termination (every hit composited) */
    rho = CH_RHO(&ch, j); c0 = ch.r[j]; c1 = ch.g[j]; c2 = ch.b[j];
    C[0] += T * (pc0 + c0) * (real)0.5 * ch.alpha[j];
    C[1] += T * (pc1 + c1) * (real)0.5 * ch.alpha[j];
    C[2] += T * (pc2 + c2) * (real)0.5 * ch.alpha[j];
    T *= (real)1 - ch.alpha[j];
    pc0 = c0; pc1 = c1; pc2 = c2; ncross += 1;
    continue;
#endif
    if (averaged && !stopped) {
      rho = CH_RHO(&ch, j);
      c0 = ch.r[j];
      c1 = ch.g[j];
      c2 = ch.b[j];
    }
    /* The segment from the previous hit to this one, when inside. */
    if (!stopped && k > 0 && parity.odd > 0 && h.t > t0) {
      real ts = pt, ss = ps; /* where the segment starts: t and s */
      if (pt < t0) {
        /* Clipped at t = 0 (h.t > t0, so the rest has length > 0): the
           segment from there replaces what the chunk holds for this hit,
           and (averaged) its start values replace the previous hit's, which
           nothing reads after this hit. */
        ss = ps + (h.s - ps) * ((t0 - pt) / (h.t - pt));
        ts = t0;
        if (averaged) {
          tf_fast(a->knots, a->knot_grid, fr, ss, &prho, &pc0, &pc1, &pc2);
          ch.alpha[j] = GL_ALPHA((prho + rho) * (real)0.5 * (h.t - t0));
        } else if (preint) {
          preint_value(ptab, fr, ss, &pv, GL_PRE_SLOTS - 2);
          preint_value(ptab, fr, h.s, &pv, GL_PRE_SLOTS - 1);
          preint_segment(&pv, GL_PRE_SLOTS - 2, GL_PRE_SLOTS - 1, h.t - t0, &ch.alpha[j], &ch.r[j], &ch.g[j],
                         &ch.b[j]);
        }
      }
      const real len = h.t - ts;
      if (len > 0) {
        if (preint) {
          const real alpha = ch.alpha[j];
          C[0] += T * ch.r[j];
          C[1] += T * ch.g[j];
          C[2] += T * ch.b[j];
          T *= (real)1 - alpha;
        } else if (fr.optical_model == GL_MODEL_EXACT) {
          real col[3], Ts;
          segment_exact(a->tf_color, a->tf_opacity, fr, ss, h.s, len, col, &Ts);
          for (int ch3 = 0; ch3 < 3; ++ch3) C[ch3] += T * col[ch3];
          T *= Ts;
        } else {
          const real alpha = ch.alpha[j];
          C[0] += T * (pc0 + c0) * (real)0.5 * alpha;
          C[1] += T * (pc1 + c1) * (real)0.5 * alpha;
          C[2] += T * (pc2 + c2) * (real)0.5 * alpha;
          T *= (real)1 - alpha;
        }
        z = fmin(z, ts);
        if ((real)1 - T >= (real)fr.termination) stopped = 1;
      }
    }
    /* The first wall or geometry triangle with t > 0 ends the ray. */
    if (!stopped && GL_IS_SURFACE(GL_META_KIND(h.meta)) && h.t > t0) {
      const real shade = wall_shade(h, a, X, Yup);
      const uint wi = GL_META_WALL(h.meta);
      for (int ch3 = 0; ch3 < 3; ++ch3) C[ch3] += T * (real)a->wall_colors[3 * wi + ch3] * shade;
      T = 0;
      z = fmin(z, h.t);
      stopped = 1;
    }
    parity_cross(&parity, h, list, k, fr.n_blocks);
    const int counted = GL_META_KIND(h.meta) != GL_FACE_GEOMETRY; /* N counts faces of the data only */
    if (h.t > t0 && counted) ncross += 1;
    if (stopped && h.t > t0) {
      /* The list is sorted: every later crossing has t > 0 too. Nothing else
         after the stop matters but how many of them N counts. */
      ncross += ncross_after(list, k, n, fr.n_geometry);
      break;
    }
    pt = h.t;
    ps = h.s;
    prho = rho;
    pc0 = c0;
    pc1 = c1;
    pc2 = c2;
  }
  out.C[0] = C[0];
  out.C[1] = C[1];
  out.C[2] = C[2];
  out.T = T;
  out.z = z;
  out.ncross = ncross;
  return out;
}

/* A pixel is the mean of its samples: accumulate in sample order, then write. */
GL_INLINE void pixel_add(real* acc, real* zmin, real* ncross, const SampleResult r) {
  acc[0] += r.C[0];
  acc[1] += r.C[1];
  acc[2] += r.C[2];
  acc[3] += (real)1 - r.T;
  *zmin = fmin(*zmin, r.z);
  *ncross += r.ncross;
}

GL_INLINE void pixel_write(__global float* rgba, __global float* zbuf, __global float* nbuf, const size_t pix,
                        const real* acc, const real zmin, const real ncross, const real t_center, const int spp) {
  for (int ch = 0; ch < 4; ++ch) rgba[4 * pix + ch] = (float)(acc[ch] / (real)spp);
  zbuf[pix] = (float)(zmin + t_center);
  nbuf[pix] = (float)(ncross / (real)spp);
}


#endif
