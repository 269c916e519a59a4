#pragma once
// Grid setup (thesis 5.2): the face list of a whole scene on the device.
// Blocks are laid out one after another, nodes and faces numbered block by
// block (SPEC 6); each block's face source builds its faces into its range;
// the scene's walls are marked on the faces they name.
#include <array>
#include <cstdint>
#include <vector>

#include "host/face_source.h"

namespace gridlight {

struct FaceCounts {
  uint64_t slots = 0, internal = 0, external = 0, wall = 0, geometry = 0, none = 0;
  uint64_t existing() const { return internal + external + wall + geometry; }
  FaceCounts& operator+=(const FaceCounts& o) {
    slots += o.slots, internal += o.internal, external += o.external, wall += o.wall, geometry += o.geometry;
    none += o.none;
    return *this;
  }
};
FaceCounts count_faces(const GlFace* faces, size_t n);

// One block's place in the global node and face lists.
struct BlockRange {
  uint32_t node_first = 0, node_count = 0;
  uint32_t face_first = 0, face_count = 0;
};

struct DeviceGrid {
  std::vector<BlockRange> blocks;
  uint64_t node_count = 0;
  uint64_t face_slots = 0;  // kind NONE included
  DeviceBuffer<GlFace> faces;
  FaceCounts counts;                     // over all blocks
  std::vector<FaceCounts> block_counts;  // per block
};

// Block ranges for the sources in order; throws InputError (naming `origin`)
// when the scene has more blocks, nodes or faces than the kernels index.
std::vector<BlockRange> lay_out_blocks(const std::vector<const FaceSource*>& sources, const std::string& origin);

// Builds the face list; `walls` as in the scene (wall w marks faces
// GL_WALL_KIND(w)). Throws InputError naming "walls.N.block" for a block that
// does not exist or has no wall surfaces. prepared: the sources' prepare()
// has run.
DeviceGrid setup_grid(ClQueue& q, const std::vector<const FaceSource*>& sources, const std::vector<WallSpec>& walls,
                      const std::string& origin, bool prepared = false);

// The checks of setup_grid's walls without a face list (a render in batches).
void check_walls(const std::vector<const FaceSource*>& sources, const std::vector<WallSpec>& walls);

// Bounding box of the live nodes {xmin, ymin, zmin, xmax, ymax, zmax}; false
// when no node is live.
bool live_bounds(const std::vector<const FaceSource*>& sources, std::array<double, 6>* box);

}  // namespace gridlight
