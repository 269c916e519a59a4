#include "host/scene_data.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/demo_dataset.h"
#include "io/error.h"
#include "io/plot3d_reader.h"
#include "io/scalars.h"

namespace gridlight {

SceneData load_scene_data(const Scene& scene) {
  SceneData out;
  for (size_t e = 0; e < scene.data.size(); ++e) {
    const DataSource& src = scene.data[e];
    const std::string key = scene.data_is_list ? "data." + std::to_string(e) : std::string("data");
    Plot3DFormatHint hint = Plot3DFormatHint::parse(src.format);
    Plot3DReadResult g;
    SolutionReadResult q;
    if (src.grid == kBuiltinDemo) {
      DemoDataset demo = make_demo_dataset();
      g.grid = std::move(demo.grid);
      q.solution = std::move(demo.solution);
    } else {
      g = read_plot3d_grid(src.grid, hint);
      if (src.solution.empty())
        throw InputError(key + ".solution: a Plot3D grid needs a Q or function file to give its scalar");
      q = read_plot3d_solution(src.solution, g.grid, hint);
    }
    for (auto& w : g.warnings) out.warnings.push_back(w);
    for (auto& w : q.warnings) out.warnings.push_back(w);
    const std::string name =
        !src.scalar.empty() ? src.scalar : (q.solution.is_function_file ? std::string("f0") : "density");
    if (out.scalar_name.empty()) out.scalar_name = name;
    for (size_t b = 0; b < g.grid.blocks.size(); ++b) {
      try {
        out.scalar.push_back(derive_scalar(q.solution, b, name, src.gamma));
      } catch (const InputError& err) {
        throw InputError(key + ".scalar: " + err.what());
      }
      out.grid.blocks.push_back(std::move(g.grid.blocks[b]));
    }
    out.grid.path = out.grid.path.empty() ? src.grid : out.grid.path + ", " + src.grid;
  }
  return out;
}

std::array<double, 6> live_bounds(const StructuredGrid& grid) {
  const double inf = std::numeric_limits<double>::infinity();
  std::array<double, 6> box = {inf, inf, inf, -inf, -inf, -inf};
  for (const StructuredBlock& b : grid.blocks)
    for (int64_t n = 0; n < b.node_count(); ++n) {
      if (!b.live(n)) continue;
      const double p[3] = {b.x[size_t(n)], b.y[size_t(n)], b.z[size_t(n)]};
      for (int a = 0; a < 3; ++a) {
        box[size_t(a)] = std::min(box[size_t(a)], p[a]);
        box[size_t(a) + 3] = std::max(box[size_t(a) + 3], p[a]);
      }
    }
  if (!(box[0] <= box[3])) throw InputError(grid.path + ": no live node (every node is blanked)");
  return box;
}

}  // namespace gridlight
