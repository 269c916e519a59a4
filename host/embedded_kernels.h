#pragma once
// Kernel sources embedded at build time (cmake/embed_kernels.cmake).
#include <string>
#include <vector>

namespace gridlight {
struct EmbeddedKernel {
  std::string name;    // file stem, e.g. "face_setup"
  std::string source;  // includes expanded, #line directives kept
};
const std::vector<EmbeddedKernel>& embedded_kernels();
}  // namespace gridlight
