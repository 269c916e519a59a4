#include "host/render_tiles.h"

#include <chrono>

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "host/shared_types.h"

namespace gridlight {

void DeviceImage::resize(ClQueue& q, int w, int h) {
  if (w == width && h == height && rgba.size()) return;
  const size_t pixels = size_t(w) * size_t(h);
  q.runtime().check_alloc(uint64_t(pixels) * 16, "image");
  // RGBA, Z and N on the device and their copies on the host: on a CPU
  // device both live in the same memory.
  const DeviceInfo& info = q.info();
  const uint64_t image_bytes = uint64_t(pixels) * 24;
  const uint64_t phys = uint64_t(sysconf(_SC_PHYS_PAGES)) * uint64_t(sysconf(_SC_PAGE_SIZE));
  if (image_bytes > info.global_mem || (info.is_cpu && 2 * image_bytes > phys * 3 / 4))
    throw DeviceError("too little memory for a " + std::to_string(w) + "x" + std::to_string(h) + " image: it needs " +
                      std::to_string(image_bytes >> 20) + " MiB on " + info.name +
                      (info.is_cpu ? " and as much again on the host" : "") + ", more than the machine offers");
  rgba = DeviceBuffer<float>(q, pixels * 4, "image");
  z = DeviceBuffer<float>(q, pixels, "Z channel");
  n = DeviceBuffer<float>(q, pixels, "N channel");
  width = w;
  height = h;
}

bool DeviceImage::fits(ClQueue& q, int w, int h, double share) {
  const size_t pixels = size_t(w) * size_t(h);
  const DeviceInfo& info = q.info();
  const uint64_t phys = uint64_t(sysconf(_SC_PHYS_PAGES)) * uint64_t(sysconf(_SC_PAGE_SIZE));
  const uint64_t image_bytes = uint64_t(pixels) * 24;
  return uint64_t(pixels) * 16 <= info.max_alloc && double(image_bytes) <= share * double(info.global_mem) &&
         !(info.is_cpu && 2 * image_bytes > phys * 3 / 4);
}

Image DeviceImage::download(ClQueue& q) const {
  Image im;
  im.width = width;
  im.height = height;
  im.rgba = rgba.download(q, "image");
  im.z = z.download(q, "Z channel");
  im.n = n.download(q, "N channel");
  return im;
}

template <class Real>
TileRenderer<Real>::TileRenderer(ClQueue& q) : q_(q) {
  next_ = DeviceBuffer<uint32_t>(q, 1, "task counter");
  dummy_ = DeviceBuffer<uint32_t>(q, 1, "unused two-phase buffers");
}

template <class Real>
void TileRenderer<Real>::configure(int tile, int q, const std::string& geometry, size_t n_tiles, uint32_t workers) {
  const DeviceInfo& info = q_.info();
  const size_t L = size_t(tile) * size_t(tile);
  // A tile is one work-group of tile x tile work-items. 1024 is the portable
  // limit (GPUs), and PoCL's 4096-item groups overflow its thread stacks.
  const size_t max_items = std::min<size_t>(info.max_work_group, 1024);
  if (L > max_items)
    throw InputError("render.tile: " + std::to_string(tile) + "x" + std::to_string(tile) + " = " + std::to_string(L) +
                     " work-items per tile exceed the limit of " + std::to_string(max_items) + " on " + info.name +
                     " (use a tile of at most " + std::to_string(int(std::sqrt(double(max_items)))) + ")");
  const int chunk = int(std::min<size_t>(128, std::max<size_t>(1, L / 2)));
  // Where a work-group's work-items run one after another, the per-sample
  // list counts need no locked instruction (kernels/render_tiles.cl).
  const std::string options = "-DGL_TILE=" + std::to_string(tile) + " -DGL_SPP_SIDE=" + std::to_string(q) +
                              " -DGL_CHUNK=" + std::to_string(chunk) + serial_work_groups_option(info) + geometry;
  if (options != options_) {
    cl::Kernel k = q_.runtime().kernel("render_tiles", "render_tiles", options);
    // The kernel's local memory (its triangle cache and per-sample list
    // lengths), as the device's compiler laid it out.
    const uint64_t local_bytes = kernel_local_memory(q_.runtime(), k, "render_tiles");
    if (local_bytes > info.local_mem)
      throw InputError("render.tile: a " + std::to_string(tile) + "x" + std::to_string(tile) + " tile with " +
                       std::to_string(q * q) + " samples per pixel needs " + std::to_string(local_bytes / 1024) +
                       " KiB of local memory; " + info.name + " has " + std::to_string(info.local_mem / 1024) +
                       " KiB: use a smaller render.tile");
    kernels_[0] = k;
    kernels_[1] = kernels_[2] = kernels_[3] = kernels_[4] = cl::Kernel();
    options_ = options;
    tile_ = tile;
    spp_side_ = q;
  }
  uint32_t groups = info.is_cpu ? info.compute_units : info.compute_units * 8;
  if (workers > 0) groups = workers;
  groups = uint32_t(std::max<size_t>(1, std::min<size_t>(groups, n_tiles)));
  if (groups != groups_ || !work_.size()) work_ = DeviceBuffer<uint32_t>(q_, groups, "worker work");
  groups_ = groups;
  if (n_tiles != n_tiles_) {
    need_ = DeviceBuffer<uint32_t>(q_, n_tiles, "tile list needs");
    tile_stats_ = DeviceBuffer<uint32_t>(q_, 2 * n_tiles, "tile statistics");
    n_tiles_ = n_tiles;
  }
}

template <class Real>
cl::Kernel& TileRenderer<Real>::kernel(TilePass pass) {
  cl::Kernel& k = kernels_[int(pass)];
  if (!k()) k = q_.runtime().kernel("render_tiles", "render_tiles", options_ + " -DGL_TWO_PHASE=" + std::to_string(int(pass)));
  return k;
}

template <class Real>
uint64_t TileRenderer<Real>::list_bytes(uint32_t capacity) const {
  const uint64_t hit = std::is_same<Real, double>::value ? sizeof(GlHitD) : sizeof(GlHitF);
  return uint64_t(groups_) * uint64_t(tile_) * uint64_t(tile_) * uint64_t(spp_side_) * uint64_t(spp_side_) *
         GL_LIST_STRIDE(uint64_t(capacity)) * hit;
}

template <class Real>
TileRun TileRenderer<Real>::run(TilePass pass, const TileInputs& in, const ProgressFn& progress) {
  TileRun r;
  // Lists as long as the view sort expects, within an eighth of the device
  // memory (at least 64 MiB) for all workers' lists; longer ones still
  // re-render their tiles below.
  {
    const DeviceInfo& info = q_.info();
    const uint64_t budget = std::min<uint64_t>(info.max_alloc, std::max<uint64_t>(uint64_t(64) << 20, info.global_mem / 8));
    uint32_t want = capacity_;
    while (want < in.expected_list && want < (1u << 20)) want *= 2;
    while (want > capacity_ && list_bytes(want) > budget) want /= 2;
    capacity_ = std::max(capacity_, want);
    // Where the device cannot hold even these in one buffer (a small device,
    // or a memory cap): shorter lists, down to 16 entries; tiles whose lists
    // outgrow them re-render below (and fail there if they cannot fit).
    while (capacity_ > 16 && list_bytes(capacity_) > info.max_alloc) capacity_ /= 2;
  }
  work_.fill(q_, 0, "worker work");
  // Only the tiles of this run write their need (a band renders some).
  need_.fill(q_, 0, "tile list needs");
  run_batches(pass, in, *in.order, in.tasks, progress);
  // Tiles whose lists outgrew the capacity: again, with a larger one.
  for (;;) {
    const std::vector<uint32_t> need = need_.download(q_, "tile list needs");
    std::vector<uint32_t> redo;
    uint32_t most = 0;
    for (size_t i = 0; i < need.size(); ++i)
      if (need[i] > 0) {
        redo.push_back(uint32_t(i));
        most = std::max(most, need[i]);
      }
    if (redo.empty()) break;
    r.tiles_rerendered += redo.size();
    while (capacity_ < most) capacity_ *= 2;
    DeviceBuffer<uint32_t> d_redo(q_, redo, "re-render tasks", CL_MEM_READ_ONLY);
    run_batches(pass, in, d_redo, redo.size(), nullptr);
  }
  r.capacity = capacity_;
  return r;
}

template <class Real>
void TileRenderer<Real>::run_batches(TilePass pass, const TileInputs& in, DeviceBuffer<uint32_t>& tasks,
                                     size_t n_tasks, const ProgressFn& progress) {
  GlFrame fr = in.frame;
  fr.capacity = int(capacity_);
  const size_t L = size_t(tile_) * size_t(tile_);
  const uint64_t scratch_bytes = list_bytes(capacity_);
  if (scratch_.size() < scratch_bytes) scratch_ = DeviceBuffer<uint8_t>(q_, size_t(scratch_bytes), "intersection lists");
  const char* kn = "render_tiles";
  cl::Kernel& k = kernel(pass);
  const bool lists = pass != TilePass::Composite;
  const bool stores = pass == TilePass::StoreLists || pass == TilePass::StoreAllocated;
  const cl::Buffer& store = stores ? in.store->buffer() : dummy_.buffer();
  const DeviceBuffer<uint32_t>& cursor = pass == TilePass::StoreAllocated ? *in.store_cursor : dummy_;
  // Arguments 6 and 7 (the batch's task range) are set per batch below.
  set_args(k, kn, *in.faces, *in.nodes, fr, Real(in.t_center), Real(in.pix_per_unit), tasks, cl_uint(0), cl_uint(0),
           next_, *in.counts, *in.offsets, *in.refs, in.tf->color(), in.tf->opacity(), *in.wall_colors,
           scratch_.buffer(), in.image->rgba, in.image->z, in.image->n, need_, tile_stats_, work_,
           lists ? *in.sample_counts : dummy_, lists ? *in.sample_offsets : dummy_, store, in.tf->knots(),
           in.tf->knot_grid(), cursor);
  // Batches only to report progress and to let a cancel land: sized to
  // take about a quarter of a second each (from the time per task so far),
  // so that a long frame answers a cancel within a second. Scheduling
  // inside a batch is dynamic; the image does not depend on the batches.
  if (!progress || n_tasks <= 256) {
    next_.fill(q_, 0, "task counter");
    set_arg(k, 6, cl_uint(0), kn);
    set_arg(k, 7, cl_uint(n_tasks), kn);
    run_1d(q_, k, size_t(groups_) * L, L, kn);
  } else {
    using Clock = std::chrono::steady_clock;
    size_t lo = 0, step = std::max<size_t>(2 * size_t(groups_), 1);  // a first, short batch measures
    while (lo < n_tasks) {
      const size_t hi = std::min(n_tasks, lo + step);
      const auto t0 = Clock::now();
      next_.fill(q_, 0, "task counter");
      set_arg(k, 6, cl_uint(lo), kn);
      set_arg(k, 7, cl_uint(hi), kn);
      run_1d(q_, k, size_t(groups_) * L, L, kn);
      q_.finish(kn);
      const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      if (!progress(0.1 + 0.9 * double(hi) / double(n_tasks))) throw Cancelled();
      const double per_task = seconds / double(hi - lo);
      step = per_task > 0 ? std::max<size_t>(1, size_t(0.25 / per_task)) : n_tasks;
      lo = hi;
    }
  }
  q_.finish(kn);
}

template class TileRenderer<float>;
template class TileRenderer<double>;

}  // namespace gridlight
