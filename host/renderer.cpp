// The renderer: one object per dataset and device that runs the pipeline's
// steps, each in a file named after it (docs/DESIGN.md):
//   grid setup      host/grid_setup, host/structured_faces (kernels/structured_faces.cl)
//   view            host/camera, host/view
//   transform       host/transform (kernels/transform.cl)
//   view sort       host/view_sort, host/scan (kernels/view_sort.cl, kernels/scan.cl)
//   task order      host/task_order (kernels/task_order.cl)
//   tile rendering  host/render_tiles (kernels/render_tiles.cl, kernels/composite.h)
//   two-phase       host/two_phase (kernels/composite.cl)
//   batches         host/batches, host/merge_lists (kernels/merge_lists.cl)
//   statistics      host/stats
#include "gridlight/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "host/batches.h"
#include "host/geometry_faces.h"
#include "host/grid_setup.h"
#include "host/merge_lists.h"
#include "host/render_tiles.h"
#include "host/structured_faces.h"
#include "host/unstructured_faces.h"
#include "host/task_order.h"
#include "host/transfer_function.h"
#include "host/transform.h"
#include "host/two_phase.h"
#include "host/view.h"
#include "host/view_sort.h"

namespace gridlight {

class RendererBase {
 public:
  virtual ~RendererBase() = default;
  virtual void set_view(const CameraSpec& camera, const ImageSpec& image) = 0;
  virtual void set_transfer_function(const TransferFunctionSpec& tf) = 0;
  virtual void set_compositing(const std::string& model, double termination) = 0;
  virtual RenderResult frame(const ProgressFn& progress, TilePass pass) = 0;
  virtual RenderResult frame_keep_lists(const ProgressFn& progress) = 0;
  virtual RenderResult recomposite() = 0;
  virtual const ResolvedCamera& camera() const = 0;
  virtual const std::array<double, 6>& live_box() const = 0;
};

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// One face source per block, in order, then one per geometry mesh (their
// colours follow the walls' in the surface colour table).
std::vector<std::unique_ptr<FaceSource>> make_face_sources(const SceneData& data, size_t walls) {
  std::vector<std::unique_ptr<FaceSource>> out;
  for (size_t b = 0; b < data.blocks.size(); ++b) {
    const DataBlock& block = data.blocks[b];
    if (const StructuredBlock* s = std::get_if<StructuredBlock>(&block.geometry)) {
      if (block.scalar.size() != size_t(s->node_count()))
        throw InputError(block.origin + ": block " + std::to_string(b) + ": " + std::to_string(block.scalar.size()) +
                         " scalar values for " + std::to_string(s->node_count()) + " nodes");
      out.push_back(std::make_unique<StructuredSource>(*s, block.origin, b));
    } else {
      const UnstructuredBlock& u = std::get<UnstructuredBlock>(block.geometry);
      if (block.scalar.size() != u.x.size())
        throw InputError(block.origin + ": block " + std::to_string(b) + ": " + std::to_string(block.scalar.size()) +
                         " scalar values for " + std::to_string(u.x.size()) + " nodes");
      out.push_back(std::make_unique<UnstructuredSource>(u, block.origin, b));
    }
  }
  for (size_t g = 0; g < data.geometry.size(); ++g)
    out.push_back(std::make_unique<GeometrySource>(data.geometry[g], uint32_t(walls + g)));
  return out;
}

std::vector<const FaceSource*> pointers(const std::vector<std::unique_ptr<FaceSource>>& sources) {
  std::vector<const FaceSource*> out;
  for (auto& s : sources) out.push_back(s.get());
  return out;
}

template <class Real>
class RendererImpl : public RendererBase {
 public:
  static constexpr bool kDouble = std::is_same<Real, double>::value;

