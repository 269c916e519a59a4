#pragma once
// Shared by the kernel tests: one OpenCL device per test binary, and image
// comparisons over all RGBA channels that refuse images of different sizes.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "gridlight/image.h"
#include "gridlight/renderer.h"
#include "host/cl_runtime.h"
#include "io/scene.h"
#include "reference/reference_renderer.h"

namespace gridlight::test {

inline Device& device() {
  static Device d;
  return d;
}
inline ClRuntime& runtime() { return device().runtime(); }
// A command queue for tests that drive kernels directly.
inline ClQueue& queue() {
  static ClQueue q(runtime());
  return q;
}

// Bit-identical images: RGBA, Z and N; says which channel differs.
inline ::testing::AssertionResult same_bits(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.rgba.empty() || a.rgba.size() != b.rgba.size() ||
      a.z.size() != b.z.size() || a.n.size() != b.n.size())
    return ::testing::AssertionFailure() << "sizes differ: " << a.width << "x" << a.height << " vs " << b.width << "x"
                                         << b.height;
  size_t differ = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) differ += std::memcmp(&a.rgba[i], &b.rgba[i], sizeof(float)) != 0;
  if (differ) return ::testing::AssertionFailure() << differ << " RGBA values differ";
  if (std::memcmp(a.z.data(), b.z.data(), a.z.size() * sizeof(float)) != 0)
    return ::testing::AssertionFailure() << "Z differs";
  if (std::memcmp(a.n.data(), b.n.data(), a.n.size() * sizeof(float)) != 0)
    return ::testing::AssertionFailure() << "N differs";
  return ::testing::AssertionSuccess();
}

// An ni x nj x nk block spanning the box, its nodes displaced by a smooth warp.
inline StructuredBlock box_block(int ni, int nj, int nk, double x0, double x1, double y0, double y1, double z0,
                                 double z1, double warp = 0) {
  StructuredBlock b;
  b.ni = ni;
  b.nj = nj;
  b.nk = nk;
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const double x = x0 + (x1 - x0) * i / (ni - 1), y = y0 + (y1 - y0) * j / (nj - 1),
                     z = z0 + (z1 - z0) * k / (nk - 1);
        b.x.push_back(x + warp * std::sin(1.3 * y + 0.7 * z));
        b.y.push_back(y + warp * std::sin(0.9 * x - 0.4 * z));
        b.z.push_back(z + warp * std::cos(0.8 * x + 1.1 * y));
      }
  return b;
}

// A transfer function unlike the demo's, for re-composite tests.
inline TransferFunctionSpec other_tf() {
  TransferFunctionSpec tf;
  tf.range_auto = false;
  tf.range = {0.2, 1.6};
  tf.color = {{0, 1, 0.2, 0}, {1, 0, 0.4, 1}};
  tf.opacity = {{0, 0.01}, {0.6, 0.3}, {1, 0.05}};
  return tf;
}

// True when both images have the same non-zero size and full RGBA data;
// otherwise records a test failure saying how they differ.
inline bool comparable(const Image& a, const Image& b) {
  const size_t na = size_t(std::max(a.width, 0)) * size_t(std::max(a.height, 0));
  const size_t nb = size_t(std::max(b.width, 0)) * size_t(std::max(b.height, 0));
  if (a.width != b.width || a.height != b.height || na == 0 || a.rgba.size() != 4 * na || b.rgba.size() != 4 * nb) {
    ADD_FAILURE() << "images cannot be compared: " << a.width << "x" << a.height << " (" << a.rgba.size()
                  << " RGBA values) against " << b.width << "x" << b.height << " (" << b.rgba.size() << ")";
    return false;
  }
  return true;
}

// RMSE and max abs over every RGBA channel; infinite (and a failure) when
// the images cannot be compared.
inline double image_rmse(const Image& a, const Image& b) {
  if (!comparable(a, b)) return std::numeric_limits<double>::infinity();
  double s = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) s += std::pow(double(a.rgba[i]) - double(b.rgba[i]), 2);
  return std::sqrt(s / double(a.rgba.size()));
}

inline double image_max_abs(const Image& a, const Image& b) {
  if (!comparable(a, b)) return std::numeric_limits<double>::infinity();
  double m = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) m = std::max(m, std::fabs(double(a.rgba[i]) - double(b.rgba[i])));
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
                                        reference::ReferenceStats* stats = nullptr,
                                        const RenderOptions& options = {}) {
  VersusReference v;
  v.kernel = render_scene(device(), s, d, options).image;
  v.reference = reference::render_reference(s, d, stats);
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

// Structured blocks with a scalar per node (test data without files).
inline SceneData structured_data(std::vector<StructuredBlock> blocks,
                                 const std::vector<std::vector<double>>& scalar) {
  SceneData d;
  for (size_t b = 0; b < blocks.size(); ++b) d.blocks.push_back({std::move(blocks[b]), scalar[b], "(test grid)"});
  d.path = "(test grid)";
  return d;
}

}  // namespace gridlight::test
