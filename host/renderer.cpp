#include "host/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <limits>
#include <sstream>

#include "host/grid_setup.h"
#include "kernels/shared/frame.h"

namespace gridlight {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}
double norm(const double a[3]) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// Exclusive scan of `n` uints in place-free form: out = scan(in). Recursive
// over block sums (kernels/scan.cl).
void exclusive_scan(ClRuntime& rt, DeviceBuffer<uint32_t>& in, DeviceBuffer<uint32_t>& out, size_t n) {
  const size_t L = 128, per = 2 * L;
  const size_t groups = (n + per - 1) / per;
  DeviceBuffer<uint32_t> sums(rt, groups, "scan block sums");
  cl::Kernel k = rt.kernel("scan", "scan_blocks");
  set_arg(k, 0, in, "scan_blocks");
  set_arg(k, 1, out, "scan_blocks");
  set_arg(k, 2, sums, "scan_blocks");
  set_arg(k, 3, cl_uint(n), "scan_blocks");
  set_arg(k, 4, cl::Local(per * sizeof(uint32_t)), "scan_blocks");
  run_1d(rt, k, groups * L, L, "scan_blocks");
  if (groups > 1) {
    DeviceBuffer<uint32_t> scanned(rt, groups, "scan block offsets");
    exclusive_scan(rt, sums, scanned, groups);
    cl::Kernel add = rt.kernel("scan", "scan_add");
    set_arg(add, 0, out, "scan_add");
    set_arg(add, 1, scanned, "scan_add");
    set_arg(add, 2, cl_uint(n), "scan_add");
    run_1d(rt, add, n, L, "scan_add");
  }
}

template <class Real>
std::vector<Real> to_real(const std::vector<double>& v) {
  return std::vector<Real>(v.begin(), v.end());
}

// Marks the scene's walls in the face list (SPEC 3): external faces of the
// named block surface whose nodes all lie inside the optional index ranges.
void mark_walls(const Scene& scene, const StructuredGrid& grid, const std::vector<GlBlock>& blocks,
                std::vector<GlFace>& faces) {
  for (size_t w = 0; w < scene.walls.size(); ++w) {
    const WallSpec& ws = scene.walls[w];
    const std::string key = "walls." + std::to_string(w);
    if (ws.block < 0 || size_t(ws.block) >= grid.blocks.size())
      throw InputError(key + ".block: block " + std::to_string(ws.block) + " does not exist (the data has " +
                       std::to_string(grid.blocks.size()) + " blocks)");
    const GlBlock& b = blocks[size_t(ws.block)];
    const int ni = b.ni, nj = b.nj, nk = b.nk;
    const uint64_t n_i = uint64_t(ni) * (nj - 1) * (nk - 1), n_j = uint64_t(ni - 1) * nj * (nk - 1);
    const char axis = ws.surface[0];
    const bool max_side = ws.surface.substr(1) == "max";
    auto in_range = [&](int i, int j, int k) {
      return (!ws.has_i || (i >= ws.i[0] && i <= ws.i[1])) && (!ws.has_j || (j >= ws.j[0] && j <= ws.j[1])) &&
             (!ws.has_k || (k >= ws.k[0] && k <= ws.k[1]));
    };
    auto mark = [&](uint64_t slot, bool inside) {
      GlFace& f = faces[size_t(b.face_offset + slot)];
      if (inside && GL_KIND(f.kind) == GL_FACE_EXTERNAL) f.kind = GL_FACE_WALL | gl_i32(w << 4);
    };
    if (axis == 'i') {
      const int i = max_side ? ni - 1 : 0;
      for (int k = 0; k + 1 < nk; ++k)
        for (int j = 0; j + 1 < nj; ++j)
          mark(uint64_t(i) + uint64_t(ni) * (j + uint64_t(nj - 1) * k),
               in_range(i, j, k) && in_range(i, j + 1, k + 1));
    } else if (axis == 'j') {
      const int j = max_side ? nj - 1 : 0;
      for (int k = 0; k + 1 < nk; ++k)
        for (int i = 0; i + 1 < ni; ++i)
          mark(n_i + uint64_t(i) + uint64_t(ni - 1) * (j + uint64_t(nj) * k),
               in_range(i, j, k) && in_range(i + 1, j, k + 1));
    } else {
      const int k = max_side ? nk - 1 : 0;
      for (int j = 0; j + 1 < nj; ++j)
        for (int i = 0; i + 1 < ni; ++i)
          mark(n_i + n_j + uint64_t(i) + uint64_t(ni - 1) * (j + uint64_t(nj - 1) * k),
               in_range(i, j, k) && in_range(i + 1, j + 1, k));
    }
  }
}

