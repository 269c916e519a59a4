#include "host/two_phase.h"

#include <algorithm>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

#include "host/scan.h"
#include "host/shared_types.h"

namespace gridlight {

uint64_t list_budget(const DeviceInfo& info) { return std::min<uint64_t>(info.max_alloc, info.global_mem / 2); }

bool lists_fit(const DeviceInfo& info, uint64_t hits, uint64_t hit_bytes) {
  return hits <= 0xffffffffull && hits * hit_bytes <= list_budget(info);
}

DeviceError lists_too_large(const DeviceInfo& info, const std::string& what, uint64_t hits, uint64_t hit_bytes) {
  std::ostringstream m;
  m << std::fixed << std::setprecision(1) << "too little device memory for " << what << ": " << hits
    << " crossings take " << double(hits * hit_bytes) / (1024 * 1024) << " MiB, more than the "
    << double(list_budget(info)) / (1024 * 1024) << " MiB they may take on " << info.name
    << " (a smaller image or fewer samples per pixel fit)";
  return DeviceError(m.str());
}

std::string composite_options(const DeviceInfo& info, int spp_side, const std::string& geometry_options) {
  return "-DGL_SPP_SIDE=" + std::to_string(spp_side) + geometry_options + serial_work_groups_option(info);
}

template <class Real>
uint64_t KeptLists<Real>::hit_bytes() {
  return std::is_same<Real, double>::value ? sizeof(GlHitD) : sizeof(GlHitF);
}

template <class Real>
void KeptLists<Real>::set_view(size_t samples, int spp_side, const std::string& geometry) {
  kept_ = false;
  const std::string options = composite_options(q_.info(), spp_side, geometry);
  if (options != options_) {
    composite_ = cl::Kernel();
    options_ = options;
  }
  store_ = DeviceBuffer<uint8_t>();
  if (samples != samples_) {
    counts_ = DeviceBuffer<uint32_t>();
    offsets_ = DeviceBuffer<uint32_t>();
    samples_ = samples;
  }
}

template <class Real>
void KeptLists<Real>::prepare() {
  if (counts_.size() == samples_ && samples_ > 0) return;
  counts_ = DeviceBuffer<uint32_t>(q_, samples_, "sample list lengths");
  offsets_ = DeviceBuffer<uint32_t>(q_, samples_, "sample list offsets");
}

template <class Real>
bool KeptLists<Real>::allocate(uint64_t intersections) {
  kept_ = false;
  const uint64_t bytes = intersections * hit_bytes();
  if (!lists_fit(q_.info(), intersections, hit_bytes())) return false;
  exclusive_scan(q_, counts_, offsets_, samples_);
  // The store is sized from the tile pass's crossing count, its offsets come
  // from the per-sample lengths: one count taken twice. Were they to differ
  // (a kernel bug), the store pass would write past the store.
  const uint64_t listed = scan_total(q_, counts_, offsets_, samples_, "sample list lengths");
  if (listed != intersections)
    throw std::logic_error("two-phase lists: the per-sample list lengths add up to " + std::to_string(listed) +
                           " crossings, the tile pass counted " + std::to_string(intersections) +
                           "; the lists are not stored");
  // Grown, never shrunk while the view lasts: a render in batches stores
  // every batch's lists in it, and fresh pages cost their clearing.
  store_.grow(q_, size_t(std::max<uint64_t>(bytes, 1)), "kept intersection lists");
  return true;
}

template <class Real>
bool KeptLists<Real>::allocate_store(uint64_t hits) {
  kept_ = false;
  hits = std::max<uint64_t>(hits, 1);
  if (!lists_fit(q_.info(), hits, hit_bytes())) return false;
  store_.grow(q_, size_t(hits * hit_bytes()), "kept intersection lists");
  if (cursor_.size() != 2) cursor_ = DeviceBuffer<uint32_t>(q_, 2, "list store cursor");
  cursor_.upload(q_, {0u, uint32_t(hits)}, "list store cursor");
  return true;
}

template <class Real>
uint64_t KeptLists<Real>::store_taken() {
  return cursor_.download(q_, "list store cursor")[0];
}

template <class Real>
void KeptLists<Real>::composite(const TileInputs& in) {
  if (!composite_()) composite_ = q_.runtime().kernel("composite", "composite_lists", options_);
  if (no_shade_.size() == 0) no_shade_ = DeviceBuffer<Real>(q_, 1, "unused shade");
  run_composite(q_, composite_, store_, offsets_, counts_, in, no_shade_);
}

template <class Real>
void KeptLists<Real>::run_composite(ClQueue& q, cl::Kernel& kernel, const DeviceBuffer<uint8_t>& store,
                                    const DeviceBuffer<uint32_t>& offsets, const DeviceBuffer<uint32_t>& counts,
                                    const TileInputs& in, const DeviceBuffer<Real>& shade) {
  const char* kn = "composite_lists";
  set_args(kernel, kn, store, offsets, counts, in.frame, Real(in.t_center), Real(in.pix_per_unit), *in.faces,
           *in.nodes, in.tf->color(), in.tf->opacity(), *in.wall_colors, in.image->rgba, in.image->z, in.image->n,
           in.tf->knots(), in.tf->knot_grid(), shade);
  run_1d(q, kernel, size_t(in.image->width) * size_t(in.image->height), 64, kn);
  q.finish(kn);
}

template class KeptLists<float>;
template class KeptLists<double>;

}  // namespace gridlight
