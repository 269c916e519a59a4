/* Face numbering of a structured block (SPEC 6), the one place that knows it:
   the face setup kernel, the host's wall marking and the statistics all use
   these. A block's face slots are its i-faces (constant i), then its j-faces,
   then its k-faces; each family is an index box with the family's axis one
   longer than the cell count (ni along i for i-faces) and the other two equal
   to the cell counts, numbered i fastest. */
#ifndef GRIDLIGHT_SHARED_STRUCTURED_H
#define GRIDLIGHT_SHARED_STRUCTURED_H
#include "types.h"

/* Face families, in face-numbering order. */
#define GL_FAMILY_I 0
#define GL_FAMILY_J 1
#define GL_FAMILY_K 2

/* Extent of family `family`'s index box along axis `axis` (0 i, 1 j, 2 k). */
GL_SHARED gl_i64 gl_family_extent(const int family, const int axis, const int ni, const int nj, const int nk) {
  const int n = axis == 0 ? ni : axis == 1 ? nj : nk;
  return (gl_i64)(axis == family ? n : n - 1);
}

/* Face slots in family `family`. */
GL_SHARED gl_i64 gl_family_slots(const int family, const int ni, const int nj, const int nk) {
  return gl_family_extent(family, 0, ni, nj, nk) * gl_family_extent(family, 1, ni, nj, nk) *
         gl_family_extent(family, 2, ni, nj, nk);
}

/* Block-local slot of family `family`'s first face. */
GL_SHARED gl_i64 gl_family_first(const int family, const int ni, const int nj, const int nk) {
  gl_i64 first = 0;
  for (int f = 0; f < family; ++f) first += gl_family_slots(f, ni, nj, nk);
  return first;
}

/* All face slots of a block: ni(nj-1)(nk-1) + (ni-1)nj(nk-1) + (ni-1)(nj-1)nk. */
GL_SHARED gl_i64 gl_block_face_slots(const int ni, const int nj, const int nk) {
  return gl_family_first(3, ni, nj, nk);
}

/* Block-local slot of the face of family `family` whose lowest node is (i, j, k). */
GL_SHARED gl_i64 gl_face_slot(const int family, const int i, const int j, const int k, const int ni, const int nj,
                              const int nk) {
  const gl_i64 ei = gl_family_extent(family, 0, ni, nj, nk), ej = gl_family_extent(family, 1, ni, nj, nk);
  return gl_family_first(family, ni, nj, nk) + (gl_i64)i + ei * ((gl_i64)j + ej * (gl_i64)k);
}

/* A slab of a block for rendering in batches: its cell layers k0 <= k < k1
   (the whole block: 0 .. nk - 1). Of each family it holds the faces whose
   lowest node has k in [k0, gl_slab_kend), one run of that family's slots;
   the k-faces of plane nk - 1 go with the last slab. Slabs that tile a block
   hold each of its faces once, and their cut planes' faces keep the kinds
   they have in the whole block. */
GL_SHARED int gl_slab_kend(const int family, const int k1, const int nk) {
  return family == GL_FAMILY_K && k1 == nk - 1 ? nk : k1;
}

/* Slots of family `family` in the slab, and the block-local slot of its first. */
GL_SHARED gl_i64 gl_slab_family_slots(const int family, const int ni, const int nj, const int nk, const int k0,
                                      const int k1) {
  return gl_family_extent(family, 0, ni, nj, nk) * gl_family_extent(family, 1, ni, nj, nk) *
         (gl_i64)(gl_slab_kend(family, k1, nk) - k0);
}
GL_SHARED gl_i64 gl_slab_family_first(const int family, const int ni, const int nj, const int nk, const int k0) {
  return gl_family_first(family, ni, nj, nk) +
         gl_family_extent(family, 0, ni, nj, nk) * gl_family_extent(family, 1, ni, nj, nk) * (gl_i64)k0;
}

/* All slots of the slab: its i-, j- and k-face runs, one after another. */
GL_SHARED gl_i64 gl_slab_slots(const int ni, const int nj, const int nk, const int k0, const int k1) {
  return gl_slab_family_slots(GL_FAMILY_I, ni, nj, nk, k0, k1) + gl_slab_family_slots(GL_FAMILY_J, ni, nj, nk, k0, k1) +
         gl_slab_family_slots(GL_FAMILY_K, ni, nj, nk, k0, k1);
}

/* Faces one work-item of structured_faces sets up: a run along i of one
   row (family, j, k), so the index arithmetic (divisions) comes once per run
   and each cell's live flag is read once where two faces share the cell. */
#define GL_FACE_RUN 32

/* Runs of family `family` in slab b: ceil(ei / GL_FACE_RUN) per row. */
GL_SHARED gl_i64 gl_family_runs(const int family, const GlBlock b) {
  const gl_i64 ei = gl_family_extent(family, 0, b.ni, b.nj, b.nk);
  const gl_i64 rows = gl_slab_family_slots(family, b.ni, b.nj, b.nk, b.k0, b.k1) / ei;
  return rows * ((ei + GL_FACE_RUN - 1) / GL_FACE_RUN);
}

/* Work-items of structured_faces for slab b: its runs of all families. */
GL_SHARED gl_i64 gl_slab_runs(const GlBlock b) {
  return gl_family_runs(GL_FAMILY_I, b) + gl_family_runs(GL_FAMILY_J, b) + gl_family_runs(GL_FAMILY_K, b);
}

#endif
