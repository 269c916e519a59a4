#include "host/structured_faces.h"

#include <algorithm>
#include <array>

namespace gridlight {

StructuredSource::StructuredSource(const StructuredBlock& block, std::string origin, size_t number) : block_(block) {
  if (block.ni < 2 || block.nj < 2 || block.nk < 2)
    throw InputError(origin + ": block " + std::to_string(number) + ": " + std::to_string(block.ni) + "x" +
                     std::to_string(block.nj) + "x" + std::to_string(block.nk) +
                     " has no cells (every dimension must be at least 2)");
}

NodeSpan StructuredSource::nodes() const {
  NodeSpan s;
  s.x = block_.x.data();
  s.y = block_.y.data();
  s.z = block_.z.data();
  s.count = size_t(block_.node_count());
  s.iblank = block_.iblank.empty() ? nullptr : block_.iblank.data();
  return s;
}

uint64_t StructuredSource::face_slots() const { return uint64_t(gl_block_face_slots(block_.ni, block_.nj, block_.nk)); }

void StructuredSource::build_faces(ClQueue& q, DeviceBuffer<GlFace>& faces, const FacePlacement& at) const {
  build_part(q, faces, at, 0, layers());
}

std::pair<uint64_t, uint64_t> StructuredSource::part_nodes(uint32_t l0, uint32_t l1) const {
  const uint64_t plane = uint64_t(block_.ni) * uint64_t(block_.nj);
  return {plane * l0, plane * (uint64_t(l1) - l0 + 1)};  // node planes l0 .. l1
}

std::vector<SlotRun> StructuredSource::part_runs(uint32_t l0, uint32_t l1) const {
  const StructuredBlock& b = block_;
  std::vector<SlotRun> runs;
  for (int family = GL_FAMILY_I; family <= GL_FAMILY_K; ++family)
    runs.push_back({uint64_t(gl_slab_family_first(family, b.ni, b.nj, b.nk, int(l0))),
                    uint64_t(gl_slab_family_slots(family, b.ni, b.nj, b.nk, int(l0), int(l1)))});
  return runs;
}

void StructuredSource::build_part(ClQueue& q, DeviceBuffer<GlFace>& faces, const FacePlacement& at, uint32_t l0,
                                  uint32_t l1) const {
  // Live flags of the node planes the slab's faces' cells touch: l0 - 1 .. l1 + 1;
  // none for a block without iblank (every node live: live_first ~0).
  const uint64_t plane = uint64_t(block_.ni) * uint64_t(block_.nj);
  const uint64_t p0 = l0 > 0 ? l0 - 1 : 0, p1 = std::min<uint64_t>(uint64_t(block_.nk) - 1, uint64_t(l1) + 1);
  const bool all_live = block_.iblank.empty();
  std::vector<unsigned char> live(all_live ? 1 : size_t(plane * (p1 - p0 + 1)), 1);
  if (!all_live)
    for (size_t n = 0; n < live.size(); ++n) live[n] = block_.live(int64_t(plane * p0 + n)) ? 1 : 0;
  DeviceBuffer<unsigned char> live_buf(q, live, "node live flags", CL_MEM_READ_ONLY);
  GlBlock b{};
  b.ni = block_.ni;
  b.nj = block_.nj;
  b.nk = block_.nk;
  b.node_offset = gl_u32(at.node_first - uint64_t(plane * l0));  // mod 2^32: node (0,0,0) lies before the slab
  b.face_offset = at.face_first;
  b.block = at.block;
  b.k0 = int(l0);
  b.k1 = int(l1);
  cl::Kernel k = q.runtime().kernel("structured_faces", "structured_faces");
  set_args(k, "structured_faces", b, live_buf, all_live ? ~cl_ulong(0) : cl_ulong(plane * p0), faces);
  run_1d(q, k, size_t(gl_slab_runs(b)), 0, "structured_faces");
  q.finish("structured_faces");  // live_buf goes out of scope
}

void StructuredSource::mark_wall(const WallSpec& ws, const std::string& key, uint32_t wall_index, GlFace* faces) const {
  mark_wall_part(ws, key, wall_index, faces, 0, layers());
}

// SPEC 3: the external faces of the named surface whose nodes all lie inside
// the optional index ranges. The surface is one plane of the family of faces
// normal to its axis. `faces` holds the part's runs one after another.
void StructuredSource::mark_wall_part(const WallSpec& ws, const std::string&, uint32_t wall_index, GlFace* faces,
                                      uint32_t l0, uint32_t l1) const {
  const StructuredBlock& b = block_;
  const std::vector<SlotRun> runs = part_runs(l0, l1);
  const int dims[3] = {b.ni, b.nj, b.nk};
  const int a = ws.surface[0] - 'i';
  int e[3];
  for (int c = 0; c < 3; ++c) e[c] = int(gl_family_extent(a, c, b.ni, b.nj, b.nk));
  const int p = a == 0 ? 1 : 0, q = a == 2 ? 1 : 2;  // the in-plane axes
  const bool has[3] = {ws.has_i, ws.has_j, ws.has_k};
  const std::array<int, 2>* range[3] = {&ws.i, &ws.j, &ws.k};
  auto in_range = [&](const int* n) {
    for (int c = 0; c < 3; ++c)
      if (has[c] && (n[c] < (*range[c])[0] || n[c] > (*range[c])[1])) return false;
    return true;
  };
  const SlotRun& run = runs[size_t(a)];  // the part's faces of the surface's family
  uint64_t at = 0;                        // and where that run starts in the part
  for (int r = 0; r < a; ++r) at += runs[size_t(r)].count;
  int idx[3];
  idx[a] = ws.surface.substr(1) == "max" ? dims[a] - 1 : 0;
  for (idx[q] = 0; idx[q] < e[q]; ++idx[q])
    for (idx[p] = 0; idx[p] < e[p]; ++idx[p]) {
      int far[3] = {idx[0], idx[1], idx[2]};
      far[p] += 1;
      far[q] += 1;
      // The face's place in the part, if it is there: in its family's run.
      const uint64_t slot = uint64_t(gl_face_slot(a, idx[0], idx[1], idx[2], b.ni, b.nj, b.nk));
      if (slot < run.first || slot >= run.first + run.count) continue;
      GlFace& f = faces[size_t(at + slot - run.first)];
      // A face is a wall when all its nodes lie inside the ranges: its
      // lowest and highest corners bound them.
      if (in_range(idx) && in_range(far) && GL_META_KIND(f.meta) == GL_FACE_EXTERNAL)
        f.meta = GL_META(GL_META_BLOCK(f.meta), GL_WALL_KIND(wall_index));
    }
}

}  // namespace gridlight