template <class Real>
RenderResult render_impl(ClRuntime& rt, const Scene& scene, const SceneData& data, const ProgressFn& progress) {
  const auto t_start = Clock::now();
  RenderResult result;
  RenderStats& st = result.stats;
  st.device = rt.info().name + " (" + rt.info().platform + ")";
  const bool dbl = std::is_same<Real, double>::value;
  if (dbl && !rt.info().fp64)
    throw DeviceError("render.precision: double needs fp64, which " + rt.info().name + " does not offer");
  if (scene.render.optical_model != "averaged")
    throw InputError("render.optical_model: '" + scene.render.optical_model +
                     "' is not implemented yet in this build; use \"averaged\"");
  if (!scene.geometry.empty())
    throw InputError("geometry: embedded geometry is not implemented yet in this build");

  const StructuredGrid& grid = data.grid;
  const std::array<double, 6> box = live_bounds(grid);
  const ResolvedCamera cam = resolve_camera(scene.camera, box);
  const int W = scene.image.width, H = scene.image.height;
  const int q = int(std::lround(std::sqrt(double(scene.image.samples_per_pixel))));
  const int tile = scene.render.tile;

  // Grid setup: faces and their kinds, then walls.
  auto t = Clock::now();
  DeviceGrid dg = setup_faces(rt, grid);
  if (!scene.walls.empty()) {
    std::vector<GlFace> faces = dg.faces.download(rt, "face list");
    mark_walls(scene, grid, dg.blocks, faces);
    dg.faces.upload(rt, faces, "face list");
  } else {
    st.skipped.push_back("walls: none in the scene, no wall marking or shading");
  }
  st.faces_total = count_faces(dg.faces.download(rt, "face list")).existing();
  st.t_grid_setup = ms_since(t);

  // Scalar range and unit distance.
  double smin = std::numeric_limits<double>::infinity(), smax = -smin;
  for (size_t b = 0; b < grid.blocks.size(); ++b)
    for (size_t n = 0; n < data.scalar[b].size(); ++n)
      if (grid.blocks[b].live(int64_t(n))) {
        smin = std::min(smin, data.scalar[b][n]);
        smax = std::max(smax, data.scalar[b][n]);
      }
  double r0 = smin, r1 = smax;
  if (!scene.transfer_function.range_auto) {
    r0 = scene.transfer_function.range[0];
    r1 = scene.transfer_function.range[1];
  }
  const double diag = std::sqrt((box[3] - box[0]) * (box[3] - box[0]) + (box[4] - box[1]) * (box[4] - box[1]) +
                                (box[5] - box[2]) * (box[5] - box[2]));
  const double unit = scene.transfer_function.unit_distance_auto ? diag / 100 : scene.transfer_function.unit_distance;
  if (!(unit > 0)) throw InputError("transfer_function.unit_distance: the live nodes span no volume (auto unit distance is 0)");

  // Frame parameters.
  GlFrame fr{};
  fr.width = W;
  fr.height = H;
  fr.tile = tile;
  fr.tiles_x = (W + tile - 1) / tile;
  fr.tiles_y = (H + tile - 1) / tile;
  fr.spp_side = q;
  fr.perspective = cam.perspective;
  fr.n_blocks = int(grid.blocks.size());
  fr.termination = float(scene.render.termination);
  fr.inv_unit_distance = float(1.0 / unit);
  fr.range0 = float(r0);
  fr.inv_range = r1 > r0 ? float(1.0 / (r1 - r0)) : 0.0f;
  const double hh = 2 * cam.parallel_scale, ww = hh * W / H;
  const double hp = 2 * std::tan(cam.view_angle * M_PI / 360.0), wp = hp * W / H;
  fr.persp_w = float(wp);
  fr.persp_h = float(hp);
  const auto& tf = scene.transfer_function;
  if (tf.color.size() > GL_MAX_TF_POINTS || tf.opacity.size() > GL_MAX_TF_POINTS)
    throw InputError("transfer_function: more than " + std::to_string(GL_MAX_TF_POINTS) + " points");
  fr.n_color = int(tf.color.size());
  fr.n_opacity = int(tf.opacity.size());
  std::vector<float> tf_color, tf_opacity, wall_colors;
  for (auto& p : tf.color) tf_color.insert(tf_color.end(), {float(p[0]), float(p[1]), float(p[2]), float(p[3])});
  for (auto& p : tf.opacity) tf_opacity.insert(tf_opacity.end(), {float(p[0]), float(p[1])});
  for (auto& w : scene.walls) wall_colors.insert(wall_colors.end(), {float(w.color[0]), float(w.color[1]), float(w.color[2])});
  if (wall_colors.empty()) wall_colors.assign(3, 0.0f);
  fr.n_walls = int(scene.walls.size());

  // Nodes relative to the data centre (double on the host, then Real).
  const double centre[3] = {(box[0] + box[3]) / 2, (box[1] + box[4]) / 2, (box[2] + box[5]) / 2};
  std::vector<Real> nodes_in;
  nodes_in.reserve(size_t(dg.node_count) * 4);
  for (size_t b = 0; b < grid.blocks.size(); ++b) {
    const StructuredBlock& blk = grid.blocks[b];
    for (size_t n = 0; n < blk.x.size(); ++n) {
      nodes_in.push_back(Real(blk.x[n] - centre[0]));
      nodes_in.push_back(Real(blk.y[n] - centre[1]));
      nodes_in.push_back(Real(blk.z[n] - centre[2]));
      nodes_in.push_back(Real(data.scalar[b][n]));
    }
  }
  const double rel[3] = {centre[0] - cam.position[0], centre[1] - cam.position[1], centre[2] - cam.position[2]};
  const double cu0 = rel[0] * cam.u[0] + rel[1] * cam.u[1] + rel[2] * cam.u[2];
  const double cv0 = rel[0] * cam.v[0] + rel[1] * cam.v[1] + rel[2] * cam.v[2];
  const double cw0 = rel[0] * cam.w[0] + rel[1] * cam.w[1] + rel[2] * cam.w[2];
  const double pix = W / ww;  // pixels per unit (equal along u and v)
  std::vector<Real> params = {Real(cam.u[0]), Real(cam.u[1]), Real(cam.u[2]), Real(cam.v[0]), Real(cam.v[1]),
                              Real(cam.v[2]), Real(cam.w[0]), Real(cam.w[1]), Real(cam.w[2]), Real(cu0),
                              Real(cv0),      Real(cw0),      Real(pix),      Real(pix),      Real(W / 2.0),
                              Real(H / 2.0)};
  const double t_center = cam.perspective ? 0.0 : -cw0;

  std::string opts = "-DGL_TILE=" + std::to_string(tile) + " -DGL_SPP_SIDE=" + std::to_string(q);
  if (cam.perspective) opts += " -DGL_PERSPECTIVE";
  if (dbl) opts += " -DGL_DOUBLE";
  const std::string geo_opts = std::string(cam.perspective ? "-DGL_PERSPECTIVE" : "") + (dbl ? " -DGL_DOUBLE" : "");

  // Transform.
  t = Clock::now();
  const uint32_t n_nodes = uint32_t(dg.node_count);
  DeviceBuffer<Real> d_in(rt, nodes_in, "node positions", CL_MEM_READ_ONLY);
  DeviceBuffer<Real> d_nodes(rt, nodes_in.size(), "transformed nodes");
  DeviceBuffer<Real> d_params(rt, params, "view parameters", CL_MEM_READ_ONLY);
  {
    cl::Kernel k = rt.kernel("transform", "transform_nodes", geo_opts);
    set_arg(k, 0, d_in, "transform_nodes");
    set_arg(k, 1, d_nodes, "transform_nodes");
    set_arg(k, 2, cl_uint(n_nodes), "transform_nodes");
    set_arg(k, 3, d_params, "transform_nodes");
    run_1d(rt, k, n_nodes, 0, "transform_nodes");
    cl_check(rt.queue().finish(), "clFinish", "transform_nodes");
  }
  st.t_transform = ms_since(t);
  if (progress) progress(0.05);

  // View sort: count.
  const size_t n_tiles = size_t(fr.tiles_x) * size_t(fr.tiles_y);
  const uint32_t n_slots = uint32_t(dg.face_slots);
  t = Clock::now();
  DeviceBuffer<cl_int4> d_rects(rt, n_slots, "face tile rectangles");
  DeviceBuffer<uint32_t> d_counts(rt, n_tiles, "tile face counts");
  DeviceBuffer<uint32_t> d_sort_stats(rt, 4, "view sort statistics");
  d_counts.fill(rt, 0, "tile face counts");
  d_sort_stats.fill(rt, 0, "view sort statistics");
  {
    cl::Kernel k = rt.kernel("view_sort", "view_sort_count", geo_opts);
    set_arg(k, 0, dg.faces, "view_sort_count");
    set_arg(k, 1, cl_uint(n_slots), "view_sort_count");
    set_arg(k, 2, d_nodes, "view_sort_count");
    set_arg(k, 3, fr, "view_sort_count");
    set_arg(k, 4, d_rects, "view_sort_count");
    set_arg(k, 5, d_counts, "view_sort_count");
    set_arg(k, 6, d_sort_stats, "view_sort_count");
    run_1d(rt, k, n_slots, 0, "view_sort_count");
    cl_check(rt.queue().finish(), "clFinish", "view_sort_count");
  }
  st.t_sort_count = ms_since(t);

  // Allocate: exclusive prefix sum of the counts.
  t = Clock::now();
  DeviceBuffer<uint32_t> d_offsets(rt, n_tiles, "tile bucket offsets");
  exclusive_scan(rt, d_counts, d_offsets, n_tiles);
  std::vector<uint32_t> sort_stats = d_sort_stats.download(rt, "view sort statistics");
  st.faces_in_image = sort_stats[0];
  st.faces_culled = sort_stats[1];
  st.face_references = sort_stats[2];
  st.t_sort_allocate = ms_since(t);

  // Fill.
  t = Clock::now();
  DeviceBuffer<uint32_t> d_refs(rt, std::max<size_t>(1, st.face_references), "face references");
  DeviceBuffer<uint32_t> d_cursors(rt, n_tiles, "tile bucket cursors");
  d_cursors.fill(rt, 0, "tile bucket cursors");
  {
    cl::Kernel k = rt.kernel("view_sort", "view_sort_fill", geo_opts);
    set_arg(k, 0, cl_uint(n_slots), "view_sort_fill");
    set_arg(k, 1, d_rects, "view_sort_fill");
    set_arg(k, 2, cl_int(fr.tiles_x), "view_sort_fill");
    set_arg(k, 3, d_offsets, "view_sort_fill");
    set_arg(k, 4, d_cursors, "view_sort_fill");
    set_arg(k, 5, d_refs, "view_sort_fill");
    run_1d(rt, k, n_slots, 0, "view_sort_fill");
    cl_check(rt.queue().finish(), "clFinish", "view_sort_fill");
  }
  st.t_sort_fill = ms_since(t);
  if (progress) progress(0.1);

  // Task order: largest bucket first.
  t = Clock::now();
  size_t padded = 1;
  while (padded < n_tiles) padded <<= 1;
  DeviceBuffer<cl_ulong> d_keys(rt, padded, "task keys");
  DeviceBuffer<uint32_t> d_order(rt, n_tiles, "task order");
  {
    cl::Kernel kk = rt.kernel("task_order", "task_keys");
    set_arg(kk, 0, d_counts, "task_keys");
    set_arg(kk, 1, cl_uint(n_tiles), "task_keys");
    set_arg(kk, 2, d_keys, "task_keys");
    set_arg(kk, 3, cl_uint(padded), "task_keys");
    run_1d(rt, kk, padded, 0, "task_keys");
    cl::Kernel bs = rt.kernel("task_order", "bitonic_step");
    set_arg(bs, 0, d_keys, "bitonic_step");
    for (size_t k = 2; k <= padded; k <<= 1)
      for (size_t j = k >> 1; j > 0; j >>= 1) {
        set_arg(bs, 1, cl_uint(j), "bitonic_step");
        set_arg(bs, 2, cl_uint(k), "bitonic_step");
        run_1d(rt, bs, padded, 0, "bitonic_step");
      }
    cl::Kernel ex = rt.kernel("task_order", "task_extract");
    set_arg(ex, 0, d_keys, "task_extract");
    set_arg(ex, 1, cl_uint(n_tiles), "task_extract");
    set_arg(ex, 2, d_order, "task_extract");
    run_1d(rt, ex, n_tiles, 0, "task_extract");
    cl_check(rt.queue().finish(), "clFinish", "task_order");
  }
  st.t_task_order = ms_since(t);

  // Render.
  t = Clock::now();
  const size_t L = size_t(tile) * size_t(tile);
  if (L > rt.info().max_work_group)
    throw InputError("render.tile: " + std::to_string(tile) + "x" + std::to_string(tile) + " = " + std::to_string(L) +
                     " work-items per tile exceed the device's work-group limit of " +
                     std::to_string(rt.info().max_work_group));
  uint32_t groups = rt.info().is_cpu ? rt.info().compute_units : rt.info().compute_units * 8;
  if (const char* env = std::getenv("GRIDLIGHT_WORKERS")) groups = uint32_t(std::max(1, std::atoi(env)));
  groups = uint32_t(std::max<size_t>(1, std::min<size_t>(groups, n_tiles)));
  st.workers = groups;
  const int chunk = int(std::min<size_t>(64, std::max<size_t>(1, L / 2)));
  const std::string render_opts = opts + " -DGL_CHUNK=" + std::to_string(chunk);
  const size_t spp = size_t(q) * size_t(q);
  DeviceBuffer<float> d_rgba(rt, size_t(W) * H * 4, "image");
  DeviceBuffer<float> d_z(rt, size_t(W) * H, "Z channel");
  DeviceBuffer<float> d_n(rt, size_t(W) * H, "N channel");
  DeviceBuffer<uint32_t> d_need(rt, n_tiles, "tile list needs");
  DeviceBuffer<uint32_t> d_tile_stats(rt, 2 * n_tiles, "tile statistics");
  DeviceBuffer<uint32_t> d_work(rt, groups, "worker work");
  DeviceBuffer<uint32_t> d_next(rt, 1, "task counter");
  d_work.fill(rt, 0, "worker work");
  DeviceBuffer<cl_float> d_tfc(rt, tf_color, "transfer function colours", CL_MEM_READ_ONLY);
  DeviceBuffer<cl_float> d_tfo(rt, tf_opacity, "transfer function opacities", CL_MEM_READ_ONLY);
  DeviceBuffer<cl_float> d_walls(rt, wall_colors, "wall colours", CL_MEM_READ_ONLY);
  cl::Kernel rk = rt.kernel("render", "render_tiles", render_opts);

  auto run_render = [&](DeviceBuffer<uint32_t>& tasks, size_t n_tasks, uint32_t capacity, bool report) {
    fr.capacity = int(capacity);
    const size_t hit_bytes = dbl ? 24 : 16;
    const uint64_t scratch_bytes = uint64_t(groups) * L * spp * capacity * hit_bytes;
    DeviceBuffer<uint8_t> d_scratch(rt, size_t(scratch_bytes), "intersection lists");
    const char* kn = "render_tiles";
    set_arg(rk, 0, dg.faces, kn);
    set_arg(rk, 1, d_nodes, kn);
    set_arg(rk, 2, fr, kn);
    set_arg(rk, 3, Real(t_center), kn);
    set_arg(rk, 4, Real(pix), kn);
    set_arg(rk, 5, tasks, kn);
    set_arg(rk, 8, d_next, kn);
    set_arg(rk, 9, d_counts, kn);
    set_arg(rk, 10, d_offsets, kn);
    set_arg(rk, 11, d_refs, kn);
    set_arg(rk, 12, d_tfc, kn);
    set_arg(rk, 13, d_tfo, kn);
    set_arg(rk, 14, d_walls, kn);
    set_arg(rk, 15, d_scratch.buffer(), kn);
    set_arg(rk, 16, d_rgba, kn);
    set_arg(rk, 17, d_z, kn);
    set_arg(rk, 18, d_n, kn);
    set_arg(rk, 19, d_need, kn);
    set_arg(rk, 20, d_tile_stats, kn);
    set_arg(rk, 21, d_work, kn);
    // Batches only for progress reports; scheduling inside a batch is dynamic.
    const size_t batches = report && n_tasks > 256 ? 20 : 1;
    for (size_t bi = 0; bi < batches; ++bi) {
      const size_t lo = n_tasks * bi / batches, hi = n_tasks * (bi + 1) / batches;
      d_next.fill(rt, 0, "task counter");
      set_arg(rk, 6, cl_uint(lo), kn);
      set_arg(rk, 7, cl_uint(hi), kn);
      run_1d(rt, rk, size_t(groups) * L, L, kn);
      if (batches > 1) {
        cl_check(rt.queue().finish(), "clFinish", kn);
        if (progress) progress(0.1 + 0.9 * double(hi) / double(n_tasks));
      }
    }
    cl_check(rt.queue().finish(), "clFinish", kn);
  };

  uint32_t capacity = 64;
  run_render(d_order, n_tiles, capacity, true);
  // Lists that outgrew their capacity: re-render those tiles, never drop a crossing.
  for (;;) {
    std::vector<uint32_t> need = d_need.download(rt, "tile list needs");
    std::vector<uint32_t> redo;
    uint32_t most = 0;
    for (size_t i = 0; i < need.size(); ++i)
      if (need[i] > 0) {
        redo.push_back(uint32_t(i));
        most = std::max(most, need[i]);
      }
    if (redo.empty()) break;
    st.tiles_rerendered += redo.size();
    while (capacity < most) capacity *= 2;
    DeviceBuffer<uint32_t> d_redo(rt, redo, "re-render tasks", CL_MEM_READ_ONLY);
    run_render(d_redo, redo.size(), capacity, false);
  }
  st.list_capacity = capacity;
  st.t_render = ms_since(t);

  // Results.
  result.image.width = W;
  result.image.height = H;
  result.image.rgba = d_rgba.download(rt, "image");
  result.image.z = d_z.download(rt, "Z channel");
  result.image.n = d_n.download(rt, "N channel");
  std::vector<uint32_t> counts = d_counts.download(rt, "tile face counts");
  std::vector<uint32_t> tstats = d_tile_stats.download(rt, "tile statistics");
  std::vector<uint32_t> work = d_work.download(rt, "worker work");
  st.tiles = n_tiles;
  uint64_t nonempty_samples = 0;
  for (size_t i = 0; i < n_tiles; ++i) {
    st.largest_task = std::max<uint64_t>(st.largest_task, counts[i]);
    st.tiles_nonempty += counts[i] > 0;
    st.intersections += tstats[2 * i];
    nonempty_samples += tstats[2 * i + 1];
    size_t bin = 0;
    for (uint32_t c = counts[i]; c > 0; c >>= 1) ++bin;
    if (st.tile_cost_histogram.size() <= bin) st.tile_cost_histogram.resize(bin + 1, 0);
    st.tile_cost_histogram[bin]++;
  }
  uint64_t empty_pixels = 0;
  for (size_t p = 0; p < size_t(W) * H; ++p) empty_pixels += result.image.rgba[4 * p + 3] == 0.0f;
  st.empty_pixels_percent = 100.0 * double(empty_pixels) / (double(W) * H);
  st.depth_complexity = nonempty_samples ? double(st.intersections) / double(nonempty_samples) : 0;
  st.bucket_ratio = st.faces_in_image ? double(st.face_references) / double(st.faces_in_image) : 0;
  uint64_t total_work = 0, max_work = 0;
  for (uint32_t w : work) {
    total_work += w;
    max_work = std::max<uint64_t>(max_work, w);
  }
  // Kernels cannot read a clock: each worker's busy time is the render time
  // shared out by the face references it processed (an estimate).
  for (uint32_t w : work)
    st.worker_busy_ms.push_back(max_work ? st.t_render * double(w) / double(max_work) : 0);
  st.r_n_ms = 0;
  for (double b : st.worker_busy_ms) st.r_n_ms += b;
  st.b_n_percent = groups ? 100.0 * (1.0 - st.r_n_ms / (groups * st.t_render + 1e-300)) : 0;
  (void)total_work;
  st.t_total = ms_since(t_start);
  if (progress) progress(1.0);
  return result;
}

}  // namespace

