/* Rendering in batches (docs/DESIGN.md, "Batches"): when the faces, nodes
   and buckets of the whole grid do not fit the device, the renderer takes
   the blocks (or slabs of a block) a batch at a time; each batch renders its
   samples' sorted intersection lists (render_tiles.cl's two-phase store).
   merge_batch merges one batch's lists, per sample and in SPEC 6's order,
   with the lists of the batches before. Every face lies in exactly one
   batch, so the merged list of a sample is the list an in-core render sorts,
   and composite.cl (built with GL_KNOWN_SHADE) composites it bit for bit as
   the in-core render does. The one place that merges.
   Build options: GL_SPP_SIDE, GL_PERSPECTIVE, GL_DOUBLE. */
#include "shared/frame.h"
#include "shared/hit.h"
#include "shared/real.h"
#include "shared/view.h"
#include "composite.h"

#define SPP (GL_SPP_SIDE * GL_SPP_SIDE)

/* A batch's hits name faces by their place in the batch's face list. runs
   (place of a run's first face, its global face index), ascending in both,
   give the global key; the batch's faces are laid out in global order, so
   the batch's sort order is the global one. */
GL_INLINE uint global_key(const uint key, __global const uint2* runs, const int n_runs) {
  const uint f = GL_KEY_FACE(key);
  int lo = 0, hi = n_runs - 1;
  while (lo < hi) {
    const int mid = (lo + hi + 1) / 2;
    if (runs[mid].x <= f) lo = mid;
    else hi = mid - 1;
  }
  return GL_HIT_KEY(f - runs[lo].x + runs[lo].y, GL_KEY_TRIANGLE(key));
}

__kernel void add_counts(__global const uint* a, __global const uint* b, __global uint* out, const ulong n) {
  const size_t i = get_global_id(0);
  if (i < n) out[i] = a[i] + b[i];
}

/* One work-item per pixel. a: the merged lists so far (global keys) and per
   sample the shade of their first wall or geometry crossing with t > 0; b:
   the batch's lists, its faces and transformed nodes. Writes the merged
   lists at out_offsets and their first surface's shade (0 where none):
   composite.cl reads it in place of shading a face the device no longer
   holds. */
__kernel void merge_batch(__global const Hit* a_store, __global const uint* a_offsets, __global const uint* a_counts,
                          __global const real* a_shade, __global const Hit* b_store, __global const uint* b_offsets,
                          __global const uint* b_counts, __global const uint2* runs, const int n_runs,
                          const GlFrame fr, const real t_center, const real pix_per_unit,
                          __global const GlFace* faces, __global const real* nodes, __global Hit* out_store,
                          __global const uint* out_offsets, __global real* out_shade) {
  const size_t pix = get_global_id(0);
  if (pix >= (size_t)fr.width * fr.height) return;
  const int pi = (int)(pix % (size_t)fr.width), pj = (int)(pix / (size_t)fr.width);
  /* Only wall_shade reads these: faces and nodes of the batch. */
  const CompositeArgs args = composite_args(fr, t_center, pix_per_unit, faces, nodes, 0, 0, 0, 0, 0);
  const real t0 = -t_center;
  for (int sm = 0; sm < SPP; ++sm) {
    const size_t gs = gl_sample_index(pi, pj, sm, GL_SPP_SIDE, fr);
    __global const Hit* A = a_store + a_offsets[gs];
    __global const Hit* B = b_store + b_offsets[gs];
    __global Hit* O = out_store + out_offsets[gs];
    const int na = (int)a_counts[gs], nb = (int)b_counts[gs];
    int ia = 0, ib = 0, have = 0;
    real shade = 0;
    Hit hb;
    if (nb > 0) {
      hb = B[0];
      hb.key = global_key(hb.key, runs, n_runs);
    }
    while (ia < na || ib < nb) {
      const int from_b = ib < nb && (ia >= na || hit_before(hb, A[ia]));
      const Hit h = from_b ? hb : A[ia];
      if (!have && GL_IS_SURFACE(GL_META_KIND(h.meta)) && h.t > t0) {
        have = 1;
        if (from_b) {
          const real X = gl_sample_x(pi * GL_SPP_SIDE + sm % GL_SPP_SIDE, GL_SPP_SIDE);
          const real Yup = gl_sample_y(pj * GL_SPP_SIDE + sm / GL_SPP_SIDE, GL_SPP_SIDE, fr);
          shade = wall_shade(B[ib], &args, X, Yup); /* B[ib]: the batch's own key */
        } else {
          shade = a_shade[gs];
        }
      }
      O[ia + ib] = h;
      if (from_b) {
        ++ib;
        if (ib < nb) {
          hb = B[ib];
          hb.key = global_key(hb.key, runs, n_runs);
        }
      } else {
        ++ia;
      }
    }
    out_shade[gs] = shade;
  }
}
