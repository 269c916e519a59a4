#include "gridlight/bench.h"

#include <algorithm>
#include <chrono>
#include <fstream>

#include <nlohmann/json.hpp>

namespace gridlight {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

long peak_rss_kib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  return -1;
}

}  // namespace

std::string run_bench(Device& device, const Scene& scene, const SceneData& data, const BenchOptions& options,
                      const RenderOptions& render_options) {
  const int repeat = std::max(1, options.repeat);
  Renderer renderer(device, scene, data, render_options);
  const RenderResult warm = renderer.render();
  std::vector<double> transform, sort, sort_count, sort_allocate, sort_fill, order, render, frame, frame_wall;
  std::vector<double> batch_setup, merge;  // a grid in batches: per-frame set-up of the batches, and the merges
  uint64_t rerendered_frames = 0, rerendered_views = 0;  // most tiles rendered twice in a frame
  for (int r = 0; r < repeat; ++r) {
    const auto t = Clock::now();
    const RenderResult res = renderer.render();
    frame_wall.push_back(ms_since(t));
    const RenderStats& s = res.stats;
    transform.push_back(s.t_transform);
    sort.push_back(s.t_sort_count + s.t_sort_allocate + s.t_sort_fill);
    sort_count.push_back(s.t_sort_count);
    sort_allocate.push_back(s.t_sort_allocate);
    sort_fill.push_back(s.t_sort_fill);
    order.push_back(s.t_task_order);
    render.push_back(s.t_render);
    frame.push_back(s.t_total);
    rerendered_frames = std::max<uint64_t>(rerendered_frames, s.tiles_rerendered);
    if (s.batches > 1) {  // as the statistics count: one batch is in core
      batch_setup.push_back(s.t_grid_setup);
      merge.push_back(s.t_merge);
    }
  }
  // View changes: set_view with the camera turned a step further, then a
  // frame, timed together as a user's rotation costs; then the same view
  // again, so that each view change is set beside a repeated frame of its
  // own view (the views differ in how much of the grid they show).
  std::vector<double> view_change, view_repeat, ratio;
  CameraSpec cam = scene.camera;
  for (int r = 0; r < repeat; ++r) {
    cam = orbit_camera(cam, renderer.live_box(), options.rotate_degrees);
    auto t = Clock::now();
    renderer.set_view(cam, scene.image);
    rerendered_views = std::max<uint64_t>(rerendered_views, renderer.render().stats.tiles_rerendered);
    view_change.push_back(ms_since(t));
    t = Clock::now();
    renderer.render();
    view_repeat.push_back(ms_since(t));
    ratio.push_back(view_change.back() / view_repeat.back());
  }
  renderer.set_view(scene.camera, scene.image);
  const long peak_frames_kib = peak_rss_kib();

  // Two-phase: sample once keeping the lists, then time transfer-function-only
  // re-composites (same transfer function: the same work as any other).
  const RenderResult kept = renderer.render_keep_lists();
  std::vector<double> tf_only, tf_composite;
  if (kept.stats.lists_kept) {
    renderer.recomposite();
    for (int r = 0; r < repeat; ++r) {
      renderer.set_transfer_function(scene.transfer_function);
      const RenderStats st = renderer.recomposite().stats;
      tf_only.push_back(st.t_total);
      tf_composite.push_back(st.t_composite);
    }
  }
  nlohmann::json j;
  j["scene"] = options.scene_name;
  j["overrides"] = options.overrides;
  j["device"] = device.info().name + " (" + device.info().platform + ", " + device.info().driver + ")";
  j["repeat"] = repeat;
  j["prepare_ms"] = warm.stats.t_prepare;
  j["median_ms"] = {{"transform", median(transform)}, {"view_sort", median(sort)}, {"task_order", median(order)},
                    {"render", median(render)},       {"frame", median(frame)},   {"frame_wall", median(frame_wall)},
                    {"view_change", median(view_change)}, {"view_change_repeat", median(view_repeat)}};
  if (!tf_only.empty()) {
    j["median_ms"]["tf_only"] = median(tf_only);
    j["median_ms"]["tf_composite"] = median(tf_composite);
  }
  j["median_ms"]["view_sort_count"] = median(sort_count);
  j["median_ms"]["view_sort_allocate"] = median(sort_allocate);
  j["median_ms"]["view_sort_fill"] = median(sort_fill);
  if (!batch_setup.empty()) {
    j["median_ms"]["batch_setup"] = median(batch_setup);
    j["median_ms"]["merge"] = median(merge);
  }
  // The fastest of each, for A/B comparisons on a shared machine (other
  // tenants only ever add time).
  auto fastest = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); };
  j["min_ms"] = {{"render", fastest(render)}, {"frame", fastest(frame)}};
  if (!tf_only.empty()) j["min_ms"]["tf_only"] = fastest(tf_only);
  // Median over the rotated views of (view change) / (repeated frame of that view).
  j["view_change_per_frame"] = median(ratio);
  j["tiles_rerendered_max"] = {{"frame", rerendered_frames}, {"view_change", rerendered_views}};
  j["rotate_degrees"] = options.rotate_degrees;
  j["two_phase"] = kept.stats.two_phase_note();
  j["two_phase_list_mib"] = double(kept.stats.list_bytes) / (1024.0 * 1024.0);
  j["peak_rss_mib"] = double(peak_frames_kib) / 1024.0;
  j["peak_rss_two_phase_mib"] = double(peak_rss_kib()) / 1024.0;
  j["image"] = std::to_string(scene.image.width) + "x" + std::to_string(scene.image.height);
  j["faces_in_image"] = warm.stats.faces_in_image;
  j["face_references"] = warm.stats.face_references;
  j["depth_complexity"] = warm.stats.depth_complexity;
  return j.dump(2) + "\n";
}

}  // namespace gridlight
