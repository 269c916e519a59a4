#include "host/geometry_faces.h"

#include <algorithm>

namespace gridlight {

GeometrySource::GeometrySource(const SurfaceMesh& mesh, uint32_t colour)
    : mesh_(mesh), colour_(colour), used_(mesh.x.size(), 0) {}

NodeSpan GeometrySource::nodes() const {
  NodeSpan s;
  s.x = mesh_.x.data();
  s.y = mesh_.y.data();
  s.z = mesh_.z.data();
  s.count = mesh_.x.size();
  s.used = used_.data();
  return s;
}

void GeometrySource::build_faces(ClQueue& q, DeviceBuffer<GlFace>& faces, const FacePlacement& at) const {
  std::vector<GlFace> out(static_cast<size_t>(face_slots()));
  for (size_t t = 0; t < out.size(); ++t) {
    uint32_t v[3] = {mesh_.triangles[3 * t], mesh_.triangles[3 * t + 1], mesh_.triangles[3 * t + 2]};
    std::rotate(v, std::min_element(v, v + 3), v + 3);  // the smallest node first, cyclic order kept
    GlFace& f = out[t];
    f.v[0] = at.node_first + v[0];
    f.v[1] = at.node_first + v[1];
    f.v[2] = at.node_first + v[2];
    f.v[3] = f.v[2];  // a triangle: the second half has no area
    f.meta = GL_META(at.block, GL_GEOMETRY_KIND(colour_));
  }
  faces.upload_at(q, out, at.face_first, "geometry faces");
}

}  // namespace gridlight