ResolvedCamera resolve_camera(const CameraSpec& spec, const std::array<double, 6>& box) {
  ResolvedCamera c;
  c.perspective = spec.perspective;
  c.view_angle = spec.view_angle;
  const double centre[3] = {(box[0] + box[3]) / 2, (box[1] + box[4]) / 2, (box[2] + box[5]) / 2};
  const double dx = box[3] - box[0], dy = box[4] - box[1], dz = box[5] - box[2];
  const double diag = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!spec.has_position && !spec.has_focal_point) {
    for (int a = 0; a < 3; ++a) {
      c.focal[a] = centre[a];
      c.position[a] = centre[a];
    }
    c.position[2] += 2 * diag;
  } else {
    for (int a = 0; a < 3; ++a) {
      c.focal[a] = spec.focal_point[size_t(a)];
      c.position[a] = spec.position[size_t(a)];
    }
  }
  c.parallel_scale = spec.parallel_scale_auto ? 1.05 * 0.5 * std::max(dx, dy) : spec.parallel_scale;
  if (!(c.parallel_scale > 0)) c.parallel_scale = 1.05 * 0.5 * std::max(diag, 1e-30);
  double w[3] = {c.position[0] - c.focal[0], c.position[1] - c.focal[1], c.position[2] - c.focal[2]};
  const double wl = norm(w);
  if (!(wl > 0)) throw InputError("camera.position: must differ from camera.focal_point");
  for (double& x : w) x /= wl;
  const double up[3] = {spec.view_up[0], spec.view_up[1], spec.view_up[2]};
  double u[3];
  cross(up, w, u);
  const double ul = norm(u);
  if (!(ul > 1e-12 * std::max(1.0, norm(up))))
    throw InputError("camera.view_up: must not be parallel to the view direction");
  for (double& x : u) x /= ul;
  double v[3];
  cross(w, u, v);
  for (int a = 0; a < 3; ++a) {
    c.u[a] = u[a];
    c.v[a] = v[a];
    c.w[a] = w[a];
  }
  return c;
}

