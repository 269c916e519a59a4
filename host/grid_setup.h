#pragma once
// Grid setup on the device: the face list of every curvilinear block (SPEC 1,
// 2), through kernels/face_setup.cl.
#include <cstdint>
#include <vector>

#include "host/cl_runtime.h"
#include "host/shared_types.h"
#include "io/grid.h"

namespace gridlight {

struct FaceCounts {
  uint64_t slots = 0, internal = 0, external = 0, wall = 0, none = 0;
  uint64_t existing() const { return internal + external + wall; }
};

struct DeviceGrid {
  std::vector<GlBlock> blocks;
  uint64_t node_count = 0;
  uint64_t face_slots = 0;  // all i, j, k faces, kind NONE included
  DeviceBuffer<GlFace> faces;
};

// Face slots of a block: ni(nj-1)(nk-1) + (ni-1)nj(nk-1) + (ni-1)(nj-1)nk.
uint64_t face_slot_count(const StructuredBlock& b);
// Block descriptors with node and face offsets; throws InputError when the
// grid has more nodes or faces than 32-bit indices can hold.
std::vector<GlBlock> describe_blocks(const StructuredGrid& grid);

DeviceGrid setup_faces(ClRuntime& rt, const StructuredGrid& grid);
FaceCounts count_faces(const std::vector<GlFace>& faces);

}  // namespace gridlight
