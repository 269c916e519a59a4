#pragma once
// Two-phase mode (thesis 5.5.4): the sampling phase keeps every sample's
// sorted intersection list on the device; kernels/composite.cl re-composites
// them alone when only the transfer function, optical model or termination
// changes.
#include <cstdint>
#include <string>

#include "host/render_tiles.h"

namespace gridlight {

// What every sample's kept or merged lists may take on a device: half its
// memory, in one buffer.
uint64_t list_budget(const DeviceInfo& info);
// Whether `hits` list entries of `hit_bytes` each fit list_budget (and the
// 32-bit list offsets).
bool lists_fit(const DeviceInfo& info, uint64_t hits, uint64_t hit_bytes);
// The DeviceError of lists that do not fit: `what` ("the intersection lists
// of ..."), their crossings and size.
DeviceError lists_too_large(const DeviceInfo& info, const std::string& what, uint64_t hits, uint64_t hit_bytes);

// Build options of the re-composite kernel (composite.cl) and of the merge
// kernels beside it: samples per pixel, the geometry's options, and the
// serial option where a work-group's work-items run one after another (the
// re-composite then runs a group's pixels in one loop).
std::string composite_options(const DeviceInfo& info, int spp_side, const std::string& geometry_options);

template <class Real>
class KeptLists {
 public:
  explicit KeptLists(ClQueue& q) : q_(q) {}
  // For a view of `samples` samples; kernels for its options. Drops kept lists.
  void set_view(size_t samples, int spp_side, const std::string& geometry_options);
  // Lists are kept only when they fit half the device memory, at most one buffer.
  uint64_t budget() const { return list_budget(q_.info()); }
  bool kept() const { return kept_; }
  void drop() { kept_ = false; }

  // Allocates the per-sample list lengths and offsets (once per view size).
  void prepare();
  DeviceBuffer<uint32_t>& sample_counts() { return counts_; }
  DeviceBuffer<uint32_t>& sample_offsets() { return offsets_; }
  DeviceBuffer<uint8_t>& store() { return store_; }

  // After a CountLists pass with `intersections` crossings: offsets by scan
  // and the store allocated. False (nothing kept) when they do not fit.
  bool allocate(uint64_t intersections);
  // After the StoreLists pass.
  void mark_kept() { kept_ = true; }
  // For a StoreAllocated pass: a store of `hits` entries, the cursor at
  // {0, hits}. False (nothing allocated) when they do not fit.
  bool allocate_store(uint64_t hits);
  // After a StoreAllocated pass: the entries it took (more than the store
  // holds: run it again after allocate_store of that many).
  uint64_t store_taken();
  DeviceBuffer<uint32_t>& store_cursor() { return cursor_; }

  // Re-composites every pixel from the kept lists into in.image.
  void composite(const TileInputs& in);

  static uint64_t hit_bytes();
  // Runs composite.cl's composite_lists (`kernel`) over lists (store,
  // offsets, counts) into in.image; shade: each sample's first wall's shade
  // (a GL_KNOWN_SHADE build) or an unread buffer.
  static void run_composite(ClQueue& q, cl::Kernel& kernel, const DeviceBuffer<uint8_t>& store,
                            const DeviceBuffer<uint32_t>& offsets, const DeviceBuffer<uint32_t>& counts,
                            const TileInputs& in, const DeviceBuffer<Real>& shade);

 private:
  ClQueue& q_;
  size_t samples_ = 0;
  std::string options_;
  cl::Kernel composite_;
  bool kept_ = false;
  DeviceBuffer<uint32_t> counts_, offsets_;
  DeviceBuffer<uint8_t> store_;
  DeviceBuffer<uint32_t> cursor_;
  DeviceBuffer<Real> no_shade_;  // composite.cl's shade argument, unread without GL_KNOWN_SHADE
};

}  // namespace gridlight
