#pragma once
// What one tab is looking at: the scene, its data and a live Renderer, kept
// across requests so that each frame redoes only what changed (data loaded
// again only when data changes, a new renderer only when walls, geometry,
// precision or tile do, set_view only when the camera or image does, and a
// transfer-function or optical-model change re-composites the kept lists).
// Every path a scene names must lie inside the data root, checked before any
// file is opened. Used by the tab's worker thread only.
#include <array>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "gridlight/dataset.h"
#include "gridlight/device.h"
#include "gridlight/image.h"
#include "gridlight/renderer.h"
#include "server/data_root.h"

namespace gridlight::server {

struct ExplorationOptions;

// InputError naming the key when a path the scene names (data, geometry, a
// ParaView preset) lies outside the root.
void check_scene_paths(const DataRoot& root, const Scene& scene);

class SceneView {
 public:
  SceneView(Device& device, const DataRoot& root, const ExplorationOptions& options);
  ~SceneView();

  // Each returns the "loaded" message: the scene as the page edits it (paths
  // relative to the data root), the resolved and automatic cameras, the
  // scalar's histogram, the outline for the local view and data facts.
  void set_initial(const Scene& scene) { initial_ = std::make_unique<Scene>(scene); }
  nlohmann::json load_initial();
  nlohmann::json load_demo();
  nlohmann::json open_files(const std::string& grid, const std::string& solution, const std::string& scalar,
                            const std::string& format, const std::string& colormap);
  nlohmann::json load_scene_file(const std::string& path);
  nlohmann::json load_scene_text(const std::string& text, const std::string& name);

  struct Frame {
    Image image;
    std::array<double, 3> background{0, 0, 0};
    nlohmann::json header;  // mode, preview, width, height, stats, camera
  };
  // A frame of the page's scene; preview: a quarter of the pixels, 1 spp.
  Frame render(const nlohmann::json& scene, bool preview, const ProgressFn& progress);
  // After a full frame whose lists are not kept: renders it again keeping
  // them (the two-phase first pass), so that the next transfer-function edit
  // re-composites. The worker calls it when the tab is idle; a newer request
  // cancels it through `progress`. Returns whether lists are now kept.
  bool keep_lists(const ProgressFn& progress);
  // Writes the page's scene to `path` (inside the data root, ending in
  // .json), its paths relative to the file's folder; returns "saved".
  nlohmann::json save_scene(const std::string& path, const nlohmann::json& scene);

  void release();  // drops the renderer and data

 private:
  Scene parse_page_scene(const nlohmann::json& scene);
  Scene parse_checked(const std::string& text, const std::string& base_dir, const std::string& name);
  void check_paths(const Scene& scene) const;
  nlohmann::json page_json(const Scene& scene) const;
  // scene_json: page_json(scene), computed once by the caller.
  void ensure(const Scene& scene, const nlohmann::json& scene_json, std::unique_ptr<SceneData> loaded = nullptr);
  nlohmann::json adopt(const Scene& scene, std::unique_ptr<SceneData> loaded = nullptr);

  Device& device_;
  const DataRoot& root_;
  const ExplorationOptions& options_;
  std::unique_ptr<Scene> initial_;
  std::unique_ptr<SceneData> data_;
  std::unique_ptr<Renderer> renderer_;
  std::string data_key_, setup_key_, view_key_;
  bool lists_kept_ = false;
  bool can_keep_lists_ = false;  // the last frame was full, at the current view
  int full_frames_at_view_ = 0;
};

}  // namespace gridlight::server
