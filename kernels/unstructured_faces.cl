/* Grid setup for unstructured blocks (SPEC 1, 2, 6): the faces of every cell,
   each stored once, with its kind, numbered in order of first use by the cell
   list. Node indices are the block's own (0 .. nodes-1).

   1. face_entries (one work-item per cell): each face of the cell in VTK's
      order for its type, repeated consecutive nodes dropped (degenerate
      cells), faces left with fewer than three nodes dropped, faces of more
      than four nodes fanned into triangles from their smallest node. Every
      such entry gets a slot (cells in order, faces in order: slot order is
      the order of first use) holding its key, its nodes sorted ascending
      (triangles padded with GL_NO_NODE), and its nodes in cyclic order with
      the smallest first (a triangle repeats its last node).
   2. A device sort of the entries by their key's first (smallest) node: a
      counting sort into one bucket per node (entry_count, exclusive scan,
      entry_fill), like the view sort's buckets; the order inside a bucket
      does not matter.
   3. face_match (one work-item per entry): the entries with its whole key,
      all in its bucket: two make an internal face, one an external face,
      three or more a non-manifold face (the first such cell is reported).
      The entry with the lowest slot represents the face.
   4. An exclusive scan over the representatives in slot order numbers the
      faces; face_write writes them. */
#include "shared/types.h"

#pragma OPENCL FP_CONTRACT OFF

#define GL_NO_NODE 0xffffffffu

/* Faces of the linear cell types in VTK's order: for type t, face f has
   kFaceSize[t][f] nodes kFaceNodes[t][f][0..]; a size of 0 ends the list. */
#define T_TETRA 0
#define T_HEXA 1
#define T_WEDGE 2
#define T_PYRAMID 3
#define T_PENTA_PRISM 4
#define T_HEXA_PRISM 5

__constant uchar kFaceSize[6][8] = {
    {3, 3, 3, 3, 0, 0, 0, 0}, {4, 4, 4, 4, 4, 4, 0, 0}, {3, 3, 4, 4, 4, 0, 0, 0},
    {4, 3, 3, 3, 3, 0, 0, 0}, {5, 5, 4, 4, 4, 4, 4, 0}, {6, 6, 4, 4, 4, 4, 4, 4}};

__constant uchar kFaceNodes[6][8][6] = {
    /* tetra */
    {{0, 1, 3}, {1, 2, 3}, {2, 0, 3}, {0, 2, 1}},
    /* hexahedron */
    {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}},
    /* wedge */
    {{0, 1, 2}, {3, 5, 4}, {0, 3, 4, 1}, {1, 4, 5, 2}, {2, 5, 3, 0}},
    /* pyramid */
    {{0, 3, 2, 1}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}},
    /* pentagonal prism */
    {{0, 4, 3, 2, 1}, {5, 6, 7, 8, 9}, {0, 1, 6, 5}, {1, 2, 7, 6}, {2, 3, 8, 7}, {3, 4, 9, 8}, {4, 0, 5, 9}},
    /* hexagonal prism */
    {{0, 5, 4, 3, 2, 1}, {6, 7, 8, 9, 10, 11}, {0, 1, 7, 6}, {1, 2, 8, 7}, {2, 3, 9, 8}, {3, 4, 10, 9},
     {4, 5, 11, 10}, {5, 0, 6, 11}}};

GL_SHARED uint4 sorted_key(uint a, uint b, uint c, uint d) {
  /* a network of five compare-exchanges sorts four values */
  uint t;
#define GL_CX(x, y) \
  if (x > y) {      \
    t = x;          \
    x = y;          \
    y = t;          \
  }
  GL_CX(a, b) GL_CX(c, d) GL_CX(a, c) GL_CX(b, d) GL_CX(b, c)
#undef GL_CX
  return (uint4)(a, b, c, d);
}

/* cell_type: T_* per cell; cell_first: the cell's first corner in corners;
   entry_first: the cell's first slot (cells of a type get that type's
   largest entry count). Unused slots get key.x = GL_NO_NODE. */