RenderResult render_scene(ClRuntime& rt, const Scene& scene, const SceneData& data, const ProgressFn& progress) {
  if (scene.render.precision == "double") return render_impl<double>(rt, scene, data, progress);
  return render_impl<float>(rt, scene, data, progress);
}

nlohmann::json RenderStats::to_json() const {
  nlohmann::json j;
  j["device"] = device;
  j["time_ms"] = {{"grid_setup", t_grid_setup}, {"transform", t_transform},     {"view_sort_count", t_sort_count},
                  {"view_sort_allocate", t_sort_allocate}, {"view_sort_fill", t_sort_fill},
                  {"task_order", t_task_order}, {"render", t_render}, {"composite", t_composite}, {"total", t_total}};
  j["faces"] = {{"total", faces_total}, {"culled", faces_culled}, {"in_image", faces_in_image}};
  j["face_references"] = face_references;
  j["bucket_ratio"] = bucket_ratio;
  j["largest_task"] = largest_task;
  j["tiles"] = {{"total", tiles}, {"nonempty", tiles_nonempty}};
  j["tile_cost_histogram_log2"] = tile_cost_histogram;
  j["empty_pixels_percent"] = empty_pixels_percent;
  j["depth_complexity"] = depth_complexity;
  j["intersections"] = intersections;
  j["workers"] = workers;
  j["worker_busy_ms_estimated"] = worker_busy_ms;
  j["R_n_ms"] = r_n_ms;
  j["B_n_percent"] = b_n_percent;
  j["list_capacity"] = list_capacity;
  j["tiles_rerendered"] = tiles_rerendered;
  j["skipped"] = skipped;
  return j;
}