  RendererImpl(Device& device, const Scene& scene, const SceneData& data, const RenderOptions& options)
      : q_(device.runtime()), options_(options), data_(data), transform_(q_), tiles_(q_), lists_(q_), merged_(q_) {
    const auto t_start = Clock::now();
    const DeviceInfo& info = q_.info();
    if (kDouble && !info.fp64)
      throw DeviceError("render.precision: double needs fp64, which " + info.name + " does not offer");
    if (!data.geometry.empty() && scene.walls.size() + data.geometry.size() > GL_MAX_WALLS)
      throw InputError("geometry: " + std::to_string(scene.walls.size()) + " walls and " +
                       std::to_string(data.geometry.size()) + " geometry entries, more than the " +
                       std::to_string(GL_MAX_WALLS) + " surface colours the renderer indexes");
    base_.device = info.name + " (" + info.platform + ")";
    tile_ = scene.render.tile;

    // Grid setup: every block's faces and their kinds, then walls; or, when
    // they do not fit the device, the batches' (each frame, batch by batch).
    auto t = Clock::now();
    owned_sources_ = make_face_sources(data, scene.walls.size());
    sources_ = pointers(owned_sources_);
    for (const FaceSource* s : sources_) s->prepare(q_);
    blocks_ = lay_out_blocks(sources_, data.path);
    walls_ = scene.walls;
    choose_batches();
    if (batched_) {
      check_walls(sources_, walls_);
    } else {
      grid_ = setup_grid(q_, sources_, scene.walls, data.path, true);
      base_.faces_total = grid_.counts.existing();
    }
    if (scene.walls.empty()) base_.skipped.push_back("walls: none in the scene, no wall marking or shading");
    if (data.blocks.size() == 1 && sources_[0]->kind() == "structured" && sources_[0]->nodes().iblank == nullptr)
      base_.skipped.push_back("iblank: none, every cell live");
    base_.t_grid_setup = ms_since(t);

    // Scalar range and diagonal of live nodes (for "auto" range and unit distance).
    if (!live_bounds(sources_, &box_)) throw InputError(data.path + ": no live node (every node is blanked)");
    scalar_extent(data);

    std::vector<float> wall_colors;  // walls, then geometry entries
    for (auto& w : scene.walls)
      wall_colors.insert(wall_colors.end(), {float(w.color[0]), float(w.color[1]), float(w.color[2])});
    for (auto& g : data.geometry)
      wall_colors.insert(wall_colors.end(), {float(g.color[0]), float(g.color[1]), float(g.color[2])});
    if (wall_colors.empty()) wall_colors.assign(3, 0.0f);
    wall_colors_ = DeviceBuffer<cl_float>(q_, wall_colors, "wall colours", CL_MEM_READ_ONLY);
    fr_ = GlFrame{};
    fr_.n_blocks = int(data.blocks.size());
    fr_.n_walls = int(scene.walls.size());
    fr_.n_geometry = int(data.geometry.size());

    sort_ = std::make_unique<ViewSort>(q_, batched_ ? max_batch_slots_ : grid_.face_slots);
    q_.runtime().kernel("scan", "scan_blocks");
    q_.runtime().kernel("task_order", "task_keys");
    set_view(scene.camera, scene.image);
    set_transfer_function(scene.transfer_function);
    set_compositing(scene.render.optical_model, scene.render.termination);
    base_.t_prepare = ms_since(t_start);
  }

