/* Two-phase compositing (thesis 5.5.4): the sampling phase (render_tiles.cl
   built with GL_TWO_PHASE=2) kept every sample's sorted intersection list;
   this kernel re-composites them when only the transfer function, the optical
   model or the termination changed. One work-item per pixel; it calls the
   same composite_sample as the tile renderer, so a re-composited image is
   bit-identical to a full render with the same transfer function.
   GL_KNOWN_SHADE: the lists were merged from batches (merge_lists.cl) and
   `shade` holds each sample's first wall's shade; faces and nodes are unused.
   Build options: GL_SPP_SIDE, GL_PERSPECTIVE, GL_DOUBLE, GL_KNOWN_SHADE,
   GL_SERIAL_WORK_GROUPS (shared/view.h). */
#include "shared/frame.h"
#include "shared/hit.h"
#include "shared/real.h"
#include "shared/view.h"
#include "composite.h"

#define SPP (GL_SPP_SIDE * GL_SPP_SIDE)

__kernel void composite_lists(__global const Hit* store, __global const uint* offsets, __global const uint* counts,
                              const GlFrame fr, const real t_center, const real pix_per_unit,
                              __global const GlFace* faces, __global const real* nodes,
                              __constant const float* tf_color, __constant const float* tf_opacity,
                              __constant const float* wall_colors, __global float* rgba, __global float* zbuf,
                              __global float* nbuf, __global const float* knots, __global const int* knot_grid,
                              __global const real* shade) {
  CompositeArgs args = composite_args(fr, t_center, pix_per_unit, faces, nodes, tf_color, tf_opacity,
                                            wall_colors, knots, knot_grid);
  const size_t n_pix = (size_t)fr.width * fr.height;
#ifdef GL_SERIAL_WORK_GROUPS
  /* the group's pixels then run in a region of their own: with this
     barrier the one loop gained ~8 %, without it ~4 % (bench/README.md) */
  barrier(CLK_LOCAL_MEM_FENCE);
#endif
  GL_SHARE_LOOP(l, get_local_size(0), get_local_id(0), get_local_size(0)) {
    const size_t pix = get_group_id(0) * get_local_size(0) + l;
    if (pix >= n_pix) break;
    const int pi = (int)(pix % (size_t)fr.width), pj = (int)(pix / (size_t)fr.width);
    real acc[4] = {0, 0, 0, 0};
    real zmin = INFINITY, ncross = 0;
    for (int sm = 0; sm < SPP; ++sm) {
      const size_t gs = gl_sample_index(pi, pj, sm, GL_SPP_SIDE, fr);
      const real X = gl_sample_x(pi * GL_SPP_SIDE + sm % GL_SPP_SIDE, GL_SPP_SIDE);
      const real Yup = gl_sample_y(pj * GL_SPP_SIDE + sm / GL_SPP_SIDE, GL_SPP_SIDE, fr);
#ifdef GL_KNOWN_SHADE
      args.known_shade = shade[gs];
#endif
      pixel_add(acc, &zmin, &ncross, composite_sample(store + offsets[gs], (int)counts[gs], &args, X, Yup));
    }
    pixel_write(rgba, zbuf, nbuf, pix, acc, zmin, ncross, t_center, SPP);
  }
}