std::string RenderStats::to_text() const {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2);
  s << "device: " << device << "\n";
  s << "time (ms): grid setup " << t_grid_setup << ", transform " << t_transform << ", view sort count "
    << t_sort_count << " / allocate " << t_sort_allocate << " / fill " << t_sort_fill << ", task order "
    << t_task_order << ", render " << t_render << " (composite included), total " << t_total << "\n";
  s << "faces: " << faces_total << " total, " << faces_culled << " culled, " << faces_in_image << " in image\n";
  s << "face references: " << face_references << ", bucket ratio " << bucket_ratio << "\n";
  s << "tiles: " << tiles << " (" << tiles_nonempty << " with faces), largest task " << largest_task << " faces\n";
  s << "tile cost (faces per tile, log2 bins 0,1,2-3,4-7,...):";
  for (auto c : tile_cost_histogram) s << " " << c;
  s << "\n";
  s << "empty pixels: " << empty_pixels_percent << "%, depth complexity " << depth_complexity
    << " intersections per non-empty sample (" << intersections << " in all)\n";
  s << "workers: " << workers << ", busy (ms, estimated from work shares):";
  for (double b : worker_busy_ms) s << " " << b;
  s << ", R_n " << r_n_ms << " ms, B_n " << b_n_percent << "%\n";
  s << "intersection lists: capacity " << list_capacity << ", tiles re-rendered " << tiles_rerendered << "\n";
  for (auto& k : skipped) s << "skipped: " << k << "\n";
  return s.str();
}

}  // namespace gridlight
