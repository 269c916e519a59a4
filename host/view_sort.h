#pragma once
// The parallel view sort (thesis 5.3, kernels/view_sort.cl): every face into
// the buckets of the tiles its screen box touches, faces with no sample
// point in their box culled. Count with atomics, allocate by exclusive scan
// (host/scan.h), fill; per block range, so blocks outside the view cost
// nothing.
#include <cstdint>
#include <string>
#include <vector>

#include "host/cl_runtime.h"
#include "host/grid_setup.h"

namespace gridlight {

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
  static constexpr uint32_t kDepthBins = 16384;
  static_assert(kDepthBins <= 65536, "a face's depth bin is stored in 16 bits");

  ViewSort(ClQueue& q, uint64_t face_slots);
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
  // Per face slot: its tile rectangle, packed x0 | y0 << 16, x1 | y1 << 16 (empty: x0 > x1).
  DeviceBuffer<cl_uint2>& rects() { return rects_; }
  // After run(): the faces in the image (faces_in_image of them), nearest first.
  DeviceBuffer<uint32_t>& order() { return order_; }

 private:
  ClQueue& q_;
  std::string geometry_;
  cl::Kernel count_, order_kernel_, fill_;
  size_t n_tiles_ = 0;
  DeviceBuffer<cl_uint2> rects_;
  DeviceBuffer<uint32_t> counts_, offsets_, cursors_, refs_, stats_, areas_;
  DeviceBuffer<uint16_t> bins_;   // per face slot: its bin of nearest depth (16 bits: 2 bytes per face)
  DeviceBuffer<uint32_t> masks_;  // per chunk of GL_COUNT_CHUNK faces of a range: those in the image, a bit each
  DeviceBuffer<uint32_t> order_, bin_counts_, bin_offsets_;  // faces in the image, front to back
  DeviceBuffer<cl_uint2> order_rects_;                       // their tile rectangles, packed, in that order
};

}  // namespace gridlight
