#include "host/transform.h"

#include <stdexcept>

namespace gridlight {

template <class Real>
void NodeTransform<Real>::upload_parts(const std::vector<NodePart>& parts, const double centre[3]) {
  uint64_t total = 0;
  for (const NodePart& p : parts) total += p.count;
  const size_t values = 4 * size_t(total);
  // Grown, never shrunk: batches upload into one buffer (fresh pages cost
  // their clearing), written through a map (no host copy on a CPU device).
  nodes_.grow(q_, values, "node positions");
  count_ = uint32_t(total);
  fresh_ = true;
  if (values == 0) return;
  q_.runtime().count_enqueue("clEnqueueMapBuffer", "node positions");
  cl_int err = CL_SUCCESS;
  Real* in = static_cast<Real*>(q_.queue().enqueueMapBuffer(nodes_.buffer(), CL_TRUE, CL_MAP_WRITE_INVALIDATE_REGION, 0,
                                                            values * sizeof(Real), nullptr, nullptr, &err));
  cl_check(err, "clEnqueueMapBuffer", "node positions");
  size_t at = 0;
  for (const NodePart& p : parts) {
    const NodeSpan n = p.source->nodes();
    for (size_t i = size_t(p.first); i < size_t(p.first + p.count); ++i, at += 4) {
      in[at] = Real(n.x[i] - centre[0]);
      in[at + 1] = Real(n.y[i] - centre[1]);
      in[at + 2] = Real(n.z[i] - centre[2]);
      in[at + 3] = Real(p.scalar[i]);
    }
  }
  cl_check(q_.queue().enqueueUnmapMemObject(nodes_.buffer(), in), "clEnqueueUnmapMemObject", "node positions");
  q_.finish("node positions");
}

template <class Real>
void NodeTransform<Real>::set_geometry(const std::string& geometry_options) {
  if (kernel_() && geometry_options == geometry_) return;
  geometry_ = geometry_options;
  kernel_ = q_.runtime().kernel("transform", "transform_nodes", geometry_);
}

template <class Real>
void NodeTransform<Real>::run(const GlViewOf<Real>& view) {
  if (!fresh_) throw std::logic_error("NodeTransform::run: the nodes are already transformed (upload_parts first)");
  fresh_ = false;
  // in and out the same buffer: each work-item reads its node, then writes it
  set_args(kernel_, "transform_nodes", nodes_, nodes_, cl_uint(count_), view);
  run_1d(q_, kernel_, count_, 0, "transform_nodes");
  q_.finish("transform_nodes");
}

template class NodeTransform<float>;
template class NodeTransform<double>;

}  // namespace gridlight
