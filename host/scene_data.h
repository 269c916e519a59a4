#pragma once
// What a scene's "data" entries load to: one StructuredGrid holding every
// block in scene order, and the selected scalar per node (SPEC 2, 3).
#include <string>
#include <vector>

#include "io/grid.h"
#include "io/scene.h"

namespace gridlight {

struct SceneData {
  StructuredGrid grid;               // all blocks of all entries, numbered in list order
  std::vector<std::vector<double>> scalar;  // per block, one value per node
  std::string scalar_name;
  std::vector<std::string> warnings;
};

// Reads every entry's grid and solution and computes only the scalar the
// scene selects. Throws InputError naming the file or the key.
SceneData load_scene_data(const Scene& scene);

// Bounding box of live nodes: {xmin, ymin, zmin, xmax, ymax, zmax}; throws
// InputError when no node is live.
std::array<double, 6> live_bounds(const StructuredGrid& grid);

}  // namespace gridlight
