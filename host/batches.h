#pragma once
// Rendering in batches (docs/DESIGN.md, "Batches"): when the faces, nodes and
// buckets of the whole grid do not fit the device, the visible blocks are
// taken a batch at a time, a block too large for one batch in slabs of its
// layers (FaceSource::layers). Each batch is set up like a grid of its own
// (faces, walls) with nodes and faces numbered in its own lists, in global
// order; the runs map its faces back to global face indices.
#include <cstdint>
#include <string>
#include <vector>

#include "host/face_source.h"
#include "host/grid_setup.h"

namespace gridlight {

// Part [l0, l1) of source `source`'s layers, and where it goes in its batch.
struct BatchPart {
  size_t source = 0;
  uint32_t l0 = 0, l1 = 0;
  uint64_t node_first = 0, node_count = 0;  // block-local
  uint64_t slots = 0;
  uint32_t batch_node_first = 0, batch_face_first = 0;
};

struct Batch {
  std::vector<BatchPart> parts;
  uint64_t nodes = 0, slots = 0;
};

// What one batch may hold.
struct BatchLimits {
  uint64_t max_slots = 0, max_nodes = 0;  // 0: no limit
  uint64_t max_bytes = 0;                 // of bytes_per_slot * slots + bytes_per_node * nodes; 0: no limit
  uint64_t bytes_per_slot = 0, bytes_per_node = 0;
  std::string device_note;  // what the device allows, for the error below
};

// Batches of the `visible` sources, in order, each within `limits`; a
// source's parts in one batch are one part. Throws DeviceError naming the
// block when one layer of it does not fit.
std::vector<Batch> plan_batches(const std::vector<const FaceSource*>& sources, const std::vector<size_t>& visible,
                                const BatchLimits& limits);

// A batch set up on the device: faces (the buffer only grows), the view
// sort's ranges (one per part, batch numbering), and runs (place in the
// batch's face list, global face index) of its consecutive faces.
struct BatchGrid {
  DeviceBuffer<GlFace> faces;
  std::vector<BlockRange> ranges;
  std::vector<cl_uint2> runs;
  FaceCounts counts;  // with count_kinds
};

// Builds `batch`'s faces and marks the scene's walls on them; blocks: every
// source's global range (grid_setup's lay_out_blocks). count_kinds: also
// counts the faces' kinds into out->counts (a download).
void build_batch(ClQueue& q, const std::vector<const FaceSource*>& sources, const std::vector<BlockRange>& blocks,
                 const std::vector<WallSpec>& walls, const Batch& batch, bool count_kinds, BatchGrid* out);

}  // namespace gridlight
