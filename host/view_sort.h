#pragma once
// The parallel view sort (thesis 5.3, kernels/view_sort.cl): every face into
// the buckets of the tiles its screen box touches, faces with no sample
// point in their box culled. Count with atomics, allocate by exclusive scan
// (host/scan.h), fill; over the block ranges given, so blocks outside the
// view cost nothing.
#include <cstdint>
#include <string>
#include <vector>

#include "host/cl_runtime.h"
#include "host/grid_setup.h"
#include "host/shared_types.h"

namespace gridlight {

// How the view sort's count and order passes divide the faces of some block
// ranges (kernels/view_sort.cl): chunks of GL_COUNT_CHUNK faces, numbered
// across the ranges, in `stripes` stripes of `stripe_chunks` consecutive
// chunks, one work-group each. ranges[r]: first face, face count, first
// chunk, 0.
struct ChunkPlan {
  std::vector<cl_uint4> ranges;
  uint32_t chunks = 0, stripes = 1, stripe_chunks = 1;
};
// Stripes of at least min_stripe_chunks chunks where there are enough (at
// most ViewSort::kMaxStripes of them).
ChunkPlan plan_chunks(const std::vector<BlockRange>& blocks, uint32_t min_stripe_chunks);

struct ViewSortResult {
  uint64_t faces_in_image = 0;  // faces with at least one tile
  uint64_t references = 0;      // face references in all buckets
  double t_count = 0, t_allocate = 0, t_fill = 0;  // milliseconds
  // The largest over tiles of the samples of its faces' boxes inside it per
  // sample of the tile: a bound, in practice, on a tile's longest list.
  double max_box_density = 0;
};

class ViewSort {
 public:
  // Bins of the faces' front-to-back order (kernels/view_sort.cl).
  static constexpr uint32_t kDepthBins = GL_DEPTH_BINS;
  static_assert(kDepthBins <= 65536, "a face's depth bin is stored in 16 bits");
  // At most this many stripes (count and order work-groups), each of at
  // least kStripeChunks chunks where the faces allow: the per-stripe bin
  // counts are kDepthBins x stripes words.
  static constexpr uint32_t kMaxStripes = 128, kStripeChunks = 256;

  // min_stripe_chunks: see plan_chunks (tests give small ones, for many
  // stripes on small grids).
  ViewSort(ClQueue& q, uint64_t face_slots, uint32_t min_stripe_chunks = kStripeChunks);
  // Kernels for the nodes' projection and precision: -DGL_PERSPECTIVE and/or
  // -DGL_DOUBLE (before the first run).
  void set_geometry(const std::string& geometry_options);

  // Sorts the faces of `blocks` for frame `fr` (image, tiles, samples);
  // nodes as transform.cl writes them. [depth_lo, depth_hi]: the range of
  // the nodes' list depth (orthographic: the depth from the centre plane;
  // perspective: -camera z) that the front-to-back order resolves; depths
  // outside it count as its ends (the order is only coarser, never wrong).
  ViewSortResult run(const DeviceBuffer<GlFace>& faces, const cl::Buffer& nodes, const GlFrame& fr,
                     const std::vector<BlockRange>& blocks, float depth_lo = 0, float depth_hi = 0);

  // After run(): per tile its face count, its bucket's offset into refs().
  DeviceBuffer<uint32_t>& counts() { return counts_; }
  DeviceBuffer<uint32_t>& offsets() { return offsets_; }
  DeviceBuffer<uint32_t>& areas() { return areas_; }  // per tile: samples of its faces' boxes inside it
  DeviceBuffer<uint32_t>& refs() { return refs_; }
  // Per face slot of a face in the image: its tile rectangle, packed
  // x0 | y0 << 16, x1 | y1 << 16 (other slots: not written).
  DeviceBuffer<cl_uint2>& rects() { return rects_; }
  // After run(): the faces in the image (faces_in_image of them), nearest first.
  DeviceBuffer<uint32_t>& order() { return order_; }

 private:
  ClQueue& q_;
  uint32_t min_stripe_chunks_;
  std::string geometry_;
  cl::Kernel count_, order_kernel_, fill_;
  size_t n_tiles_ = 0;
  DeviceBuffer<cl_uint2> rects_;
  DeviceBuffer<uint32_t> counts_, offsets_, cursors_, refs_, stats_, areas_;
  DeviceBuffer<uint16_t> bins_;   // per face slot: its bin of nearest depth (16 bits: 2 bytes per face)
  DeviceBuffer<uint32_t> masks_;  // per chunk of GL_COUNT_CHUNK faces (ChunkPlan): those in the image, a bit each
  DeviceBuffer<cl_uint4> ranges_;  // ChunkPlan::ranges
  // faces in the image, front to back; per bin and stripe (bin-major) their count, their first slot
  DeviceBuffer<uint32_t> order_, bin_counts_, bin_offsets_;
  DeviceBuffer<cl_uint2> order_rects_;                       // their tile rectangles, packed, in that order
};

}  // namespace gridlight
