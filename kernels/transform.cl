/* View transform (SPEC 4): one work-item per node.
   in:  node position relative to the data centre (xyz) and its scalar (w).
   out orthographic: (X, Y, dz, s), X/Y in image-plane pixels (x right, y up,
        origin at the bottom-left corner), dz the depth along the view
        direction measured from the plane through the data centre.
   out perspective:  (cu, cv, cw, s), camera coordinates relative to the eye.
   in and out may be one buffer (the renderer transforms in place): each
   work-item reads its node before it writes it. */
#include "shared/real.h"
#include "shared/view.h"

__kernel void transform_nodes(__global const real* in, __global real* out, const uint n, const GlView view) {
  const uint i = get_global_id(0);
  if (i >= n) return;
  const real x = in[4 * i], y = in[4 * i + 1], z = in[4 * i + 2], s = in[4 * i + 3];
  const real cu = x * view.u[0] + y * view.u[1] + z * view.u[2];
  const real cv = x * view.v[0] + y * view.v[1] + z * view.v[2];
  const real cw = x * view.w[0] + y * view.w[1] + z * view.w[2];
#ifdef GL_PERSPECTIVE
  out[4 * i] = cu + view.centre[0];
  out[4 * i + 1] = cv + view.centre[1];
  out[4 * i + 2] = cw + view.centre[2];
#else
  out[4 * i] = (cu + view.centre[0]) * view.scale[0] + view.origin[0];
  out[4 * i + 1] = (cv + view.centre[1]) * view.scale[1] + view.origin[1];
  out[4 * i + 2] = -cw;
#endif
  out[4 * i + 3] = s;
}
