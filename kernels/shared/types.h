/* Structs and codes shared by the host (C++) and the kernels (OpenCL C).
   Fixed-width types only; the host static_asserts sizes and offsets of every
   shared struct in host/shared_types.h. */
#ifndef GRIDLIGHT_SHARED_TYPES_H
#define GRIDLIGHT_SHARED_TYPES_H

#ifdef __OPENCL_VERSION__
typedef uint gl_u32;
typedef int gl_i32;
typedef long gl_i64;
typedef ulong gl_u64;
/* Small shared helpers must inline: PoCL leaves plain `inline` functions as
   calls, which cost time and stop loops from vectorizing. */
#define GL_SHARED inline __attribute__((always_inline))
#else
#include <cstdint>
typedef uint32_t gl_u32;
typedef int32_t gl_i32;
typedef int64_t gl_i64;
typedef uint64_t gl_u64;
#define GL_SHARED inline
#endif

/* Face kinds (SPEC 1/2). */
#define GL_FACE_NONE 0     /* no live cell on either side: the face does not exist */
#define GL_FACE_INTERNAL 1 /* two live cells */
#define GL_FACE_EXTERNAL 2 /* one live cell (or one live cell and the block boundary) */
#define GL_FACE_WALL 3     /* an external face the scene marks as solid */
#define GL_FACE_GEOMETRY 4 /* a triangle of embedded geometry (SPEC 3): opaque like a wall, no parity, not in N */
/* A face's kind word holds the kind in its low 4 bits and, for a wall or
   geometry, the index of its colour (walls first, then geometry entries)
   above them. */
#define GL_KIND(k) ((k) & 0xf)
#define GL_WALL_INDEX(k) ((k) >> 4)
#define GL_WALL_KIND(wall) (GL_FACE_WALL | ((gl_i32)(wall) << 4))
#define GL_GEOMETRY_KIND(colour) (GL_FACE_GEOMETRY | ((gl_i32)(colour) << 4))
/* Walls and geometry: surfaces that end a ray with their shaded colour. */
#define GL_IS_SURFACE(kind) ((kind) == GL_FACE_WALL || (kind) == GL_FACE_GEOMETRY)

/* Limits of the index fields below and in hit.h: a hit keeps the block in 16
   bits and the colour index (walls and geometry entries together) in 12; a
   face key is face index * 2 + triangle. */
#define GL_MAX_BLOCKS 65535
#define GL_MAX_WALLS 4096
#define GL_MAX_FACES 0x7fffffffu

/* One quad face. v[] are global node indices in cyclic order with v[0] the
   smallest, so the split diagonal v[0]-v[2] starts at the smallest index
   (SPEC 1): triangles (v0, v1, v2) and (v0, v2, v3). A face source that
   produces a single triangle repeats its last node (v[3] = v[2]): the second
   triangle then has no area and no ray crosses it (SPEC 5). */
typedef struct {
  gl_u32 v[4];
  gl_u32 meta; /* GL_META(block, kind word): the global block number and the kind word, 16 bits each */
} GlFace;

/* A face's (and an intersection record's, hit.h) meta word: the global
   block number in bits 0-15 (GL_MAX_BLOCKS), the kind word in bits 16-31:
   the kind in 16-19, the wall or geometry colour index in 20-31
   (GL_MAX_WALLS). */
#define GL_META(block, kind_word) (((gl_u32)(block) & 0xffffu) | ((gl_u32)((kind_word) & 0xffff) << 16))
#define GL_META_BLOCK(meta) ((meta) & 0xffffu)
#define GL_META_KIND(meta) (((meta) >> 16) & 0xfu)
#define GL_META_WALL(meta) ((meta) >> 20)
#define GL_META_KIND_WORD(meta) ((gl_i32)((meta) >> 16))

/* A structured block, or a slab of its cell layers k0 <= k < k1
   (structured.h), as the face-setup kernel sees it. */
typedef struct {
  gl_i32 ni, nj, nk;
  gl_u32 node_offset; /* index its node (0,0,0) gets (mod 2^32: a slab's may lie before the list) */
  gl_u32 face_offset; /* index its first face slot gets (a slab: its first) */
  gl_u32 block;       /* global block number */
  gl_i32 k0, k1;      /* the cell layers (the whole block: 0, nk - 1) */
} GlBlock;

#endif
