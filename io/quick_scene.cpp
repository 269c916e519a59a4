// The quick path's scene (gridlight render GRID [SOLUTION] -o out.png).
#include <algorithm>
#include <cmath>

#include "gridlight/dataset.h"
#include "gridlight/error.h"
#include "io/colormap_presets.h"

namespace gridlight {
namespace {

double round4(double u) { return std::round(u * 1e4) / 1e4; }

}  // namespace

std::vector<double> live_scalar_values(const SceneData& data) {
  std::vector<double> v;
  for (const DataBlock& b : data.blocks) {
    const StructuredBlock* s = std::get_if<StructuredBlock>(&b.geometry);
    for (size_t n = 0; n < b.scalar.size(); ++n)
      if ((!s || s->live(int64_t(n))) && std::isfinite(b.scalar[n])) v.push_back(b.scalar[n]);
  }
  return v;
}

TransferFunctionSpec default_transfer_function(const SceneData& data, const std::string& colormap) {
  TransferFunctionSpec tf;
  const ColormapPreset* preset = find_colormap_preset(colormap);
  if (!preset) throw InputError("colour map '" + colormap + "' is not one gridlight ships (see the manual, docs/scene.md)");
  tf.preset = preset->name;
  tf.color = preset->points;
  std::vector<double> v = live_scalar_values(data);
  if (v.empty()) return tf;  // the renderer says why nothing shows
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const double min = *lo, max = *hi;
  if (!(max > min)) {
    tf.opacity = {{0, 0.05}, {1, 0.05}};
    return tf;
  }
  auto quantile = [&](double p) {
    const size_t k = std::min(v.size() - 1, size_t(p * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return round4((v[k] - min) / (max - min));
  };
  const double q50 = quantile(0.5), q75 = quantile(0.75), q90 = quantile(0.9), q99 = quantile(0.99);
  tf.opacity = {{0, 0}, {q50, 0.02}, {q75, 0.05}, {q90, 0.12}, {q99, 0.3}, {1, 0.5}};
  return tf;
}

Scene quick_scene(const QuickScene& request, SceneData* data) {
  if (request.files.empty() || request.files.size() > 2)
    throw InputError("the quick path takes a grid file and, for Plot3D, its solution file");
  Scene s;
  DataSource d;
  d.grid = request.files[0];
  if (request.files.size() == 2) d.solution = request.files[1];
  d.format = request.format;
  d.scalar = request.scalar;
  s.data.push_back(d);
  *data = load_scene_data(s);
  s.data[0].scalar = data->scalar_name;  // said explicitly, for editing
  s.transfer_function = default_transfer_function(*data, request.colormap);
  return s;
}

}  // namespace gridlight
