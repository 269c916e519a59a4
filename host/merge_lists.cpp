#include "host/merge_lists.h"

#include <algorithm>
#include <utility>

#include "host/scan.h"
#include "host/shared_types.h"

namespace gridlight {

template <class Real>
void MergedLists<Real>::set_view(size_t samples, int spp_side, const std::string& geometry) {
  kept_ = false;
  const std::string options = composite_options(q_.info(), spp_side, geometry);
  if (options != options_) {
    merge_ = composite_ = cl::Kernel();
    options_ = options;
  }
  if (samples != samples_) {
    counts_ = offsets_ = next_counts_ = next_offsets_ = DeviceBuffer<uint32_t>();
    shade_ = next_shade_ = DeviceBuffer<Real>();
    store_ = next_store_ = DeviceBuffer<uint8_t>();  // same-sized views keep them (grown, never shrunk)
    samples_ = samples;
  }
  empty_ = true;
  total_ = 0;
}

// To at least `bytes`; when it must grow, by half again as much (up to
// the budget), so that a frame whose lists grow batch by batch reallocates
// a few times, not once per batch.
template <class Real>
void MergedLists<Real>::grow(DeviceBuffer<uint8_t>& store, uint64_t bytes) {
  bytes = std::max<uint64_t>(bytes, KeptLists<Real>::hit_bytes());
  if (store.size() >= bytes) return;
  store.grow(q_, size_t(std::max(bytes, std::min(list_budget(q_.info()), bytes + bytes / 2))),
             "merged intersection lists");
}

template <class Real>
void MergedLists<Real>::clear(uint64_t expected_hits) {
  kept_ = false;
  empty_ = true;
  total_ = 0;
  if (counts_.size() != samples_) {
    counts_ = DeviceBuffer<uint32_t>(q_, samples_, "merged list lengths");
    offsets_ = DeviceBuffer<uint32_t>(q_, samples_, "merged list offsets");
    next_counts_ = DeviceBuffer<uint32_t>(q_, samples_, "merged list lengths");
    next_offsets_ = DeviceBuffer<uint32_t>(q_, samples_, "merged list offsets");
    shade_ = DeviceBuffer<Real>(q_, samples_, "merged lists' wall shades");
    next_shade_ = DeviceBuffer<Real>(q_, samples_, "merged lists' wall shades");
  }
  counts_.fill(q_, 0, "merged list lengths");
  offsets_.fill(q_, 0, "merged list offsets");
  // Both stores are kept from frame to frame (grown, never shrunk while the
  // view lasts; sized at once for the frame before's lists): fresh pages
  // cost their clearing.
  const uint64_t hit = KeptLists<Real>::hit_bytes();
  const uint64_t want = lists_fit(q_.info(), expected_hits, hit) ? expected_hits * hit : 0;
  grow(store_, want);
  grow(next_store_, want);
}

template <class Real>
void MergedLists<Real>::add(KeptLists<Real>& batch, const std::vector<cl_uint2>& runs, const TileInputs& in) {
  if (!add_counts_()) add_counts_ = q_.runtime().kernel("merge_lists", "add_counts", options_);
  if (!merge_()) merge_ = q_.runtime().kernel("merge_lists", "merge_batch", options_);
  set_args(add_counts_, "add_counts", counts_, batch.sample_counts(), next_counts_, cl_ulong(samples_));
  run_1d(q_, add_counts_, samples_, 64, "add_counts");
  exclusive_scan(q_, next_counts_, next_offsets_, samples_);
  const uint64_t total = scan_total(q_, next_counts_, next_offsets_, samples_, "merged list lengths");
  const uint64_t hit = KeptLists<Real>::hit_bytes();
  // total < total_: the scan wrapped past 2^32.
  if (total < total_ || !lists_fit(q_.info(), total, hit))
    throw lists_too_large(q_.info(), "the merged intersection lists of a render in batches", total, hit);
  grow(next_store_, total * hit);
  std::vector<cl_uint2> r = runs;
  if (r.empty()) r.push_back({{0, 0}});
  DeviceBuffer<cl_uint2> runs_buf(q_, r, "batch face runs", CL_MEM_READ_ONLY);
  set_args(merge_, "merge_batch", store_, offsets_, counts_, shade_, batch.store(), batch.sample_offsets(),
           batch.sample_counts(), runs_buf, cl_int(r.size()), in.frame, Real(in.t_center), Real(in.pix_per_unit),
           *in.faces, *in.nodes, next_store_, next_offsets_, next_shade_);
  run_1d(q_, merge_, size_t(in.frame.width) * size_t(in.frame.height), 64, "merge_batch");
  q_.finish("merge_batch");
  std::swap(counts_, next_counts_);
  std::swap(offsets_, next_offsets_);
  std::swap(store_, next_store_);
  std::swap(shade_, next_shade_);
  total_ = total;
  empty_ = false;
}

template <class Real>
uint64_t MergedLists<Real>::nonempty_samples() const {
  if (empty_) return 0;
  const std::vector<uint32_t> c = counts_.download(q_, "merged list lengths");
  return uint64_t(std::count_if(c.begin(), c.end(), [](uint32_t n) { return n > 0; }));
}

template <class Real>
void MergedLists<Real>::composite(const TileInputs& in) {
  if (!composite_()) composite_ = q_.runtime().kernel("composite", "composite_lists", options_ + " -DGL_KNOWN_SHADE");
  KeptLists<Real>::run_composite(q_, composite_, store_, offsets_, counts_, in, shade_);
}

template class MergedLists<float>;
template class MergedLists<double>;

}  // namespace gridlight
