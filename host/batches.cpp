#include "host/batches.h"

#include <algorithm>
#include <iomanip>
#include <sstream>
#include <string>

namespace gridlight {

namespace {

bool fits(const BatchLimits& lim, uint64_t slots, uint64_t nodes) {
  if (lim.max_slots && slots > lim.max_slots) return false;
  if (lim.max_nodes && nodes > lim.max_nodes) return false;
  if (lim.max_bytes && lim.bytes_per_slot * slots + lim.bytes_per_node * nodes > lim.max_bytes) return false;
  return true;
}

}  // namespace

std::vector<Batch> plan_batches(const std::vector<const FaceSource*>& sources, const std::vector<size_t>& visible,
                                const BatchLimits& limits) {
  std::vector<Batch> out;
  Batch cur;
  auto close = [&]() {
    if (!cur.parts.empty()) out.push_back(cur);
    cur = Batch{};
  };
  for (size_t s : visible) {
    const FaceSource& src = *sources[s];
    const uint32_t layers = src.layers();
    uint32_t l = 0;
    while (l < layers) {
      // The most layers from l on that fit what the batch has left (parts grow with layers).
      auto fits_left = [&](uint32_t l1) {
        return fits(limits, cur.slots + src.part_slots(l, l1), cur.nodes + src.part_nodes(l, l1).second);
      };
      uint32_t lo = l, hi = layers;  // the answer in (lo, hi], or lo when none
      while (lo < hi) {
        const uint32_t mid = lo + (hi - lo + 1) / 2;
        if (fits_left(mid)) lo = mid;
        else hi = mid - 1;
      }
      if (lo == l) {
        if (!cur.parts.empty()) {
          close();
          continue;
        }
        const uint64_t slots = src.part_slots(l, l + 1), nodes = src.part_nodes(l, l + 1).second;
        std::ostringstream m;
        m << std::fixed << std::setprecision(2) << "too little device memory to render block " << s << " ("
          << src.kind() << ") in batches: " << (layers > 1 ? "one layer of its cells" : "the block") << " has "
          << slots << " face slots and " << nodes << " nodes ("
          << double(limits.bytes_per_slot * slots + limits.bytes_per_node * nodes) / (1024 * 1024)
          << " MiB), more than a batch holds";
        if (limits.max_bytes) m << " (" << double(limits.max_bytes) / (1024 * 1024) << " MiB)";
        if (!limits.device_note.empty()) m << "; " << limits.device_note;
        throw DeviceError(m.str());
      }
      BatchPart p;
      p.source = s;
      p.l0 = l;
      p.l1 = lo;
      const auto nodes = src.part_nodes(l, lo);
      p.node_first = nodes.first;
      p.node_count = nodes.second;
      p.slots = src.part_slots(l, lo);
      p.batch_node_first = uint32_t(cur.nodes);
      p.batch_face_first = uint32_t(cur.slots);
      cur.nodes += p.node_count;
      cur.slots += p.slots;
      cur.parts.push_back(p);
      l = lo;
      if (l < layers) close();  // the rest of the block starts the next batch
    }
  }
  close();
  return out;
}

void build_batch(ClQueue& q, const std::vector<const FaceSource*>& sources, const std::vector<BlockRange>& blocks,
                 const std::vector<WallSpec>& walls, const Batch& batch, bool count_kinds, BatchGrid* out) {
  out->faces.grow(q, size_t(batch.slots), "batch face list");
  out->ranges.clear();
  out->runs.clear();
  bool has_walls = false;
  for (const BatchPart& p : batch.parts) {
    const FaceSource& src = *sources[p.source];
    src.build_part(q, out->faces, {p.batch_node_first, p.batch_face_first, uint32_t(p.source)}, p.l0, p.l1);
    out->ranges.push_back({p.batch_node_first, uint32_t(p.node_count), p.batch_face_first, uint32_t(p.slots)});
    uint64_t at = p.batch_face_first;
    for (const SlotRun& r : src.part_runs(p.l0, p.l1)) {
      if (r.count) out->runs.push_back({{uint32_t(at), uint32_t(blocks[p.source].face_first + r.first)}});
      at += r.count;
    }
    for (const WallSpec& w : walls) has_walls = has_walls || size_t(w.block) == p.source;
  }
  q.finish("batch set-up");
  if (has_walls) {
    std::vector<GlFace> faces = out->faces.download(q, "batch face list");
    faces.resize(size_t(batch.slots));
    for (const BatchPart& p : batch.parts)
      for (size_t w = 0; w < walls.size(); ++w)
        if (size_t(walls[w].block) == p.source)
          sources[p.source]->mark_wall_part(walls[w], "walls." + std::to_string(w), uint32_t(w),
                                            faces.data() + p.batch_face_first, p.l0, p.l1);
    out->faces.upload(q, faces, "batch face list");
  }
  if (count_kinds) {
    // On the device: a batch's faces are gigabytes at the sizes batches are for.
    DeviceBuffer<uint32_t> counts(q, 8, "face kind counts");
    counts.fill(q, 0, "face kind counts");
    cl::Kernel k = q.runtime().kernel("structured_faces", "count_face_kinds");
    set_args(k, "count_face_kinds", out->faces, cl_ulong(batch.slots), counts);
    const size_t items = std::min<size_t>(size_t(batch.slots + 63) / 64 * 64, 64 * 1024);
    run_1d(q, k, items, 64, "count_face_kinds");
    const std::vector<uint32_t> c = counts.download(q, "face kind counts");
    out->counts = FaceCounts{};
    out->counts.slots = batch.slots;
    out->counts.none = c[GL_FACE_NONE];
    out->counts.internal = c[GL_FACE_INTERNAL];
    out->counts.external = c[GL_FACE_EXTERNAL];
    out->counts.wall = c[GL_FACE_WALL];
    out->counts.geometry = c[GL_FACE_GEOMETRY];
  }
}

}  // namespace gridlight
