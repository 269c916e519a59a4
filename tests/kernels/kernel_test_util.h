#pragma once
// Shared by the kernel tests: one OpenCL runtime per test binary, and image
// comparisons over all RGBA channels.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "host/cl_runtime.h"
#include "host/renderer.h"
#include "io/image_io.h"
#include "reference/reference_renderer.h"

namespace gridlight::test {

inline ClRuntime& runtime() {
  static ClRuntime rt;
  return rt;
}

inline double image_rmse(const Image& a, const Image& b) {
  double s = 0;
  const size_t n = std::min(a.rgba.size(), b.rgba.size());
  for (size_t i = 0; i < n; ++i) s += std::pow(double(a.rgba[i]) - double(b.rgba[i]), 2);
  return std::sqrt(s / double(std::max<size_t>(1, n)));
}

inline double image_max_abs(const Image& a, const Image& b) {
  double m = 0;
  const size_t n = std::min(a.rgba.size(), b.rgba.size());
  for (size_t i = 0; i < n; ++i) m = std::max(m, std::fabs(double(a.rgba[i]) - double(b.rgba[i])));
  return m;
}

inline double mean_alpha(const Image& a) {
  double s = 0;
  for (size_t p = 3; p < a.rgba.size(); p += 4) s += a.rgba[p];
  return s / double(std::max<size_t>(1, a.rgba.size() / 4));
}

// One scene through the kernels and through the host reference.
struct VersusReference {
  Image kernel, reference;
  double rmse = 0, max_abs = 0;
};

inline VersusReference versus_reference(const Scene& s, const SceneData& d,
                                        reference::ReferenceStats* stats = nullptr) {
  VersusReference v;
  v.kernel = render_scene(runtime(), s, d).image;
  v.reference = reference::render_reference(s, d.grid, d.scalar, stats);
  v.rmse = image_rmse(v.kernel, v.reference);
  v.max_abs = image_max_abs(v.kernel, v.reference);
  return v;
}

// The float tolerance of the kernels against the reference: RMSE <= 1e-5 and
// max abs <= 1e-3 per channel.
inline void expect_reference_tolerance(const VersusReference& v) {
  EXPECT_LE(v.rmse, 1e-5);
  EXPECT_LE(v.max_abs, 1e-3);
}

}  // namespace gridlight::test