  void set_view(const CameraSpec& camera, const ImageSpec& image) override {
    const ResolvedCamera cam = resolve_camera(camera, box_);  // throws before anything changes
    // What follows allocates and builds kernels, and may fail half-way (too
    // little device memory, a tile the device cannot run): until it is done,
    // no frame may run with a half-made view.
    view_ok_ = false;
    cam_ = cam;
    W_ = image.width;
    H_ = image.height;
    q_side_ = int(std::lround(std::sqrt(double(image.samples_per_pixel))));
    const ViewGeometry g = view_geometry(cam_, W_, H_);
    fr_.width = W_;
    fr_.height = H_;
    fr_.tile = tile_;
    fr_.tiles_x = (W_ + tile_ - 1) / tile_;
    fr_.tiles_y = (H_ + tile_ - 1) / tile_;
    fr_.spp_side = q_side_;
    fr_.perspective = cam_.perspective;
    fr_.persp_w = float(g.persp_w);
    fr_.persp_h = float(g.persp_h);
    n_tiles_ = size_t(fr_.tiles_x) * size_t(fr_.tiles_y);
    const std::string geo = std::string(cam_.perspective ? " -DGL_PERSPECTIVE" : "") + (kDouble ? " -DGL_DOUBLE" : "");
    tiles_.configure(tile_, q_side_, geo, n_tiles_, options_.workers);

    // Blocks whose nodes all miss the view are skipped before any face work.
    std::vector<size_t> visible;
    view_skipped_.clear();
    for (size_t b = 0; b < sources_.size(); ++b) {
      if (!cam_.perspective && block_outside_view(sources_[b]->nodes(), cam_, g)) {
        const size_t blocks = data_.blocks.size();
        view_skipped_.push_back((b < blocks ? "block " + std::to_string(b) : "geometry " + std::to_string(b - blocks)) +
                                ": outside the view, no face work");
        continue;
      }
      visible.push_back(b);
    }
    visible_ranges_.clear();
    if (!batched_)
      for (size_t b : visible) visible_ranges_.push_back(grid_.blocks[b]);

    // Nodes relative to the centre of the visible blocks' live nodes (double
    // on the host, then Real): keeps float precision for grids far from the
    // origin (SPEC 7) and for blocks far from the ones in view.
    std::array<double, 6> vbox = box_;
    if (!visible.empty() && visible.size() < sources_.size()) {
      std::vector<const FaceSource*> vis;
      for (size_t b : visible) vis.push_back(sources_[b]);
      if (!live_bounds(vis, &vbox)) vbox = box_;  // the visible blocks are all blanked
    }
    const std::array<double, 3> centre = {(vbox[0] + vbox[3]) / 2, (vbox[1] + vbox[4]) / 2, (vbox[2] + vbox[5]) / 2};
    centre_ = centre;  // each frame uploads its nodes (the transform is in place), or each batch its own
    if (batched_) {
      batches_ = plan_batches(sources_, visible, limits_);
      if (batch_hits_.size() != batches_.size()) batch_hits_.clear();
    }
    transform_.set_geometry(geo);
    sort_->set_geometry(geo);
    view_ = make_gl_view<Real>(cam_, centre_.data(), g, W_, H_, &t_center_);
    // The nodes' list depth lies within the half diagonal of the box around
    // the centre: the range the view sort's front-to-back order spans.
    {
      const double r = 0.5 * std::sqrt((vbox[3] - vbox[0]) * (vbox[3] - vbox[0]) +
                                       (vbox[4] - vbox[1]) * (vbox[4] - vbox[1]) +
                                       (vbox[5] - vbox[2]) * (vbox[5] - vbox[2]));
      const double mid = cam_.perspective ? -double(view_.centre[2]) : 0.0;
      depth_range_ = {float(mid - r), float(mid + r)};
    }
    pix_ = g.pix_per_unit;

    // The image in bands of whole tile rows when it would take more than a
    // quarter of the device memory (faces, nodes and buckets need the rest):
    // the bits do not change, only how many rows the device holds at once.
    band_rows_ = H_;
    if (!DeviceImage::fits(q_, W_, H_, 0.25)) {
      int rows = (H_ + tile_ - 1) / tile_ * tile_;
      while (rows > tile_ && !DeviceImage::fits(q_, W_, rows, 0.25)) rows = std::max(tile_, rows / 2 / tile_ * tile_);
      band_rows_ = std::min(rows, H_);
    }
    if (batched_ && band_rows_ < H_)
      throw DeviceError("too little device memory for a " + std::to_string(W_) + "x" + std::to_string(H_) +
                        " image of a grid rendered in batches: gridlight splits the grid into batches or the image "
                        "into bands, not both (a smaller image fits " + q_.info().name + ")");
    image_.resize(q_, W_, band_rows_);
    const size_t samples = size_t(W_) * size_t(H_) * size_t(q_side_) * size_t(q_side_);
    lists_.set_view(samples, q_side_, geo);
    merged_.set_view(samples, q_side_, geo);
    view_ok_ = true;
  }

  void set_transfer_function(const TransferFunctionSpec& tf) override {
    tf_.set(q_, tf, extent_, fr_, &tf_warning_);
  }

  void set_compositing(const std::string& model, double termination) override {
    gridlight::set_compositing(model, termination, options_.exact_quadrature, fr_);
  }

  RenderResult frame(const ProgressFn& progress, TilePass pass) override {
    require_view();
    if (batched_) return batched_frame(progress);
    const auto t_start = Clock::now();
    RenderResult result;
    result.stats = stats_base();
    RenderStats& st = result.stats;

    // Transform: every block's nodes uploaded relative to the centre, then
    // transformed in place.
    auto t = Clock::now();
    {
      std::vector<NodePart> nodes;
      for (size_t b = 0; b < sources_.size(); ++b)
        nodes.push_back({sources_[b], scalar_of(b), 0, sources_[b]->nodes().count});
      transform_.upload_parts(nodes, centre_.data());
    }
    transform_.run(view_);
    st.t_transform = ms_since(t);
    report(progress, 0.05);

    // View sort: count per tile, allocate by prefix sum, fill.
    const ViewSortResult vs =
        sort_->run(grid_.faces, transform_.nodes().buffer(), fr_, visible_ranges_, depth_range_[0], depth_range_[1]);
    st.t_sort_count = vs.t_count;
    st.t_sort_allocate = vs.t_allocate;
    st.t_sort_fill = vs.t_fill;
    st.faces_in_image = vs.faces_in_image;
    expected_list_ = vs.max_box_density;
    st.faces_culled = st.faces_total - st.faces_in_image;
    st.face_references = vs.references;
    report(progress, 0.1);

    // Task order: largest bucket first.
    t = Clock::now();
    if (order_.size() != n_tiles_) order_ = DeviceBuffer<uint32_t>(q_, n_tiles_, "task order");
    order_tasks(q_, sort_->counts(), n_tiles_, order_);
    q_.finish("task_order");
    st.t_task_order = ms_since(t);

    // Tiles.
    t = Clock::now();
    const TileRun run = band_rows_ < H_ ? banded_tiles(pass, progress, &result.image)
                                        : tiles_.run(pass, tile_inputs(), progress);
    st.tiles_rerendered = run.tiles_rerendered;
    st.list_capacity = run.capacity;
    st.t_render = ms_since(t);

    if (band_rows_ >= H_) result.image = image_.download(q_);
    st.bands = uint32_t((H_ + band_rows_ - 1) / band_rows_);
    st.band_rows = uint32_t(band_rows_);
    frame_stats(result);
    st.t_total = ms_since(t_start);
    report(progress, 1.0);
    return result;
  }

