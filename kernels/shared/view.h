/* The view as the kernels see it: the camera frame and where the image plane
   sits (GlView, set per view), and the one definition of every conversion
   between node, pixel and sample coordinates that the view sort, the tile
   renderer and the compositing kernels share.

   Image-plane coordinates (orthographic, and the projected nodes of the
   perspective view sort): X, Y in pixels, x right, y up, origin at the image's
   bottom-left corner. Sample (gsx, gsy) of a q x q grid per pixel, counted
   from the top-left, sits at X = (gsx + 0.5) / q, Y = H - (gsy + 0.5) / q. */
#ifndef GRIDLIGHT_SHARED_VIEW_H
#define GRIDLIGHT_SHARED_VIEW_H
#include "frame.h"
#include "real.h"

/* transform_nodes' parameters: the camera basis u, v, w; the data centre in
   camera coordinates relative to the eye; pixels per unit along u and v; and
   the pixel coordinates of the view axis. */
#define GL_VIEW_FIELDS(R) \
  R u[3], v[3], w[3];     \
  R centre[3];            \
  R scale[2];             \
  R origin[2];

#ifdef __OPENCL_VERSION__
typedef struct {
  GL_VIEW_FIELDS(real)
} GlView;
#else
typedef struct {
  GL_VIEW_FIELDS(float)
} GlViewF;
typedef struct {
  GL_VIEW_FIELDS(double)
} GlViewD;
#endif

/* The view sort and the tile renderer widen a face's sample box by this many
   samples, so that their cull stays conservative against rounding; the
   coverage test then decides exactly (SPEC 5). */
#define GL_CULL_MARGIN (1.0 / 64.0)

/* The view sort tests a face whose sample box holds at most this many
   samples against each of them, and culls it when it covers none (with a
   tolerance: kernels/view_sort.cl, face_may_cover). Larger boxes cost more
   to test than culling saves. */
#ifndef GL_EXACT_CULL_SAMPLES
#define GL_EXACT_CULL_SAMPLES 4
#endif

/* Faces per chunk of the view sort's count and order passes
   (kernels/view_sort.cl): a range of n faces has gl_count_chunks(n) chunks,
   and as many chunk masks; a work-item takes a chunk at a time. */
#define GL_COUNT_CHUNK 32
GL_SHARED gl_u32 gl_count_chunks(const gl_u32 n) { return (n + GL_COUNT_CHUNK - 1) / GL_COUNT_CHUNK; }

/* Bins of the faces' front-to-back order by nearest depth: each work-group
   of the count and order passes keeps one count (then one cursor) per bin
   in local memory, 4 bytes each. */
#define GL_DEPTH_BINS 4096

/* The count and order passes' work-group size. */
#define GL_COUNT_GROUP 128

/* Images of at most this many tiles (a 512 x 512 image of 16 x 16 tiles):
   the count pass keeps each work-group's tile counts and box areas in local
   memory (8 bytes a tile) and adds them to the global ones once; larger
   images count in global memory. With the bins, 25.5 KiB of local memory:
   inside the 32 KiB every OpenCL device has. */
#define GL_LOCAL_TILES 1024

#ifdef __OPENCL_VERSION__

/* A count in local memory that a work-group's work-items share, incremented,
   its old value returned. In general a local atomic. GL_SERIAL_WORK_GROUPS
   (the host sets it for PoCL's CPU devices, host/cl_runtime.h): a
   work-group's work-items run one after another on one thread between
   barriers, so a plain increment gives the same counts without the locked
   instruction, which waits for every scattered store before it. Only for
   loops that are not vectorized across work-items. GL_GROUP_ADD adds v
   the same way and returns nothing. */
#ifdef GL_SERIAL_WORK_GROUPS
#define GL_GROUP_INC(p) ((*(p))++)
#define GL_GROUP_ADD(p, v) ((void)((*(p)) += (v)))
#else
#define GL_GROUP_INC(p) atomic_inc(p)
#define GL_GROUP_ADD(p, v) ((void)atomic_add(p, v))
#endif

/* for (uint v = 0; v < n; ++v), its iterations shared by the work-group's
   `size` work-items, `lid` this one. Where they run one after another
   (GL_SERIAL_WORK_GROUPS: PoCL's CPU devices, which turn the work-items into
   a loop) the first runs them all in one plain loop: the tile kernel's scans
   and pixels and the re-composite's pixels ran 3-10 % faster so than as
   PoCL's loop over work-items (bench/README.md, ninth round). Elsewhere
   work-item lid runs lid, lid + size, ... Either way a work-item runs its
   iterations in ascending order. A statement prefix only (an if, in the
   serial form). */
#ifdef GL_SERIAL_WORK_GROUPS
#define GL_SHARE_LOOP(v, n, lid, size) \
  if ((lid) == 0)                      \
    for (uint v = 0; v < (uint)(n); ++v)
#else
#define GL_SHARE_LOOP(v, n, lid, size) for (uint v = (lid); v < (uint)(n); v += (uint)(size))
#endif

/* Sample centres in image-plane pixels. */
GL_SHARED real gl_sample_x(const int gsx, const int q) { return ((real)gsx + (real)0.5) / (real)q; }
GL_SHARED real gl_sample_y(const int gsy, const int q, const GlFrame fr) {
  return (real)fr.height - ((real)gsy + (real)0.5) / (real)q;
}

/* Global sample index of sub-sample sm (row-major in the pixel) of pixel (pi, pj). */
GL_SHARED size_t gl_sample_index(const int pi, const int pj, const int sm, const int q, const GlFrame fr) {
  return ((size_t)pj * q + sm / q) * ((size_t)fr.width * q) + (size_t)pi * q + sm % q;
}

/* Perspective: a camera-space point (relative to the eye) projected to
   image-plane pixels. */
GL_SHARED real gl_project_x(const real cu, const real cw, const GlFrame fr) {
  return (cu / (-cw) / (real)fr.persp_w + (real)0.5) * fr.width;
}
GL_SHARED real gl_project_y(const real cv, const real cw, const GlFrame fr) {
  return (cv / (-cw) / (real)fr.persp_h + (real)0.5) * fr.height;
}

/* Perspective: a sample's ray direction is (dx, dy, -1) / |.|, with dx, dy
   from its image-plane position. */
GL_SHARED real gl_ray_dx(const real X, const GlFrame fr) {
  return (X / (real)fr.width - (real)0.5) * (real)fr.persp_w;
}
GL_SHARED real gl_ray_dy(const real Y, const GlFrame fr) {
  return (Y / (real)fr.height - (real)0.5) * (real)fr.persp_h;
}

/* The samples whose centres lie in [xmin, xmax] x [ymin, ymax] (image-plane
   pixels), widened by GL_CULL_MARGIN: columns first_x..last_x and rows
   first_y..last_y counted from the top, as reals (empty when first > last;
   not clipped to the image). */
GL_SHARED void gl_sample_box(const real xmin, const real xmax, const real ymin, const real ymax, const int q,
                             const GlFrame fr, real* first_x, real* last_x, real* first_y, real* last_y) {
  const real m = (real)GL_CULL_MARGIN;
  const real sh = (real)fr.height * q;
  *first_x = ceil(xmin * q - (real)0.5 - m);
  *last_x = floor(xmax * q - (real)0.5 + m);
  *first_y = ceil(sh - (real)0.5 - ymax * q - m);
  *last_y = floor(sh - (real)0.5 - ymin * q + m);
}

#endif
#endif