__kernel void face_entries(const uint n_cells, __global const uchar* cell_type, __global const uint* cell_first,
                           __global const uint* corners, __global const uint* entry_first, __global uint4* keys,
                           __global uint4* cyclic, __global uint* entry_cell) {
  const uint c = get_global_id(0);
  if (c >= n_cells) return;
  const int t = cell_type[c];
  __global const uint* cn = corners + cell_first[c];
  uint slot = entry_first[c];
  const uint end = entry_first[c + 1];
  for (int f = 0; f < 8 && kFaceSize[t][f] > 0; ++f) {
    const int size = kFaceSize[t][f];
    uint v[6];
    int m = 0;
    for (int k = 0; k < size; ++k) {
      const uint node = cn[kFaceNodes[t][f][k]];
      if (m == 0 || v[m - 1] != node) v[m++] = node;
    }
    while (m > 1 && v[m - 1] == v[0]) --m; /* cyclic: the last may repeat the first */
    if (m < 3) continue;
    int low = 0;
    for (int k = 1; k < m; ++k) low = v[k] < v[low] ? k : low;
    uint r[6];
    for (int k = 0; k < m; ++k) r[k] = v[(low + k) % m];
    if (m <= 4) {
      const uint d = m == 4 ? r[3] : r[2];
      keys[slot] = sorted_key(r[0], r[1], r[2], m == 4 ? r[3] : GL_NO_NODE);
      cyclic[slot] = (uint4)(r[0], r[1], r[2], d);
      entry_cell[slot] = c;
      ++slot;
    } else {
      for (int k = 1; k + 1 < m; ++k) { /* fan from the smallest node */
        keys[slot] = sorted_key(r[0], r[k], r[k + 1], GL_NO_NODE);
        cyclic[slot] = (uint4)(r[0], r[k], r[k + 1], r[k + 1]);
        entry_cell[slot] = c;
        ++slot;
      }
    }
  }
  for (; slot < end; ++slot) {
    keys[slot] = (uint4)(GL_NO_NODE, GL_NO_NODE, GL_NO_NODE, GL_NO_NODE);
    entry_cell[slot] = c;
  }
}

/* Counting sort by the key's smallest node. */
__kernel void entry_count(const uint n_entries, __global const uint4* keys, __global uint* bucket_counts) {
  const uint e = get_global_id(0);
  if (e >= n_entries) return;
  const uint n = keys[e].x;
  if (n != GL_NO_NODE) atomic_inc(&bucket_counts[n]);
}

__kernel void entry_fill(const uint n_entries, __global const uint4* keys, __global const uint* bucket_offsets,
                         __global uint* bucket_cursors, __global uint* buckets) {
  const uint e = get_global_id(0);
  if (e >= n_entries) return;
  const uint n = keys[e].x;
  if (n != GL_NO_NODE) buckets[bucket_offsets[n] + atomic_inc(&bucket_cursors[n])] = e;
}

/* Per entry: 1 in first when it represents its face (the lowest slot with
   its key), with the face's kind; the lowest cell of a face shared by three
   or more cells goes to *non_manifold_cell (atomic min). */
__kernel void face_match(const uint n_entries, __global const uint4* keys, __global const uint* bucket_offsets,
                         __global const uint* bucket_counts, __global const uint* buckets,
                         __global const uint* entry_cell, __global uint* first, __global int* kind,
                         __global uint* non_manifold_cell) {
  const uint e = get_global_id(0);
  if (e >= n_entries) return;
  const uint4 k = keys[e];
  first[e] = 0;
  if (k.x == GL_NO_NODE) return;
  const uint b0 = bucket_offsets[k.x], nb = bucket_counts[k.x];
  uint same = 0, lowest = e, lowest_cell = entry_cell[e];
  for (uint i = 0; i < nb; ++i) {
    const uint o = buckets[b0 + i];
    const uint4 ko = keys[o];
    if (ko.y == k.y && ko.z == k.z && ko.w == k.w) {
      ++same;
      lowest = min(lowest, o);
      lowest_cell = min(lowest_cell, entry_cell[o]);
    }
  }
  if (same >= 3) atomic_min(non_manifold_cell, lowest_cell);
  if (lowest == e) {
    first[e] = 1;
    kind[e] = same == 2 ? GL_FACE_INTERNAL : GL_FACE_EXTERNAL;
  }
}

/* The representatives, numbered by the exclusive scan of first. */
__kernel void face_write(const uint n_entries, __global const uint* first, __global const uint* face_index,
                         __global const uint4* cyclic, __global const int* kind, __global GlFace* faces) {
  const uint e = get_global_id(0);
  if (e >= n_entries || !first[e]) return;
  const uint4 v = cyclic[e];
  GlFace f;
  f.v[0] = v.x;
  f.v[1] = v.y;
  f.v[2] = v.z;
  f.v[3] = v.w;
  f.meta = GL_META(0, kind[e]);
  faces[face_index[e]] = f;
}

/* A block's faces into the global face list: node ids and block number
   offset to their global values. */
__kernel void place_faces(const uint n_faces, __global const GlFace* local_faces, const uint node_first,
                          const uint face_first, const uint block, __global GlFace* faces) {
  const uint i = get_global_id(0);
  if (i >= n_faces) return;
  GlFace f = local_faces[i];
  for (int c = 0; c < 4; ++c) f.v[c] += node_first;
  f.meta = GL_META(block, GL_META_KIND_WORD(f.meta));
  faces[face_first + i] = f;
}