  // Two-phase sampling (thesis 5.5.4): a full frame that also records every
  // sample's list length, then, when the lists fit the budget, a second pass
  // that stores each sorted list for recomposite().
  RenderResult frame_keep_lists(const ProgressFn& progress) override {
    if (batched_) return frame(progress, TilePass::Composite);  // keeps the merged lists
    if (band_rows_ < H_) {
      // Lists of a banded image are not kept: a re-composite renders anew.
      lists_.drop();
      RenderResult r = frame(progress, TilePass::Composite);
      r.stats.two_phase = true;
      r.stats.warnings.push_back("intersection lists not kept: the image is rendered in " +
                                 std::to_string(r.stats.bands) + " bands (device memory)");
      return r;
    }
    lists_.drop();
    lists_.prepare();
    RenderResult result = frame(progress, TilePass::CountLists);
    RenderStats& st = result.stats;
    const auto t = Clock::now();
    st.two_phase = true;
    st.list_bytes = st.intersections * KeptLists<Real>::hit_bytes();
    st.budget_bytes = lists_.budget();
    if (!lists_.allocate(st.intersections)) return result;
    // The store pass answers a cancel too (its batches report nothing new).
    ProgressFn cancel_only = nullptr;
    if (progress) cancel_only = [&progress](double) { return progress(1.0); };
    tiles_.run(TilePass::StoreLists, tile_inputs(), cancel_only);
    lists_.mark_kept();
    st.lists_kept = true;
    st.t_two_phase_store = ms_since(t);
    return result;
  }

  RenderResult recomposite() override {
    require_view();
    if (batched_ ? !merged_.kept() : !lists_.kept()) return frame_keep_lists(nullptr);
    const auto t = Clock::now();
    RenderResult result;
    result.stats = stats_base();
    if (batched_) {
      merged_.composite(tile_inputs());
      result.stats.batches = uint32_t(batches_.size());
      result.stats.batch_slots = largest_batch();
    } else {
      lists_.composite(tile_inputs());
    }
    result.stats.t_composite = ms_since(t);
    result.image = image_.download(q_);
    result.stats.t_total = ms_since(t);
    result.stats.two_phase = result.stats.lists_kept = result.stats.recomposited = true;
    return result;
  }

  const ResolvedCamera& camera() const override { return cam_; }
  const std::array<double, 6>& live_box() const override { return box_; }

 private:
  // Device bytes per face slot of the grid in core: the face (20), its view
  // sort rectangle and depth bin (10), its front-to-back order entry (12 for
  // a face in the image), about 1.5 bucket references (6): 48, kept at 56
  // for a margin (the estimate from before the face and bin shrank).
  static constexpr uint64_t kBytesPerSlot = 56;

  // In core when the whole grid's faces, nodes and buckets fit three
  // quarters of the device memory (each buffer one allocation); otherwise in
  // batches, each within a quarter of it, the rest left to the lists and the
  // image.
  void choose_batches() {
    uint64_t slots = 0, nodes = 0;
    for (const BlockRange& r : blocks_) {
      slots += r.face_count;
      nodes += r.node_count;
    }
    const DeviceInfo& info = q_.info();
    const uint64_t per_node = 4 * sizeof(Real);  // positions and scalar, transformed in place
    const bool fits = kBytesPerSlot * slots + per_node * nodes <= info.global_mem / 4 * 3 &&
                      sizeof(GlFace) * slots <= info.max_alloc && 4 * sizeof(Real) * nodes <= info.max_alloc;
    batched_ = options_.batch_slots > 0 || !fits;
    if (!batched_) return;
    limits_ = BatchLimits{};
    limits_.max_slots = info.max_alloc / sizeof(GlFace);
    if (options_.batch_slots > 0) limits_.max_slots = std::min(limits_.max_slots, options_.batch_slots);
    limits_.max_nodes = info.max_alloc / (4 * sizeof(Real));
    limits_.max_bytes = info.global_mem / 4;
    limits_.bytes_per_slot = kBytesPerSlot;
    limits_.bytes_per_node = per_node;
    limits_.device_note = q_.runtime().memory_note();
    // The view sort holds the largest batch any view can plan.
    max_batch_slots_ = std::min({limits_.max_slots, limits_.max_bytes / kBytesPerSlot, std::max<uint64_t>(slots, 1)});
  }

