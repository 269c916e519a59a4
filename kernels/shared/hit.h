/* The intersection record (SPEC 1 "intersection") that the tile renderer
   writes per sample and the compositing walk reads, kept on the device in
   two-phase mode. Its fields, for real = float or double:
     t     depth along the ray, measured from the view's centre plane
     s     interpolated scalar
     key   face index * 2 + triangle (0: v0 v1 v2, 1: v0 v2 v3)
     meta  block in bits 0-15, face kind in 16-19, wall index in 20-31 */
#ifndef GRIDLIGHT_SHARED_HIT_H
#define GRIDLIGHT_SHARED_HIT_H
#include "real.h"
#include "types.h"

#define GL_HIT_FIELDS(R) \
  R t, s;                \
  gl_u32 key, meta;

#ifdef __OPENCL_VERSION__
typedef struct {
  GL_HIT_FIELDS(real)
} Hit;
#else
typedef struct {
  GL_HIT_FIELDS(float)
} GlHitF;
typedef struct {
  GL_HIT_FIELDS(double)
} GlHitD;
#endif

#define GL_HIT_KEY(face, tri) ((gl_u32)(face) * 2u + (gl_u32)(tri))
#define GL_KEY_FACE(key) ((key) >> 1)
#define GL_KEY_TRIANGLE(key) ((key) & 1u)

/* A hit's meta is its face's (GlFace.meta; GL_META and its fields in types.h). */

#endif
