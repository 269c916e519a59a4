#include "host/view_sort.h"

#include <algorithm>
#include <chrono>

#include "host/scan.h"

namespace gridlight {
namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }
}  // namespace

ChunkPlan plan_chunks(const std::vector<BlockRange>& blocks, uint32_t min_stripe_chunks) {
  ChunkPlan p;
  for (const BlockRange& b : blocks) {
    p.ranges.push_back(cl_uint4{{b.face_first, b.face_count, p.chunks, 0}});
    p.chunks += gl_count_chunks(b.face_count);
  }
  const uint32_t m = std::max<uint32_t>(1, min_stripe_chunks);
  const uint32_t want = std::clamp<uint32_t>((p.chunks + m - 1) / m, 1, ViewSort::kMaxStripes);
  p.stripe_chunks = std::max<uint32_t>(1, (p.chunks + want - 1) / want);
  p.stripes = std::max<uint32_t>(1, (p.chunks + p.stripe_chunks - 1) / p.stripe_chunks);
  return p;
}

ViewSort::ViewSort(ClQueue& q, uint64_t face_slots, uint32_t min_stripe_chunks)
    : q_(q), min_stripe_chunks_(min_stripe_chunks) {
  rects_ = DeviceBuffer<cl_uint2>(q, size_t(face_slots), "face tile rectangles");
  bins_ = DeviceBuffer<uint16_t>(q, size_t(face_slots), "face depth bins");
  stats_ = DeviceBuffer<uint32_t>(q, 4, "view sort statistics");
}

void ViewSort::set_geometry(const std::string& geometry_options) {
  if (count_() && geometry_options == geometry_) return;
  geometry_ = geometry_options;
  const std::string options = geometry_ + serial_work_groups_option(q_.info());
  count_ = q_.runtime().kernel("view_sort", "view_sort_count", options);
  order_kernel_ = q_.runtime().kernel("view_sort", "view_sort_order", options);
  fill_ = q_.runtime().kernel("view_sort", "view_sort_fill", options);
}

ViewSortResult ViewSort::run(const DeviceBuffer<GlFace>& faces, const cl::Buffer& nodes, const GlFrame& fr,
                             const std::vector<BlockRange>& blocks, float depth_lo, float depth_hi) {
  ViewSortResult r;
  const size_t n_tiles = size_t(fr.tiles_x) * size_t(fr.tiles_y);
  if (n_tiles != n_tiles_) {
    counts_ = DeviceBuffer<uint32_t>(q_, n_tiles, "tile face counts");
    offsets_ = DeviceBuffer<uint32_t>(q_, n_tiles, "tile bucket offsets");
    cursors_ = DeviceBuffer<uint32_t>(q_, n_tiles, "tile bucket cursors");
    areas_ = DeviceBuffer<uint32_t>(q_, n_tiles, "tile box areas");
    n_tiles_ = n_tiles;
  }

  // Count per tile.
  auto t = Clock::now();
  counts_.fill(q_, 0, "tile face counts");
  stats_.fill(q_, 0, "view sort statistics");
  areas_.fill(q_, 0, "tile box areas");
  const float depth_scale = depth_hi > depth_lo ? float(double(kDepthBins) / (double(depth_hi) - double(depth_lo))) : 0.0f;
  // One launch over every range's chunks; the stripes write every bin count.
  const ChunkPlan plan = plan_chunks(blocks, min_stripe_chunks_);
  masks_.grow(q_, std::max<size_t>(plan.chunks, 1), "face chunk masks");
  bin_counts_.grow(q_, size_t(kDepthBins) * plan.stripes, "depth bin counts");
  bin_offsets_.grow(q_, size_t(kDepthBins) * plan.stripes, "depth bin offsets");
  ranges_.grow(q_, std::max<size_t>(plan.ranges.size(), 1), "view sort face ranges");
  if (!plan.ranges.empty()) ranges_.upload(q_, plan.ranges, "view sort face ranges");
  set_args(count_, "view_sort_count", faces, ranges_, cl_uint(plan.ranges.size()), plan.chunks, plan.stripe_chunks,
           nodes, fr, rects_, counts_, stats_, depth_lo, depth_scale, bins_, bin_counts_, areas_, masks_);
  run_1d(q_, count_, size_t(plan.stripes) * GL_COUNT_GROUP, GL_COUNT_GROUP, "view_sort_count");
  q_.finish("view_sort_count");
  r.t_count = ms_since(t);

  // Allocate: bucket offsets by prefix sum; the faces' front-to-back order
  // (a counting sort by nearest depth: count per bin, scan, scatter).
  t = Clock::now();
  exclusive_scan(q_, counts_, offsets_, n_tiles);
  exclusive_scan(q_, bin_counts_, bin_offsets_, size_t(kDepthBins) * plan.stripes);
  const std::vector<uint32_t> stats = stats_.download(q_, "view sort statistics");
  r.faces_in_image = stats[0];
  r.references = stats[2];
  // The order holds only the faces in the image: grown (with an eighth to
  // spare, so that turning the view does not reallocate each frame), never
  // shrunk, never past the face slots.
  if (order_.size() < std::max<uint64_t>(1, r.faces_in_image)) {
    const uint64_t need = std::max<uint64_t>(1, r.faces_in_image);
    const size_t n = size_t(std::min<uint64_t>(std::max<uint64_t>(need, rects_.size()), need + need / 8));
    order_ = DeviceBuffer<uint32_t>();
    order_rects_ = DeviceBuffer<cl_uint2>();
    order_ = DeviceBuffer<uint32_t>(q_, n, "face depth order");
    order_rects_ = DeviceBuffer<cl_uint2>(q_, n, "face depth order rectangles");
  }
  set_args(order_kernel_, "view_sort_order", ranges_, cl_uint(plan.ranges.size()), plan.chunks, plan.stripe_chunks,
           masks_, rects_, bins_, bin_offsets_, order_, order_rects_);
  run_1d(q_, order_kernel_, size_t(plan.stripes) * GL_COUNT_GROUP, GL_COUNT_GROUP, "view_sort_order");
  {
    const std::vector<uint32_t> areas = areas_.download(q_, "tile box areas");
    const double ts = double(fr.tile) * double(fr.spp_side);
    uint32_t most = 0;
    for (uint32_t a : areas) most = std::max(most, a);
    r.max_box_density = double(most) / (ts * ts);
  }
  r.t_allocate = ms_since(t);

  // Fill, front to back.
  t = Clock::now();
  if (refs_.size() < std::max<uint64_t>(1, r.references))
    refs_ = DeviceBuffer<uint32_t>(q_, size_t(std::max<uint64_t>(1, r.references)), "face references");
  cursors_.fill(q_, 0, "tile bucket cursors");
  if (r.faces_in_image > 0) {
    set_args(fill_, "view_sort_fill", order_, cl_uint(r.faces_in_image), order_rects_, cl_int(fr.tiles_x), offsets_,
             cursors_, refs_);
    // Groups own interleaved tile rows and each reads the whole order: a
    // CPU's threads, or a GPU's compute units a few times over.
    const DeviceInfo& info = q_.info();
    const size_t local = 64;
    const size_t groups = std::max<size_t>(1, std::min<size_t>(info.is_cpu ? info.compute_units : 4 * info.compute_units,
                                                               size_t(fr.tiles_y)));
    run_1d(q_, fill_, groups * local, local, "view_sort_fill");
  }
  q_.finish("view_sort_fill");
  r.t_fill = ms_since(t);
  return r;
}

}  // namespace gridlight
