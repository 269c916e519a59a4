#pragma once
// In-memory grids: curvilinear (Plot3D-style) blocks with node coordinates,
// optional iblank, and per-node variables from a solution or function file.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace gridlight {

// One structured block. Nodes are numbered i fastest, then j, then k.
struct StructuredBlock {
  int32_t ni = 0, nj = 0, nk = 0;
  std::vector<double> x, y, z;  // one value per node
  std::vector<int32_t> iblank;  // empty: every node live; else one per node (0 = blanked)

  int64_t node_count() const { return int64_t(ni) * nj * nk; }
  int64_t node_index(int64_t i, int64_t j, int64_t k) const { return i + ni * (j + nj * k); }
  bool live(int64_t node) const { return iblank.empty() || iblank[size_t(node)] != 0; }
};

// Per-block variables of a Q file (5 conserved variables, plus any extra
// OVERFLOW variables) or a function file (any number).
struct BlockVariables {
  std::array<double, 4> freestream = {0, 0, 0, 0};  // Q: mach, alpha, reynolds, time
  std::vector<std::vector<double>> vars;            // vars[v][node]
};

struct Solution {
  bool is_function_file = false;  // true: vars are function variables f0, f1, ...
  std::vector<BlockVariables> blocks;
};

struct StructuredGrid {
  std::string path;  // the file it was read from ("" for generated grids)
  std::vector<StructuredBlock> blocks;
};

}  // namespace gridlight
