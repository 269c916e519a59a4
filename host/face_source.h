#pragma once
// The seam between the kinds of blocks a scene can hold and the pipeline
// that renders them. A FaceSource is one block: it gives the device its nodes
// (positions and which of them are live) and its faces as GlFace records
// (kernels/shared/types.h), numbered in SPEC 6's face order. Everything after
// grid setup (transform, view sort, culling, task order, tile rendering,
// compositing) sees only nodes, GlFace records and block ranges, and never
// the kind of the block they came from.
//
// Kinds: structured (curvilinear) blocks, host/structured_faces.{h,cpp};
// unstructured blocks, host/unstructured_faces.{h,cpp}. Embedded triangle
// meshes plug in the same way (docs/DESIGN.md, "Adding a face source").
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "gridlight/scene.h"
#include "host/cl_runtime.h"
#include "host/shared_types.h"

namespace gridlight {

// A block's nodes in its local order: positions, and the live flag that
// decides whether a node counts for the automatic camera, range and unit
// distance (SPEC 3).
struct NodeSpan {
  const double* x = nullptr;
  const double* y = nullptr;
  const double* z = nullptr;
  size_t count = 0;
  const int32_t* iblank = nullptr;  // when set: 0 marks a blanked node (structured)
  const uint8_t* used = nullptr;    // when set: 0 marks a node no 3D cell uses (unstructured)
  bool live(size_t n) const { return (iblank == nullptr || iblank[n] != 0) && (used == nullptr || used[n] != 0); }
};

// Where a block's nodes and faces go in the global lists.
struct FacePlacement {
  uint32_t node_first = 0;  // global index of the block's node 0
  uint32_t face_first = 0;  // global index of the block's first face slot
  uint32_t block = 0;       // global block number (GL_META_BLOCK of GlFace.meta)
};

// A run of a block's face slots, block-local.
struct SlotRun {
  uint64_t first = 0, count = 0;
};

class FaceSource {
 public:
  virtual ~FaceSource() = default;
  // "structured", ...: for messages.
  virtual std::string kind() const = 0;
  virtual NodeSpan nodes() const = 0;
  // Work that must happen on the device before face_slots() is known (an
  // unstructured block finds its faces); called once, before face_slots().
  // What it finds is a cache of the source's own data, hence const.
  virtual void prepare(ClQueue& q) const { (void)q; }
  // Face slots the block writes; a slot of kind GL_FACE_NONE holds no face.
  virtual uint64_t face_slots() const = 0;
  // Writes faces[at.face_first .. at.face_first + face_slots()) on the
  // device: global node indices (at.node_first + local index, cyclic order,
  // smallest first), block at.block, kind INTERNAL / EXTERNAL / NONE.
  virtual void build_faces(ClQueue& q, DeviceBuffer<GlFace>& faces, const FacePlacement& at) const = 0;
  // Marks the block's faces that scene wall `wall` (key: "walls.N") names as
  // GL_WALL_KIND(wall_index); `faces` points at the block's first slot on the
  // host. A kind without wall surfaces throws InputError naming the key.
  virtual void mark_wall(const WallSpec& wall, const std::string& key, uint32_t wall_index, GlFace* faces) const {
    (void)wall_index;
    (void)faces;
    check_wall(wall, key);
  }
  // Throws mark_wall's InputError for a wall this kind of block cannot have.
  virtual void check_wall(const WallSpec& wall, const std::string& key) const {
    throw InputError(key + ".block: block " + std::to_string(wall.block) + " is " + kind() +
                     "; walls name surfaces of structured blocks");
  }

  // The block in parts, for a render in batches (docs/DESIGN.md, "Batches"):
  // part [l0, l1) of its layers() layers (a structured block: cell layers
  // along k; other kinds: one layer, the whole block). Parts that tile the
  // block hold each face slot once, with the kind it has in the whole block.
  virtual uint32_t layers() const { return 1; }
  // Its nodes, block-local: {first, count}; and its face slots as runs of
  // the block's slots, ascending (a part's slots are numbered run after run).
  virtual std::pair<uint64_t, uint64_t> part_nodes(uint32_t l0, uint32_t l1) const {
    (void)l0;
    (void)l1;
    return {0, nodes().count};
  }
  virtual std::vector<SlotRun> part_runs(uint32_t l0, uint32_t l1) const {
    (void)l0;
    (void)l1;
    return {{0, face_slots()}};
  }
  uint64_t part_slots(uint32_t l0, uint32_t l1) const {
    uint64_t n = 0;
    for (const SlotRun& r : part_runs(l0, l1)) n += r.count;
    return n;
  }
  // build_faces for a part: at.node_first is the index its first node
  // (part_nodes().first) gets, at.face_first its first slot's.
  virtual void build_part(ClQueue& q, DeviceBuffer<GlFace>& faces, const FacePlacement& at, uint32_t l0,
                          uint32_t l1) const {
    (void)l0;
    (void)l1;
    build_faces(q, faces, at);
  }
  // mark_wall for a part: `faces` points at its first slot on the host.
  virtual void mark_wall_part(const WallSpec& wall, const std::string& key, uint32_t wall_index, GlFace* faces,
                              uint32_t l0, uint32_t l1) const {
    (void)l0;
    (void)l1;
    mark_wall(wall, key, wall_index, faces);
  }
};

}  // namespace gridlight
