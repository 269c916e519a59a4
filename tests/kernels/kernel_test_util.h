#pragma once
// Shared by the kernel tests: one OpenCL runtime per test binary, and image
// comparisons over all RGBA channels.
#include <algorithm>
#include <cmath>

#include "host/cl_runtime.h"
#include "io/image_io.h"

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

}  // namespace gridlight::test