  // A frame in batches (docs/DESIGN.md, "Batches"): each batch of blocks or
  // slabs set up, transformed, view-sorted and rendered to sorted per-sample
  // lists (the two-phase passes), which merge into the frame's lists; the
  // merged lists are composited once, and kept for re-compositing.
  RenderResult batched_frame(const ProgressFn& progress) {
    const auto t_start = Clock::now();
    RenderResult result;
    result.stats = stats_base();
    RenderStats& st = result.stats;
    uint64_t expected = 0;
    for (uint64_t h : batch_hits_) expected += h;
    merged_.clear(expected);
    std::vector<uint32_t> counts(n_tiles_, 0), tstats(2 * n_tiles_, 0), work;
    const bool count_kinds = !faces_counted_;
    FaceCounts kinds;
    double t_merge = 0;
    const size_t n_batches = batches_.size();
    for (size_t bi = 0; bi < n_batches; ++bi) {
      const Batch& batch = batches_[bi];
      auto part = [&](double f) { return 0.05 + 0.85 * (double(bi) + f) / double(n_batches); };
      auto t = Clock::now();
      build_batch(q_, sources_, blocks_, walls_, batch, count_kinds, &batch_);
      if (count_kinds) kinds += batch_.counts;
      std::vector<NodePart> nodes;
      for (const BatchPart& p : batch.parts)
        nodes.push_back({sources_[p.source], scalar_of(p.source), p.node_first, p.node_count});
      transform_.upload_parts(nodes, centre_.data());
      st.t_grid_setup += ms_since(t);
      t = Clock::now();
      transform_.run(view_);
      st.t_transform += ms_since(t);
      const ViewSortResult vs =
          sort_->run(batch_.faces, transform_.nodes().buffer(), fr_, batch_.ranges, depth_range_[0], depth_range_[1]);
      st.t_sort_count += vs.t_count;
      st.t_sort_allocate += vs.t_allocate;
      st.t_sort_fill += vs.t_fill;
      st.faces_in_image += vs.faces_in_image;
      st.face_references += vs.references;
      expected_list_ = vs.max_box_density;
      report(progress, part(0.2));
      t = Clock::now();
      if (order_.size() != n_tiles_) order_ = DeviceBuffer<uint32_t>(q_, n_tiles_, "task order");
      order_tasks(q_, sort_->counts(), n_tiles_, order_);
      q_.finish("task_order");
      st.t_task_order += ms_since(t);

      // The batch's sorted lists.
      t = Clock::now();
      ProgressFn cancel_only = nullptr;
      if (progress) cancel_only = [&progress, &part](double) { return progress(part(0.5)); };
      std::vector<uint32_t> bt;
      uint64_t crossings = 0;
      bool outgrown = false;
      const TileRun run = store_batch_lists(bi, n_batches, cancel_only, &bt, &crossings, &outgrown);
      if (batch_hits_.size() <= bi) batch_hits_.resize(bi + 1, 0);
      batch_hits_[bi] = std::max<uint64_t>(crossings, 1);
      st.tiles_rerendered += run.tiles_rerendered;
      st.list_capacity = std::max<uint64_t>(st.list_capacity, run.capacity);
      const std::vector<uint32_t> bc = sort_->counts().download(q_, "tile face counts");
      if (outgrown)  // the batch's tiles with faces were rendered twice
        st.tiles_rerendered += uint64_t(std::count_if(bc.begin(), bc.end(), [](uint32_t c) { return c > 0; }));
      const std::vector<uint32_t> bw = tiles_.group_work();
      for (size_t i = 0; i < n_tiles_; ++i) {
        counts[i] += bc[i];
        tstats[2 * i] += bt[2 * i];  // crossings add up; non-empty samples do not (the merged lists say)
      }
      work.resize(std::max(work.size(), bw.size()), 0);
      for (size_t g = 0; g < bw.size(); ++g) work[g] += bw[g];
      st.t_render += ms_since(t);
      report(progress, part(0.8));
      t = Clock::now();
      merged_.add(lists_, batch_.runs, tile_inputs());
      t_merge += ms_since(t);
      report(progress, part(1.0));
    }
    if (count_kinds) {
      base_.faces_total = kinds.existing();
      faces_counted_ = true;
      st.faces_total = base_.faces_total;
    }
    auto t = Clock::now();
    merged_.composite(tile_inputs());
    merged_.mark_kept();
    result.image = image_.download(q_);
    t_merge += ms_since(t);
    st.faces_culled = st.faces_total - std::min(st.faces_total, st.faces_in_image);
    st.batches = uint32_t(n_batches);
    st.batch_slots = largest_batch();
    st.t_merge = t_merge;
    st.two_phase = st.lists_kept = true;
    st.list_bytes = merged_.intersections() * KeptLists<Real>::hit_bytes();
    st.budget_bytes = lists_.budget();
    frame_stats(result, counts, tstats, work, merged_.nonempty_samples());
    st.t_total = ms_since(t_start);
    report(progress, 1.0);
    return result;
  }

