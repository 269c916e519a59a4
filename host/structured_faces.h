#pragma once
// Face source of a structured (curvilinear, Plot3D-style) block: its faces
// come from kernels/structured_faces.cl, one work-item per face slot, kinds
// from iblank (SPEC 2); walls name its imin..kmax surfaces (SPEC 3).
#include <string>

#include "host/face_source.h"
#include "gridlight/dataset.h"

namespace gridlight {

class StructuredSource : public FaceSource {
 public:
  // `origin` (the file) and `number` (the global block number) name the
  // block in messages. Throws InputError for a block without cells.
  StructuredSource(const StructuredBlock& block, std::string origin, size_t number);
  std::string kind() const override { return "structured"; }
  NodeSpan nodes() const override;
  uint64_t face_slots() const override;
  void build_faces(ClQueue& q, DeviceBuffer<GlFace>& faces, const FacePlacement& at) const override;
  void mark_wall(const WallSpec& wall, const std::string& key, uint32_t wall_index, GlFace* faces) const override;
  void check_wall(const WallSpec&, const std::string&) const override {}
  // Parts are slabs of cell layers along k (kernels/shared/structured.h).
  uint32_t layers() const override { return uint32_t(block_.nk - 1); }
  std::pair<uint64_t, uint64_t> part_nodes(uint32_t l0, uint32_t l1) const override;
  std::vector<SlotRun> part_runs(uint32_t l0, uint32_t l1) const override;
  void build_part(ClQueue& q, DeviceBuffer<GlFace>& faces, const FacePlacement& at, uint32_t l0,
                  uint32_t l1) const override;
  void mark_wall_part(const WallSpec& wall, const std::string& key, uint32_t wall_index, GlFace* faces, uint32_t l0,
                      uint32_t l1) const override;

 private:
  const StructuredBlock& block_;
};

}  // namespace gridlight
