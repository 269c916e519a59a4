#pragma once
// The renderer (thesis chapter 5 as OpenCL kernels): view transform, parallel
// view sort into tile buckets, largest-first task order, and tile rendering
// with local-memory face caches, producing the image SPEC.md defines.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/cl_runtime.h"
#include "host/scene_data.h"
#include "io/image_io.h"
#include "io/scene.h"

namespace gridlight {

// SPEC 8 measures of one frame.
struct RenderStats {
  // Wall time per phase, milliseconds.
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
  std::vector<double> worker_busy_ms;
  double r_n_ms = 0, b_n_percent = 0;
  uint64_t list_capacity = 0, tiles_rerendered = 0;  // intersection-list overflow handling
  std::vector<std::string> skipped;   // what the scene did not need
  std::vector<std::string> warnings;  // one line each, shown unless --quiet
  std::string device;
  // Two-phase mode: memory of the kept lists, its budget, what happened.
  uint64_t two_phase_list_bytes = 0, two_phase_budget_bytes = 0;
  double t_two_phase_store = 0;
  std::string two_phase_note;

  nlohmann::json to_json() const;
  std::string to_text() const;
};

struct RenderResult {
  Image image;
  RenderStats stats;
};

// Progress callback: fraction done in [0, 1].
using ProgressFn = std::function<void(double)>;

class RendererBase;

// Grid setup, uploads and kernel builds happen once in the constructor;
// render() runs one frame (transform, view sort, task order, tiles).
class Renderer {
 public:
  Renderer(ClRuntime& rt, const Scene& scene, const SceneData& data);
  ~Renderer();
  RenderResult render(const ProgressFn& progress = nullptr);
  // Two-phase mode (thesis 5.5.4): render and keep every sample's sorted
  // intersection list on the device (when they fit; stats say which) ...
  RenderResult render_keep_lists(const ProgressFn& progress = nullptr);
  // ... then re-composite for a new transfer function, optical model or
  // termination without sampling again. Bit-identical to a full render with
  // the same settings. Without kept lists it renders in full.
  RenderResult recomposite(const TransferFunctionSpec& tf, const std::string& optical_model, double termination);

 private:
  std::unique_ptr<RendererBase> impl_;
};

RenderResult render_scene(ClRuntime& rt, const Scene& scene, const SceneData& data,
                          const ProgressFn& progress = nullptr);

// The camera the scene resolves to (SPEC 3 automatic camera, SPEC 4 basis).
struct ResolvedCamera {
  bool perspective = false;
  double position[3], focal[3], u[3], v[3], w[3];
  double parallel_scale = 1, view_angle = 30;
};
// Throws InputError naming camera.* keys on a degenerate camera.
ResolvedCamera resolve_camera(const CameraSpec& spec, const std::array<double, 6>& live_box);

}  // namespace gridlight