  uint64_t largest_batch() const {
    uint64_t most = 0;
    for (const Batch& b : batches_) most = std::max(most, b.slots);
    return most;
  }

  // Batch bi's sorted per-sample lists into lists_. With its crossings in the
  // frame before: one StoreAllocated pass into a store of that size and a
  // half more (a turned view changes a batch's share of the crossings), once
  // more with what it took when they outgrew it; else, or when that fails,
  // CountOnly, allocate by scan, StoreLists. Returns the run that counted,
  // its per-tile statistics and crossings; *outgrown: a pass was redone
  // because the lists outgrew their store (every tile rendered twice).
  TileRun store_batch_lists(size_t bi, size_t n_batches, const ProgressFn& cancel_only, std::vector<uint32_t>* tstats,
                            uint64_t* crossings, bool* outgrown) {
    *outgrown = false;
    lists_.drop();
    lists_.prepare();
    auto pass = [&](TilePass p) {
      const TileRun run = tiles_.run(p, tile_inputs(), cancel_only);
      *tstats = tiles_.tile_stats();
      *crossings = 0;
      for (size_t i = 0; i < n_tiles_; ++i) *crossings += (*tstats)[2 * i];
      return run;
    };
    const uint64_t guess = bi < batch_hits_.size() ? batch_hits_[bi] : 0;
    uint64_t cap = guess + guess / 2 + 256;
    for (int attempt = 0; guess > 0 && attempt < 2 && lists_.allocate_store(cap); ++attempt) {
      const TileRun run = pass(TilePass::StoreAllocated);
      const uint64_t taken = lists_.store_taken();
      if (taken >= *crossings && taken <= cap) {  // (taken < crossings: the 32-bit cursor wrapped)
        *outgrown = attempt > 0;
        return run;
      }
      *outgrown = true;               // this pass is done again, below or in the next attempt
      if (taken < *crossings) break;
      cap = taken;  // they outgrew the guess: again, with room for all
    }
    const TileRun run = pass(TilePass::CountOnly);
    if (!lists_.allocate(*crossings))
      throw lists_too_large(q_.info(),
                            "the intersection lists of batch " + std::to_string(bi + 1) + " of " +
                                std::to_string(n_batches),
                            *crossings, KeptLists<Real>::hit_bytes());
    tiles_.run(TilePass::StoreLists, tile_inputs(), cancel_only);
    return run;
  }

  // Source `source`'s scalar, one value per node (geometry has none: zeros).
  const double* scalar_of(size_t source) {
    if (source < data_.blocks.size()) return data_.blocks[source].scalar.data();
    const size_t g = source - data_.blocks.size();
    if (geometry_scalar_.size() <= g) geometry_scalar_.resize(g + 1);
    if (geometry_scalar_[g].size() != data_.geometry[g].x.size()) geometry_scalar_[g].assign(data_.geometry[g].x.size(), 0.0);
    return geometry_scalar_[g].data();
  }

  void require_view() const {
    if (!view_ok_) throw InputError("no view to render: the last set_view failed; set a view the device can render");
  }

  static void report(const ProgressFn& progress, double f) {
    if (progress && !progress(f)) throw Cancelled();
  }

  void scalar_extent(const SceneData& data) {
    double smin = std::numeric_limits<double>::infinity(), smax = -smin;
    uint64_t non_finite = 0;
    for (size_t b = 0; b < data.blocks.size(); ++b) {
      const NodeSpan n = sources_[b]->nodes();
      const std::vector<double>& s = data.blocks[b].scalar;
      for (size_t i = 0; i < n.count; ++i)
        if (n.live(i)) {
          const double v = s[i];
          if (!std::isfinite(v)) {
            ++non_finite;
            continue;
          }
          smin = std::min(smin, v);
          smax = std::max(smax, v);
        }
    }
    if (non_finite)
      base_.warnings.push_back(std::to_string(non_finite) + " live nodes have a non-finite " + data.scalar_name +
                               " (NaN or Inf): segments that touch them are transparent");
    if (!(smin <= smax)) smin = smax = 0;  // no finite value at all
    const std::array<double, 6>& b = box_;
    extent_.min = smin;
    extent_.max = smax;
    extent_.diagonal =
        std::sqrt((b[3] - b[0]) * (b[3] - b[0]) + (b[4] - b[1]) * (b[4] - b[1]) + (b[5] - b[2]) * (b[5] - b[2]));
  }

  // The statistics every frame starts from: the set-up's, the view's skips,
  // the transfer function's warning.
  RenderStats stats_base() const {
    RenderStats s = base_;
    s.skipped.insert(s.skipped.end(), view_skipped_.begin(), view_skipped_.end());
    if (!tf_warning_.empty()) s.warnings.push_back(tf_warning_);
    return s;
  }

