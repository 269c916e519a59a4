#pragma once
// Rendering in batches (docs/DESIGN.md, "Batches"): each batch's samples'
// sorted intersection lists (a KeptLists after its StoreLists pass) are
// merged, per sample in SPEC 6's order, into the lists of the batches before
// (kernels/merge_lists.cl); the merged lists are composited once, and kept,
// so a transfer-function change only re-composites them. The one place that
// merges.
#include <cstdint>
#include <string>
#include <vector>

#include "host/render_tiles.h"
#include "host/two_phase.h"

namespace gridlight {

template <class Real>
class MergedLists {
 public:
  explicit MergedLists(ClQueue& q) : q_(q) {}
  // For a view of `samples` samples; kernels for its options. Drops the lists.
  void set_view(size_t samples, int spp_side, const std::string& geometry_options);
  // A frame starts: no batch merged yet. expected_hits: the merged lists'
  // length the frame before (0: unknown), so both stores are sized once.
  void clear(uint64_t expected_hits = 0);
  bool kept() const { return kept_; }
  void mark_kept() { kept_ = true; }

  // Merges a batch's stored lists. runs: (place in the batch's face list,
  // global face index) of each run of consecutive faces, ascending; in: the
  // batch's faces and nodes and the frame (for shading its walls). Throws
  // DeviceError when the merged lists do not fit the device.
  void add(KeptLists<Real>& batch, const std::vector<cl_uint2>& runs, const TileInputs& in);
  uint64_t intersections() const { return total_; }
  // Samples with a non-empty merged list.
  uint64_t nonempty_samples() const;

  // Composites every pixel from the merged lists into in.image (faces and
  // nodes are not read).
  void composite(const TileInputs& in);

 private:
  ClQueue& q_;
  size_t samples_ = 0;
  std::string options_;
  cl::Kernel add_counts_, merge_, composite_;
  bool kept_ = false, empty_ = true;
  uint64_t total_ = 0;
  // The merged lists so far (acc) and the next ones (next).
  DeviceBuffer<uint32_t> counts_, offsets_, next_counts_, next_offsets_;
  DeviceBuffer<uint8_t> store_, next_store_;
  DeviceBuffer<Real> shade_, next_shade_;
  void grow(DeviceBuffer<uint8_t>& store, uint64_t bytes);
};

}  // namespace gridlight
