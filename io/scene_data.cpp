#include "gridlight/dataset.h"

#include "gridlight/error.h"
#include "io/geometry_reader.h"
#include "io/readers.h"

namespace gridlight {

SceneData load_scene_data(const Scene& scene) {
  SceneData out;
  for (size_t e = 0; e < scene.data.size(); ++e) {
    const DataSource& src = scene.data[e];
    const std::string key = scene.data_is_list ? "data." + std::to_string(e) : std::string("data");
    ReadResult r = read_data_entry(src, key);
    for (auto& w : r.warnings) out.warnings.push_back(std::move(w));
    if (out.scalar_name.empty()) out.scalar_name = r.scalar_name;
    if (e == 0) out.scalar_names = std::move(r.scalar_names);
    for (auto& b : r.blocks) out.blocks.push_back(std::move(b));
    out.path = out.path.empty() ? src.grid : out.path + ", " + src.grid;
  }
  for (size_t g = 0; g < scene.geometry.size(); ++g) {
    try {
      out.geometry.push_back(read_geometry(scene.geometry[g]));
    } catch (const InputError& e) {
      throw InputError("geometry." + std::to_string(g) + ".file: " + e.what());
    }
  }
  return out;
}

}  // namespace gridlight