  // The tile pass one band of tile rows at a time, each band's tasks in the
  // frame's task order, each band's rows copied into the full image.
  TileRun banded_tiles(TilePass pass, const ProgressFn& progress, Image* out) {
    const std::vector<uint32_t> order = order_.download(q_, "task order");
    out->width = W_;
    out->height = H_;
    out->rgba.assign(size_t(W_) * size_t(H_) * 4, 0.0f);
    out->z.assign(size_t(W_) * size_t(H_), 0.0f);
    out->n.assign(size_t(W_) * size_t(H_), 0.0f);
    TileRun total;
    const int bands = (H_ + band_rows_ - 1) / band_rows_;
    for (int b = 0; b < bands; ++b) {
      const int y0 = b * band_rows_, rows = std::min(band_rows_, H_ - y0);
      const uint32_t ty0 = uint32_t(y0 / tile_), ty1 = uint32_t((y0 + rows + tile_ - 1) / tile_);
      std::vector<uint32_t> tasks;
      for (uint32_t tile : order) {
        const uint32_t ty = tile / uint32_t(fr_.tiles_x);
        if (ty >= ty0 && ty < ty1) tasks.push_back(tile);
      }
      if (tasks.empty()) continue;
      DeviceBuffer<uint32_t> band_tasks(q_, tasks, "band task order", CL_MEM_READ_ONLY);
      TileInputs in = tile_inputs();
      in.frame.band_y0 = y0;
      in.order = &band_tasks;
      in.tasks = tasks.size();
      ProgressFn band_progress = nullptr;
      if (progress)
        band_progress = [&progress, b, bands](double f) {
          return progress(0.1 + 0.9 * (double(b) + (f - 0.1) / 0.9) / double(bands));
        };
      const TileRun run = tiles_.run(pass, in, band_progress);
      total.tiles_rerendered += run.tiles_rerendered;
      total.capacity = std::max(total.capacity, run.capacity);
      const Image band = image_.download(q_);
      const size_t row = size_t(W_);
      std::copy(band.rgba.begin(), band.rgba.begin() + long(4 * row * size_t(rows)), out->rgba.begin() + long(4 * row * size_t(y0)));
      std::copy(band.z.begin(), band.z.begin() + long(row * size_t(rows)), out->z.begin() + long(row * size_t(y0)));
      std::copy(band.n.begin(), band.n.begin() + long(row * size_t(rows)), out->n.begin() + long(row * size_t(y0)));
    }
    return total;
  }

  TileInputs tile_inputs() {
    TileInputs in;
    in.faces = batched_ ? &batch_.faces.buffer() : &grid_.faces.buffer();
    in.nodes = &transform_.nodes().buffer();
    in.frame = fr_;
    in.t_center = t_center_;
    in.pix_per_unit = pix_;
    in.order = &order_;
    in.tasks = n_tiles_;
    in.counts = &sort_->counts();
    in.offsets = &sort_->offsets();
    in.refs = &sort_->refs();
    in.tf = &tf_;
    in.wall_colors = &wall_colors_;
    in.image = &image_;
    in.expected_list = expected_list_;
    in.sample_counts = &lists_.sample_counts();
    in.sample_offsets = &lists_.sample_offsets();
    in.store = &lists_.store();
    in.store_cursor = &lists_.store_cursor();
    return in;
  }

  // SPEC 8 measures from the frame's per-tile and per-worker counters.
  void frame_stats(RenderResult& result) {
    const std::vector<uint32_t> tstats = tiles_.tile_stats();
    uint64_t nonempty = 0;
    for (size_t i = 0; i < n_tiles_; ++i) nonempty += tstats[2 * i + 1];
    frame_stats(result, sort_->counts().download(q_, "tile face counts"), tstats, tiles_.group_work(), nonempty);
  }
  // From per tile its face count and crossings (tstats[2 i]), per work-group
  // its face references, and the samples with a non-empty list.
  void frame_stats(RenderResult& result, const std::vector<uint32_t>& counts, const std::vector<uint32_t>& tstats,
                   const std::vector<uint32_t>& work, uint64_t nonempty_samples) {
    RenderStats& st = result.stats;
    st.tiles = n_tiles_;
    for (size_t i = 0; i < n_tiles_; ++i) {
      st.largest_task = std::max<uint64_t>(st.largest_task, counts[i]);
      st.tiles_nonempty += counts[i] > 0;
      st.intersections += tstats[2 * i];
      size_t bin = 0;
      for (uint32_t c = counts[i]; c > 0; c >>= 1) ++bin;
      if (st.tile_cost_histogram.size() <= bin) st.tile_cost_histogram.resize(bin + 1, 0);
      st.tile_cost_histogram[bin]++;
    }
    uint64_t empty_pixels = 0;
    for (size_t p = 0; p < size_t(W_) * H_; ++p) empty_pixels += result.image.rgba[4 * p + 3] == 0.0f;
    st.empty_pixels_percent = 100.0 * double(empty_pixels) / (double(W_) * H_);
    st.depth_complexity = nonempty_samples ? double(st.intersections) / double(nonempty_samples) : 0;
    st.bucket_ratio = st.faces_in_image ? double(st.face_references) / double(st.faces_in_image) : 0;
    uint64_t max_work = 0;
    for (uint32_t w : work) max_work = std::max<uint64_t>(max_work, w);
    // Kernels cannot read a clock: a worker's busy time is the render time
    // shared out by the face references it processed (an estimate).
    const uint32_t groups = tiles_.groups();
    st.workers = groups;
    for (uint32_t w : work) st.worker_busy_ms.push_back(max_work ? st.t_render * double(w) / double(max_work) : 0);
    for (double b : st.worker_busy_ms) st.r_n_ms += b;
    st.b_n_percent = st.t_render > 0 ? 100.0 * (1.0 - st.r_n_ms / (groups * st.t_render)) : 0;
  }

