#pragma once
// The data a scene renders (SPEC 1-3), in memory: blocks of every kind the
// readers produce, each with the scene's scalar per node, and the embedded
// geometry. Blocks are numbered in the scene's data-list order, then file
// order; so are their nodes and faces (SPEC 6).
#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "gridlight/scene.h"

namespace gridlight {

// A structured (curvilinear) block. Nodes are numbered i fastest, then j, then k.
struct StructuredBlock {
  int32_t ni = 0, nj = 0, nk = 0;
  std::vector<double> x, y, z;  // one value per node
  std::vector<int32_t> iblank;  // empty: every node live; else one per node (0 = blanked)

  int64_t node_count() const { return int64_t(ni) * nj * nk; }
  int64_t node_index(int64_t i, int64_t j, int64_t k) const { return i + ni * (j + nj * k); }
  bool live(int64_t node) const { return iblank.empty() || iblank[size_t(node)] != 0; }
};

// An unstructured block (one VTK piece, one CGNS zone): nodes and cells as
// VTK numbers them. Cell c uses connectivity[cell_offsets[c] ..
// cell_offsets[c + 1]), local node indices, in VTK's node order for its type.
struct UnstructuredBlock {
  std::vector<double> x, y, z;
  std::vector<uint8_t> cell_types;    // VTK cell type numbers (SPEC 2: 10-16, 24-27)
  std::vector<int64_t> cell_offsets;  // cell count + 1 entries, starting at 0
  std::vector<int64_t> connectivity;

  int64_t node_count() const { return int64_t(x.size()); }
  int64_t cell_count() const { return cell_offsets.empty() ? 0 : int64_t(cell_offsets.size()) - 1; }
};

using BlockGeometry = std::variant<StructuredBlock, UnstructuredBlock>;

struct DataBlock {
  BlockGeometry geometry;
  std::vector<double> scalar;  // the scene's scalar, one value per node
  std::string origin;          // the file it was read from, for messages ("" for generated data)
};

// An embedded triangle mesh (SPEC 3 "geometry"), already placed in the data's
// frame: three node indices per triangle.
struct SurfaceMesh {
  std::vector<double> x, y, z;
  std::vector<uint32_t> triangles;
  std::array<double, 3> color{0.8, 0.8, 0.8};
  std::string origin;
};

struct SceneData {
  std::vector<DataBlock> blocks;
  std::vector<SurfaceMesh> geometry;  // nodes and faces numbered after all blocks'
  std::string scalar_name;
  std::vector<std::string> scalar_names;  // the scalars the first data entry offers
  std::string path;  // the data files, ", "-joined, for messages
  std::vector<std::string> warnings;
};

// Reads every data entry of the scene with the reader its content or
// data.format names, and computes only the scalar the scene selects. Throws
// InputError naming the file or the key.
SceneData load_scene_data(const Scene& scene);

// The scalar's finite values at live nodes, every block in order (for the
// automatic transfer function and the histogram).
std::vector<double> live_scalar_values(const SceneData& data);

// The quick path: a scene for data files alone (a grid and its solution), with
// the automatic camera and default_transfer_function. Paths as given (relative
// to the current directory); data receives what was loaded.
struct QuickScene {
  std::vector<std::string> files;  // grid, then solution (Plot3D)
  std::string scalar;              // "" : the reader's default (density for Q files)
  std::string format = "auto";     // data.format
  std::string colormap = "Cool to Warm";
};
Scene quick_scene(const QuickScene& request, SceneData* data);

// A transfer function that shows the whole field: range "auto", the named
// colour map over it, and opacity rising through the scalar's quantiles over
// the live nodes (the median, upper quartile, 90 % and 99 % points carry 0.02,
// 0.05, 0.12 and 0.3; the maximum 0.5), so each part of the distribution
// gets its share of the ramp.
TransferFunctionSpec default_transfer_function(const SceneData& data, const std::string& colormap);

}  // namespace gridlight
