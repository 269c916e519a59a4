#pragma once
// The renderer (thesis chapter 5 as OpenCL kernels): view transform, parallel
// view sort into tile buckets, largest-first task order, and tile rendering
// with local-memory face caches, producing the image SPEC.md defines.
//
// A Renderer is built once per dataset and device: grid setup, uploads and
// kernel builds happen in the constructor. set_view() changes the camera or
// image, set_transfer_function() and set_compositing() what a frame's
// compositing reads; render() runs one frame (transform, view sort, task
// order, tiles); render_keep_lists() also keeps every sample's intersection
// list so that recomposite() can re-composite after a transfer-function
// change without sampling again.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "gridlight/camera.h"
#include "gridlight/dataset.h"
#include "gridlight/device.h"
#include "gridlight/image.h"
#include "gridlight/scene.h"
#include "gridlight/stats.h"

namespace gridlight {

// How to render (not what): fixed for a Renderer's life.
struct RenderOptions {
  uint32_t workers = 0;      // persistent work-groups that take tiles; 0: per the device
  int exact_quadrature = 4;  // exact model: Gauss-Legendre points per sub-interval (2, 4 or 8)
  // Face slots a batch may hold: > 0 renders the grid in batches of at most
  // that many (tests); 0: in batches only when it does not fit the device.
  uint64_t batch_slots = 0;
};

// Called with the fraction done, in [0, 1]; returning false cancels the frame
// (the call throws Cancelled; the renderer stays usable).
using ProgressFn = std::function<bool(double)>;

struct RenderResult {
  Image image;
  RenderStats stats;
};

class RendererBase;

class Renderer {
 public:
  // Sets up `data` on `device` for the scene's walls, render.precision and
  // render.tile, then applies the scene's camera, image, transfer function,
  // optical model and termination. `data` must outlive the renderer.
  // Throws InputError (scene keys, data) or DeviceError.
  Renderer(Device& device, const Scene& scene, const SceneData& data, const RenderOptions& options = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  // A new view: redoes only what depends on it (camera, block culling, view
  // buffers); frames after it transform, sort and render anew. Drops kept lists.
  void set_view(const CameraSpec& camera, const ImageSpec& image);
  // What compositing reads (SPEC 6); kept lists stay valid.
  void set_transfer_function(const TransferFunctionSpec& tf);
  void set_compositing(const std::string& optical_model, double termination);

  RenderResult render(const ProgressFn& progress = nullptr);
  // render() that also keeps every sample's sorted intersection list on the
  // device when the lists fit (stats.lists_kept says whether they did).
  RenderResult render_keep_lists(const ProgressFn& progress = nullptr);
  // The kept lists composited with the current transfer function, optical
  // model and termination: bit-identical to render() with them. Without kept
  // lists it is render_keep_lists().
  RenderResult recomposite();

  const ResolvedCamera& camera() const;
  // The live nodes' bounding box {xmin, ymin, zmin, xmax, ymax, zmax}.
  const std::array<double, 6>& live_box() const;

 private:
  std::unique_ptr<RendererBase> impl_;
};

// One frame of a scene.
RenderResult render_scene(Device& device, const Scene& scene, const SceneData& data,
                          const RenderOptions& options = {}, const ProgressFn& progress = nullptr);

}  // namespace gridlight