  ClQueue q_;
  RenderOptions options_;
  const SceneData& data_;
  std::vector<std::unique_ptr<FaceSource>> owned_sources_;
  std::vector<const FaceSource*> sources_;
  DeviceGrid grid_;
  std::vector<BlockRange> blocks_;  // every source's global node and face range
  std::vector<WallSpec> walls_;
  std::array<double, 6> box_{};
  ScalarExtent extent_;
  RenderStats base_;
  int tile_ = 16;

  // The view.
  ResolvedCamera cam_;
  int W_ = 0, H_ = 0, q_side_ = 1;
  int band_rows_ = 0;  // image rows the device holds at once (H_: all)
  size_t n_tiles_ = 0;
  GlFrame fr_{};
  GlViewOf<Real> view_{};
  double pix_ = 1, t_center_ = 0;
  std::array<float, 2> depth_range_ = {0, 0};  // the view sort's front-to-back order spans it
  double expected_list_ = 0;                    // the view sort's estimate of the longest list
  std::array<double, 3> centre_{};
  bool view_ok_ = false;  // the last set_view completed
  std::vector<BlockRange> visible_ranges_;
  std::vector<std::string> view_skipped_;

  // The transfer function.
  DeviceTransferFunction tf_;
  std::string tf_warning_;
  DeviceBuffer<cl_float> wall_colors_;

  // The steps and what they keep between frames.
  NodeTransform<Real> transform_;
  std::unique_ptr<ViewSort> sort_;
  DeviceBuffer<uint32_t> order_;
  TileRenderer<Real> tiles_;
  KeptLists<Real> lists_;
  DeviceImage image_;

  // Batches (batched_: the grid does not fit the device in core).
  bool batched_ = false;
  BatchLimits limits_;
  uint64_t max_batch_slots_ = 0;
  std::vector<Batch> batches_;  // of the view's visible blocks
  BatchGrid batch_;             // the batch on the device
  MergedLists<Real> merged_;
  bool faces_counted_ = false;  // base_.faces_total holds the batches' faces
  std::vector<uint64_t> batch_hits_;  // per batch, its crossings in the last frame
  std::vector<std::vector<double>> geometry_scalar_;  // zeros: geometry has no scalar
};

}  // namespace

Renderer::Renderer(Device& device, const Scene& scene, const SceneData& data, const RenderOptions& options) {
  if (scene.render.precision == "double")
    impl_ = std::make_unique<RendererImpl<double>>(device, scene, data, options);
  else
    impl_ = std::make_unique<RendererImpl<float>>(device, scene, data, options);
}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

void Renderer::set_view(const CameraSpec& camera, const ImageSpec& image) { impl_->set_view(camera, image); }
void Renderer::set_transfer_function(const TransferFunctionSpec& tf) { impl_->set_transfer_function(tf); }
void Renderer::set_compositing(const std::string& model, double termination) {
  impl_->set_compositing(model, termination);
}
RenderResult Renderer::render(const ProgressFn& progress) { return impl_->frame(progress, TilePass::Composite); }
RenderResult Renderer::render_keep_lists(const ProgressFn& progress) { return impl_->frame_keep_lists(progress); }
RenderResult Renderer::recomposite() { return impl_->recomposite(); }
const ResolvedCamera& Renderer::camera() const { return impl_->camera(); }
const std::array<double, 6>& Renderer::live_box() const { return impl_->live_box(); }

RenderResult render_scene(Device& device, const Scene& scene, const SceneData& data, const RenderOptions& options,
                          const ProgressFn& progress) {
  Renderer r(device, scene, data, options);
  return r.render(progress);
}

}  // namespace gridlight
