#pragma once
// The view transform (kernels/transform.cl): node positions, stored once
// relative to a centre near the data (double on the host, then the kernels'
// real type), to image-plane or camera coordinates per view.
#include <string>
#include <vector>

#include "host/cl_runtime.h"
#include "host/face_source.h"
#include "host/view.h"

namespace gridlight {

// Nodes [first, first + count) of a block (block-local), with its scalar
// (one value per node of the block).
struct NodePart {
  const FaceSource* source = nullptr;
  const double* scalar = nullptr;
  uint64_t first = 0, count = 0;
};

template <class Real>
class NodeTransform {
 public:
  explicit NodeTransform(ClQueue& q) : q_(q) {}
  // (x - centre, y - centre, z - centre, scalar) per node of the parts, one
  // after another (every block, or a batch's parts); the buffer only grows,
  // so batches after the largest allocate nothing.
  void upload_parts(const std::vector<NodePart>& parts, const double centre[3]);
  // -DGL_PERSPECTIVE and/or -DGL_DOUBLE.
  void set_geometry(const std::string& geometry_options);
  // Transforms the uploaded nodes in place (one buffer: 4 reals per node, not
  // 8), so each run needs an upload_parts before it (a logic_error if not).
  void run(const GlViewOf<Real>& view);
  const DeviceBuffer<Real>& nodes() const { return nodes_; }

 private:
  ClQueue& q_;
  std::string geometry_;
  cl::Kernel kernel_;
  DeviceBuffer<Real> nodes_;
  uint32_t count_ = 0;
  bool fresh_ = false;  // uploaded since the last run
};

}  // namespace gridlight
