/* Per-frame parameters shared by the host and the view-sort / render kernels.
   All scalars are 32-bit so the struct has one layout in both languages;
   the real-typed geometry travels in separate buffers. */
#ifndef GRIDLIGHT_FRAME_H
#define GRIDLIGHT_FRAME_H
#include "types.h"

#define GL_MAX_TF_POINTS 64

#define GL_MODEL_AVERAGED 0
#define GL_MODEL_EXACT 1
#define GL_MODEL_PREINTEGRATED 2
/* The preintegrated model's table follows the knots in the knot buffer:
   GL_PREINT_CELLS + 1 points u = e / GL_PREINT_CELLS, GL_PREINT_STRIDE floats
   each: R_hi, K_hi (r, g, b), R_lo, K_lo (r, g, b), rho, c rho (r, g, b),
   c (r, g, b), rho; R(u) = integral of rho over [0, u], K(u) = integral of c rho,
   each as a float pair hi + lo. */
#define GL_PREINT_CELLS 4096
#define GL_PREINT_STRIDE 16

/* A knot: u, then value and slope per unit u of opacity, red, green, blue. */
#define GL_KNOT_STRIDE 9
/* Tables of up to this many knots are padded to it (with knots at u = 2,
   above every u) and read by compares and selects (composite.h). */
#define GL_TF_SELECT_KNOTS 8

/* SPEC 6: opacity is capped at 1 - GL_OPACITY_CAP_GAP before rho = -ln(1 - a)
   is taken, in the precision at hand: (T)1 - (T)GL_OPACITY_CAP_GAP. */
#define GL_OPACITY_CAP_GAP 1e-6

/* Hits from one sample's list to the next in the tile renderer's scratch:
   the capacity and a few more, so that lists do not start a power of two
   apart (which maps every list's start to one cache set). */
#ifndef GL_LIST_PAD
#define GL_LIST_PAD 4
#endif
#define GL_LIST_STRIDE(capacity) ((capacity) + GL_LIST_PAD)

typedef struct {
  gl_i32 width, height;   /* image in pixels */
  gl_i32 tile;            /* tile side in pixels */
  gl_i32 tiles_x, tiles_y;
  gl_i32 spp_side;        /* sqrt(samples_per_pixel) */
  gl_i32 perspective;     /* 0 orthographic, 1 perspective */
  gl_i32 n_blocks;
  gl_i32 n_color, n_opacity; /* transfer-function points */
  gl_i32 capacity;        /* intersection-list entries per sample */
  gl_i32 n_walls;
  float termination;
  float inv_unit_distance;
  float range0, inv_range; /* u = (s - range0) * inv_range */
  float persp_w, persp_h;  /* perspective: width' and h' of SPEC 4 */
  gl_i32 optical_model;  /* GL_MODEL_AVERAGED, GL_MODEL_EXACT or GL_MODEL_PREINTEGRATED */
  gl_i32 quadrature;     /* exact model: Gauss-Legendre points per sub-interval (2, 4 or 8) */
  gl_i32 n_knots;        /* averaged model: merged transfer-function knots (GL_KNOT_STRIDE floats each) */
  gl_i32 tf_grid;        /* cells of the uniform knot index over u in [0, 1]; 0: search linearly */
  gl_i32 n_geometry;     /* embedded geometry entries (their colours follow the walls') */
  gl_i32 band_y0;        /* first image row of the band the image buffers hold (0: the whole image) */
} GlFrame;

#endif
