#include "host/grid_setup.h"

#include <algorithm>
#include <limits>
#include <string>

namespace gridlight {

FaceCounts count_faces(const GlFace* faces, size_t n) {
  FaceCounts c;
  c.slots = n;
  for (size_t i = 0; i < n; ++i) {
    switch (GL_META_KIND(faces[i].meta)) {
      case GL_FACE_INTERNAL: ++c.internal; break;
      case GL_FACE_EXTERNAL: ++c.external; break;
      case GL_FACE_WALL: ++c.wall; break;
      case GL_FACE_GEOMETRY: ++c.geometry; break;
      default: ++c.none; break;
    }
  }
  return c;
}

std::vector<BlockRange> lay_out_blocks(const std::vector<const FaceSource*>& sources, const std::string& origin) {
  if (sources.size() > GL_MAX_BLOCKS)
    throw InputError(origin + ": more than " + std::to_string(GL_MAX_BLOCKS) + " blocks, more than the renderer indexes");
  std::vector<BlockRange> out;
  uint64_t nodes = 0, faces = 0;
  for (size_t b = 0; b < sources.size(); ++b) {
    BlockRange r;
    r.node_first = gl_u32(nodes);
    r.face_first = gl_u32(faces);
    const uint64_t n = sources[b]->nodes().count, f = sources[b]->face_slots();
    nodes += n;
    faces += f;
    if (nodes > std::numeric_limits<gl_u32>::max() || faces > GL_MAX_FACES)
      throw InputError(origin + ": block " + std::to_string(b) +
                       ": the grid has more than 2^32 nodes or 2^31 faces, more than gridlight indexes");
    r.node_count = gl_u32(n);
    r.face_count = gl_u32(f);
    out.push_back(r);
  }
  return out;
}

DeviceGrid setup_grid(ClQueue& q, const std::vector<const FaceSource*>& sources, const std::vector<WallSpec>& walls,
                      const std::string& origin, bool prepared) {
  DeviceGrid g;
  if (!prepared)
    for (const FaceSource* s : sources) s->prepare(q);
  g.blocks = lay_out_blocks(sources, origin);
  for (const BlockRange& r : g.blocks) {
    g.node_count += r.node_count;
    g.face_slots += r.face_count;
  }
  check_walls(sources, walls);
  g.faces = DeviceBuffer<GlFace>(q, size_t(g.face_slots), "face list");
  for (size_t b = 0; b < sources.size(); ++b)
    sources[b]->build_faces(q, g.faces, {g.blocks[b].node_first, g.blocks[b].face_first, gl_u32(b)});
  q.finish("grid setup");
  std::vector<GlFace> faces = g.faces.download(q, "face list");
  for (size_t w = 0; w < walls.size(); ++w) {
    const WallSpec& ws = walls[w];
    const std::string key = "walls." + std::to_string(w);
    const size_t b = size_t(ws.block);
    sources[b]->mark_wall(ws, key, gl_u32(w), faces.data() + g.blocks[b].face_first);
  }
  if (!walls.empty()) g.faces.upload(q, faces, "face list");
  g.counts = count_faces(faces.data(), faces.size());
  for (const BlockRange& r : g.blocks) g.block_counts.push_back(count_faces(faces.data() + r.face_first, r.face_count));
  return g;
}

void check_walls(const std::vector<const FaceSource*>& sources, const std::vector<WallSpec>& walls) {
  if (walls.size() > GL_MAX_WALLS)
    throw InputError("walls: " + std::to_string(walls.size()) + " walls, more than the " +
                     std::to_string(GL_MAX_WALLS) + " the renderer indexes");
  for (size_t w = 0; w < walls.size(); ++w) {
    const WallSpec& ws = walls[w];
    const std::string key = "walls." + std::to_string(w);
    if (ws.block < 0 || size_t(ws.block) >= sources.size())
      throw InputError(key + ".block: block " + std::to_string(ws.block) + " does not exist (the data has " +
                       std::to_string(sources.size()) + " blocks)");
    sources[size_t(ws.block)]->check_wall(ws, key);
  }
}

bool live_bounds(const std::vector<const FaceSource*>& sources, std::array<double, 6>* box) {
  const double inf = std::numeric_limits<double>::infinity();
  *box = {inf, inf, inf, -inf, -inf, -inf};
  for (const FaceSource* s : sources) {
    const NodeSpan n = s->nodes();
    for (size_t i = 0; i < n.count; ++i) {
      if (!n.live(i)) continue;
      const double p[3] = {n.x[i], n.y[i], n.z[i]};
      for (size_t a = 0; a < 3; ++a) {
        (*box)[a] = std::min((*box)[a], p[a]);
        (*box)[a + 3] = std::max((*box)[a + 3], p[a]);
      }
    }
  }
  return (*box)[0] <= (*box)[3];
}

}  // namespace gridlight
