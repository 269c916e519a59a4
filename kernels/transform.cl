/* View transform (SPEC 4): one work-item per node.
   in:  node position relative to the data centre (xyz) and its scalar (w).
   out orthographic: (X, Y, dz, s), X/Y in pixel units of the image plane
        (x right, y up, origin at the bottom-left corner), dz the depth along
        the view direction measured from the plane through the data centre.
   out perspective:  (cu, cv, cw, s), camera coordinates relative to the eye. */
#include "shared/real.h"


__kernel void transform_nodes(__global const real* in, __global real* out, const uint n,
                              __global const real* params) {
  const uint i = get_global_id(0);
  if (i >= n) return;
  const real x = in[4 * i], y = in[4 * i + 1], z = in[4 * i + 2], s = in[4 * i + 3];
  const real ux = params[0], uy = params[1], uz = params[2];
  const real vx = params[3], vy = params[4], vz = params[5];
  const real wx = params[6], wy = params[7], wz = params[8];
  const real cu = x * ux + y * uy + z * uz;
  const real cv = x * vx + y * vy + z * vz;
  const real cw = x * wx + y * wy + z * wz;
#ifdef GL_PERSPECTIVE
  out[4 * i] = cu + params[9];
  out[4 * i + 1] = cv + params[10];
  out[4 * i + 2] = cw + params[11];
#else
  out[4 * i] = (cu + params[9]) * params[12] + params[14];
  out[4 * i + 1] = (cv + params[10]) * params[13] + params[15];
  out[4 * i + 2] = -cw;
#endif
  out[4 * i + 3] = s;
}
