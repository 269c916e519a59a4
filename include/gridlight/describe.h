#pragma once
// What `gridlight info` prints: a dataset's blocks, node, cell and face
// counts, iblank, bounding box and the range of every scalar.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "gridlight/device.h"

namespace gridlight {

struct BlockDescription {
  std::string name;                        // a mesh file's piece or zone name, "" otherwise
  bool structured = true;
  int32_t ni = 0, nj = 0, nk = 0;          // structured blocks
  std::vector<std::pair<std::string, uint64_t>> cell_types;  // unstructured blocks: cells per type
  uint64_t nodes = 0, cells = 0;
  uint64_t faces_internal = 0, faces_external = 0;  // when DatasetDescription::faces_known
  bool has_iblank = false;
  std::map<int32_t, uint64_t> iblank_counts;  // value -> nodes
};

struct ScalarRange {
  std::string name;
  double min = 0, max = 0;  // over live nodes (Plot3D) or all values (mesh arrays)
  std::string at;           // "" (Plot3D scalars), "point" or "cell"
  int components = 1;       // > 1: min and max of the magnitude
};

struct DatasetDescription {
  std::string grid, grid_layout;          // "built-in demo" has no layout
  std::string solution, solution_layout;  // empty: no solution file
  std::vector<BlockDescription> blocks;
  bool faces_known = false;
  std::string faces_unavailable;  // why not (no device, ...)
  std::array<double, 6> box{};    // all nodes: xmin, ymin, zmin, xmax, ymax, zmax
  std::vector<ScalarRange> scalars;
  std::string default_scalar;          // mesh files: what data.scalar defaults to
  std::vector<std::string> skipped;    // mesh files: what was not read, one line each
  std::vector<std::string> warnings;   // the readers', one line each
  std::string to_text() const;
};

// Reads a Plot3D grid (or kBuiltinDemo) and optionally its solution, or a
// VTK or CGNS mesh file (format as data.format); faces are counted by the
// device's grid-setup kernels when a device opens with `device`. Throws
// InputError naming the file.
DatasetDescription describe_data(const std::string& grid, const std::string& solution, const std::string& format,
                                 const DeviceOptions& device);
// The same without face counts (faces_unavailable says "not counted"): no device is opened.
DatasetDescription describe_data(const std::string& grid, const std::string& solution, const std::string& format);

}  // namespace gridlight
