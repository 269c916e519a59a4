/* Structs and codes shared by the host (C++) and the kernels (OpenCL C).
   Fixed-width types only; the host static_asserts sizes in host/shared_types.h. */
#ifndef GRIDLIGHT_SHARED_TYPES_H
#define GRIDLIGHT_SHARED_TYPES_H

#ifdef __OPENCL_VERSION__
typedef uint gl_u32;
typedef int gl_i32;
#else
#include <cstdint>
typedef uint32_t gl_u32;
typedef int32_t gl_i32;
#endif

/* Face kinds (SPEC 1/2). */
#define GL_FACE_NONE 0     /* no live cell on either side: the face does not exist */
#define GL_FACE_INTERNAL 1 /* two live cells */
#define GL_FACE_EXTERNAL 2 /* one live cell (or one live cell and the block boundary) */
#define GL_FACE_WALL 3     /* an external face the scene marks as solid */
/* A wall face stores its wall index above the kind: kind = GL_FACE_WALL | (wall << 4). */
#define GL_KIND(k) ((k) & 0xf)
#define GL_WALL_INDEX(k) ((k) >> 4)

/* Face families of a structured block, in face-numbering order. */
#define GL_FAMILY_I 0
#define GL_FAMILY_J 1
#define GL_FAMILY_K 2

/* One quad face. v[] are global node indices in cyclic order with v[0] the
   smallest, so the split diagonal v[0]-v[2] starts at the smallest index
   (SPEC 1): triangles (v0, v1, v2) and (v0, v2, v3). */
typedef struct {
  gl_u32 v[4];
  gl_u32 block;
  gl_i32 kind;
} GlFace;

/* A structured block as the kernels see it. */
typedef struct {
  gl_i32 ni, nj, nk;
  gl_u32 node_offset; /* global index of the block's node (0,0,0) */
  gl_u32 face_offset; /* global index of the block's first face slot */
  gl_u32 block;
  gl_u32 pad0, pad1;
} GlBlock;

#endif
