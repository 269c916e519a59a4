#pragma once
// Tile rendering (thesis 5.4-5.5, kernels/render_tiles.cl): persistent
// work-groups take tiles in the task order, cover each tile's faces from a
// local-memory face/edge/span cache, and sort and composite every sample's
// intersection list. A tile whose lists outgrow their capacity is rendered
// again with a larger one, so no crossing is ever dropped.
#include <cstdint>
#include <string>

#include "gridlight/renderer.h"
#include "host/cl_runtime.h"
#include "host/transfer_function.h"

namespace gridlight {

// The image as the kernels write it: premultiplied RGBA, Z and N per pixel.
struct DeviceImage {
  int width = 0, height = 0;
  DeviceBuffer<float> rgba, z, n;
  // (Re)allocates for width x height; throws DeviceError when it cannot fit.
  void resize(ClQueue& q, int width, int height);
  // Whether width x height fits the device (and, on a CPU, the host), with
  // `share` (0..1] of the device memory left for everything else.
  static bool fits(ClQueue& q, int width, int height, double share = 1.0);
  Image download(ClQueue& q) const;
};

// What the tile kernel runs: a full frame, or one of the two-phase passes.
enum class TilePass {
  Composite = 0,   // sort and composite every sample
  CountLists = 1,  // ... and write each sample's list length
  StoreLists = 2,  // sort and store each sample's list (no compositing)
  CountOnly = 3,   // only write each sample's list length (no sorting, no image)
  StoreAllocated = 4,  // sort and store each list where an atomic cursor puts it, with its length and offset
};

// Everything one frame's tile pass reads besides what TileRenderer owns.
struct TileInputs {
  const cl::Buffer* faces = nullptr;
  const cl::Buffer* nodes = nullptr;
  GlFrame frame{};
  double t_center = 0, pix_per_unit = 1;
  DeviceBuffer<uint32_t>* order = nullptr;  // tiles, largest first
  size_t tasks = 0;
  DeviceBuffer<uint32_t>* counts = nullptr;  // view sort: faces per tile, bucket offsets, references
  DeviceBuffer<uint32_t>* offsets = nullptr;
  DeviceBuffer<uint32_t>* refs = nullptr;
  const DeviceTransferFunction* tf = nullptr;
  const DeviceBuffer<cl_float>* wall_colors = nullptr;
  DeviceImage* image = nullptr;
  // Two-phase passes: per-sample list lengths and offsets, the kept lists.
  DeviceBuffer<uint32_t>* sample_counts = nullptr;
  DeviceBuffer<uint32_t>* sample_offsets = nullptr;
  DeviceBuffer<uint8_t>* store = nullptr;
  DeviceBuffer<uint32_t>* store_cursor = nullptr;  // StoreAllocated: {entries taken, entries the store holds}
  // List entries per sample the view sort expects the longest list to need
  // (its largest box density): the lists start that long where the device
  // memory allows, so that tiles are not rendered twice.
  double expected_list = 0;
};

struct TileRun {
  uint64_t tiles_rerendered = 0;
  uint32_t capacity = 0;  // list entries per sample at the end of the frame
};

template <class Real>
class TileRenderer {
 public:
  explicit TileRenderer(ClQueue& q);
  // Kernels for a tile side, samples per pixel side and geometry options
  // (-DGL_PERSPECTIVE, -DGL_DOUBLE), and the work-group count for n_tiles.
  // Throws InputError naming render.tile when the device cannot run such a
  // tile (work-items, local memory).
  void configure(int tile, int spp_side, const std::string& geometry_options, size_t n_tiles, uint32_t workers);

  // Runs `pass` over every task; progress (may be empty) gets 0.1 .. 1 and
  // can cancel (throws Cancelled between batches).
  TileRun run(TilePass pass, const TileInputs& in, const ProgressFn& progress);

  uint32_t groups() const { return groups_; }
  // After run(): per tile (crossings, non-empty samples), per group its face references.
  std::vector<uint32_t> tile_stats() const { return tile_stats_.download(q_, "tile statistics"); }
  std::vector<uint32_t> group_work() const { return work_.download(q_, "worker work"); }

 private:
  void run_batches(TilePass pass, const TileInputs& in, DeviceBuffer<uint32_t>& tasks, size_t n_tasks,
                   const ProgressFn& progress);
  cl::Kernel& kernel(TilePass pass);
  // Bytes of all workers' intersection lists at `capacity` entries per sample.
  uint64_t list_bytes(uint32_t capacity) const;

  ClQueue& q_;
  std::string options_;  // of the Composite pass
  int tile_ = 0, spp_side_ = 1;
  cl::Kernel kernels_[5];
  uint32_t groups_ = 1;
  uint32_t capacity_ = 256;
  size_t n_tiles_ = 0;
  DeviceBuffer<uint32_t> next_, need_, tile_stats_, work_, dummy_;
  DeviceBuffer<uint8_t> scratch_;
};

}  // namespace gridlight
