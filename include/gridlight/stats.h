#pragma once
// SPEC 8's measures of one frame, the seed's tables 2.1, 6.2 and 6.3.
#include <cstdint>
#include <string>
#include <vector>

namespace gridlight {

struct RenderStats {
  // Wall time per phase, milliseconds. prepare: the renderer's set-up (grid
  // setup, uploads, kernel builds), counted once.
  double t_prepare = 0, t_grid_setup = 0, t_transform = 0, t_sort_count = 0, t_sort_allocate = 0, t_sort_fill = 0,
         t_task_order = 0, t_render = 0, t_composite = 0, t_total = 0;
  uint64_t faces_total = 0, faces_culled = 0, faces_in_image = 0;
  uint64_t face_references = 0;
  double bucket_ratio = 0;
  uint64_t largest_task = 0;
  uint64_t tiles = 0, tiles_nonempty = 0;
  double empty_pixels_percent = 0;
  double depth_complexity = 0;  // intersections per non-empty sample
  uint64_t intersections = 0;
  std::vector<uint64_t> tile_cost_histogram;  // tiles by face count: [0], [1,2), [2,4), [4,8), ...
  uint32_t workers = 0;
  std::vector<double> worker_busy_ms;  // estimated from work shares (kernels cannot read a clock)
  double r_n_ms = 0, b_n_percent = 0;
  uint64_t list_capacity = 0, tiles_rerendered = 0;  // intersection-list overflow handling
  // The image in horizontal bands of band_rows rows (whole tile rows) when
  // it does not fit the device memory at once; 1: the whole image.
  uint32_t bands = 1, band_rows = 0;
  // The grid in batches of blocks or slabs of blocks, their lists merged per
  // sample, when its faces, nodes and buckets do not fit the device memory at
  // once; 1: in core. batch_slots: face slots of the largest batch.
  uint32_t batches = 1;
  uint64_t batch_slots = 0;
  double t_merge = 0;  // ms: merging the batches' lists and compositing them
  std::vector<std::string> skipped;   // what the scene did not need
  std::vector<std::string> warnings;  // one line each
  std::string device;

  // Two-phase mode. two_phase: this frame sampled for it (render_keep_lists)
  // or re-composited (recomposite); lists_kept: every sample's list is on the
  // device, so recomposite() composites alone; otherwise list_bytes were
  // over budget_bytes and transfer-function changes render in full.
  bool two_phase = false, lists_kept = false, recomposited = false;
  uint64_t list_bytes = 0, budget_bytes = 0;
  double t_two_phase_store = 0;

  std::string two_phase_note() const;  // one line; "" when not two_phase
  std::string to_text() const;
  std::string to_json() const;  // a JSON object, for --stats-json
};

}  // namespace gridlight
