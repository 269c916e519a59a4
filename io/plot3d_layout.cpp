// Plot3D layouts (SPEC 2): the layout and format-hint types, and the walk of
// one candidate layout over a file (plan_layout), which checks every size
// against the file size and allocates nothing. Choosing among the candidates
// is plot3d_detect.cpp's job.
#include <algorithm>
#include <cctype>
#include <sstream>
#include <vector>

#include "gridlight/error.h"
#include "io/parallel.h"
#include "io/plot3d_detail.h"

namespace gridlight {
namespace plot3d_detail {
namespace {

bool mul64(int64_t a, int64_t b, int64_t* out) { return !__builtin_mul_overflow(a, b, out); }
bool add64(int64_t a, int64_t b, int64_t* out) { return !__builtin_add_overflow(a, b, out); }

// One walk of a candidate layout over the file. Each step returns false when
// the layout stops fitting; the plan then holds the score and the problem,
// and whatever the earlier steps found (its trust in particular, which ranks
// the failure).
class LayoutWalk {
 public:
  LayoutWalk(const Source& src, const Candidate& c)
      : src_(src),
        c_(c),
        L_(c.layout),
        F_(c.layout.fortran_records && !src.tokens),
        ri_(src.int_units()),
        rr_(src.real_units()),
        units_(src.unit_name()),
        per_block_(c.dim + (c.kind == Kind::Function ? 1 : 0)),
        M_(c.layout.record_marker == 8 ? 8 : 4) {
    p_.cand = c;
  }

  Plan run() {
    read_block_count() && locate_dims_header() && read_dims() && read_overflow_header() &&
        compute_block_sizes() && walk_blocks() && classify_trailing() && check_iblank();
    return std::move(p_);
  }

 private:
  bool fail(int score, std::string msg) {
    p_.score = score;
    p_.problem = std::move(msg);
    return false;
  }
  int64_t marker(int64_t pos) const {
    return M_ == 8 ? int64_t(src_.load(pos, 8)) : int64_t(int32_t(uint32_t(src_.load(pos, 4))));
  }

  bool read_block_count();
  bool locate_dims_header();
  std::string header_too_large(int64_t needed_end) const;
  bool read_dims();
  bool read_overflow_header();
  bool compute_block_sizes();
  bool walk_blocks();
  bool read_record(int64_t b, int64_t expected, bool at_least, int64_t* body_pos, int64_t* body_len,
                   const char* what);
  bool truncated_data(int64_t b, int64_t data_start);
  bool classify_trailing();
  bool check_iblank();

  const Source& src_;
  const Candidate& c_;
  const Plot3DLayout& L_;
  const bool F_;  // Fortran record markers (binary only)
  const int64_t ri_, rr_;  // units per integer, per real
  const char* const units_;
  const int per_block_;  // header integers per block: dimensions (and nvar)
  const int64_t M_;      // bytes of a record marker (Fortran)
  Plan p_;

  int64_t pos_ = 0;   // the walk's position in the file
  int64_t nb_ = 1;    // block count
  int64_t body_ = 0;  // first dimension in the header
  int64_t nq_ = 0;    // OVERFLOW variables per node
  std::vector<int64_t> block_len_;  // data units of each block
  int truncated_score_ = kTruncated;
};

// The block count: its own 4-byte record in a Fortran file, the first
// integer in a raw or ASCII one; 1 for single-block layouts.
bool LayoutWalk::read_block_count() {
  if (!L_.multi_block) return true;
  if (F_) {
    if (!src_.has(0, 4 + 2 * M_) || marker(0) != 4 || marker(4 + M_) != 4)
      return fail(kImplausible, "no 4-byte block-count record");
    src_.integer(M_, &nb_);
    pos_ = 4 + 2 * M_;
  } else {
    if (!src_.has(0, ri_) || !src_.integer(0, &nb_)) return fail(kImplausible, "no block count");
    pos_ = ri_;
  }
  if (nb_ < 1 || nb_ > kMaxPlausibleCount)
    return fail(kImplausible, "block count " + std::to_string(nb_) + " is implausible");
  return true;
}

std::string LayoutWalk::header_too_large(int64_t needed_end) const {
  return "header says " + std::to_string(nb_) + " blocks, whose dimensions end at " +
         (src_.tokens ? "number " : "byte ") + std::to_string(needed_end) + ", past the end of the file (" +
         std::to_string(src_.size()) + " " + units_ + ")" + at_byte(src_, pos_);
}

// The dimensions header (and nq, nqc of an OVERFLOW file): in the file, and
// in a Fortran file framed by record markers that agree with the block count.
bool LayoutWalk::locate_dims_header() {
  const int64_t header_ints = nb_ * per_block_ + (c_.kind == Kind::Overflow ? 2 : 0);
  const int64_t header_len = header_ints * ri_;
  const int64_t header_bytes = header_ints * 4;
  const int too_large = L_.multi_block ? kHeaderTooLarge : kImplausible;
  if (F_) {
    const int bad_marker = L_.multi_block ? kHeaderMarker : kImplausible;
    if (!src_.has(pos_, M_)) return fail(too_large, header_too_large(pos_ + header_bytes + 2 * M_));
    const int64_t m = marker(pos_);
    if (m != header_bytes)
      return fail(bad_marker, "header says " + std::to_string(nb_) + " blocks (" + std::to_string(header_bytes) +
                                  " bytes of dimensions), but the dimension record marker says " +
                                  std::to_string(m) + " bytes" + at_byte(src_, pos_));
    if (!src_.has(pos_ + M_, header_bytes + M_))
      return fail(too_large, header_too_large(pos_ + header_bytes + 2 * M_));
    if (marker(pos_ + M_ + header_bytes) != header_bytes)
      return fail(bad_marker, "dimension record end marker says " +
                                  std::to_string(marker(pos_ + M_ + header_bytes)) + ", expected " +
                                  std::to_string(header_bytes) + at_byte(src_, pos_ + M_ + header_bytes));
    body_ = pos_ + M_;
    pos_ += header_bytes + 2 * M_;
    p_.trust = 2;
  } else {
    if (!src_.has(pos_, header_len)) return fail(too_large, header_too_large(pos_ + header_len));
    body_ = pos_;
    pos_ += header_len;
  }
  return true;
}

// Dimensions of every block (and a function file's nvar): whole and positive.
bool LayoutWalk::read_dims() {
  // A raw single-block header is three arbitrary numbers: only plausible
  // values make it a candidate at all.
  const bool header_checked = F_ || L_.multi_block;
  static const char* const kAxis[] = {"ni", "nj", "nk", "nvar"};
  p_.blocks.resize(size_t(nb_));
  for (int64_t b = 0; b < nb_; ++b) {
    BlockPlan& bp = p_.blocks[size_t(b)];
    bp.dims_pos = body_ + b * per_block_ * ri_;
    for (int d = 0; d < per_block_; ++d) {
      const int64_t at = bp.dims_pos + d * ri_;
      int64_t v = 0;
      const bool whole = src_.integer(at, &v);
      const char* what = d < c_.dim ? kAxis[d] : "nvar";
      if (!whole) {
        if (!header_checked) return fail(kImplausible, "dimension is not a whole number");
        return fail(kBadDims, block_prefix(b) + what + " = " + std::to_string(src_.integer_as_number(at)) +
                                  " is not a whole number" + at_byte(src_, at));
      }
      if (v < 1 || (!header_checked && v > kMaxPlausibleCount)) {
        if (!header_checked) return fail(kImplausible, "dimension " + std::to_string(v) + " is implausible");
        return fail(kBadDims, block_prefix(b) + "dimension " + what + " = " + std::to_string(v) +
                                  " is not positive" + at_byte(src_, at));
      }
      if (d < c_.dim)
        bp.n[d] = v;
      else
        bp.nvar = v;
    }
  }
  if (L_.multi_block) {
    bool plausible = true;
    for (const BlockPlan& bp : p_.blocks)
      for (int d = 0; d < c_.dim; ++d) plausible = plausible && bp.n[d] <= kMaxPlausibleCount;
    if (plausible) p_.trust = std::max(p_.trust, 1);
  }
  return true;
}

// OVERFLOW: nq and nqc after the dimensions; gridlight needs the five Q
// variables among the nq.
bool LayoutWalk::read_overflow_header() {
  if (c_.kind != Kind::Overflow) return true;
  const int64_t at = body_ + nb_ * per_block_ * ri_;
  int64_t nqc = 0;
  src_.integer(at, &nq_);
  src_.integer(at + ri_, &nqc);
  if (nq_ < 1 || nqc < 0 || nqc > nq_)
    return fail(kBadDims, "OVERFLOW header says nq = " + std::to_string(nq_) + ", nqc = " + std::to_string(nqc) +
                              at_byte(src_, at));
  if (nq_ < 5)
    return fail(kBadContent, "OVERFLOW Q file has nq = " + std::to_string(nq_) +
                                 " variables per node; gridlight needs at least 5" + at_byte(src_, at));
  return true;
}

// Sizes, overflow-safe, before anything is compared with the file.
bool LayoutWalk::compute_block_sizes() {
  block_len_.resize(size_t(nb_));
  int64_t claimed_end = pos_;  // at least; an OVERFLOW freestream record may be longer
  for (int64_t b = 0; b < nb_; ++b) {
    BlockPlan& bp = p_.blocks[size_t(b)];
    switch (c_.kind) {
      case Kind::Grid: bp.nvar = c_.dim; break;
      case Kind::Q: bp.nvar = c_.dim == 3 ? 5 : 4; break;
      case Kind::Overflow: bp.nvar = nq_; break;
      case Kind::Function: break;  // from the header
    }
    const int64_t ib_units = (c_.kind == Kind::Grid && L_.iblank) ? ri_ : 0;
    int64_t nodes = 0, nj_nk = 0, per_node = 0, len = 0, total = 0;
    if (!mul64(bp.n[1], bp.n[2], &nj_nk) || !mul64(bp.n[0], nj_nk, &nodes) || !mul64(bp.nvar, rr_, &per_node) ||
        !add64(per_node, ib_units, &per_node) || !mul64(nodes, per_node, &len) ||
        !add64(p_.total_nodes, nodes, &total))
      return fail(kOverflow, block_prefix(b) + "header says " + dims_text(bp.n, c_.dim) +
                                 " nodes, a size that overflows 64-bit arithmetic" + at_byte(src_, bp.dims_pos));
    bp.nodes = nodes;
    block_len_[size_t(b)] = len;
    p_.total_nodes = total;
    const int64_t framing =
        (F_ ? 2 * M_ : 0) + (c_.kind == Kind::Q || c_.kind == Kind::Overflow ? 4 * rr_ + (F_ ? 2 * M_ : 0) : 0);
    if (!add64(claimed_end, len, &claimed_end) || !add64(claimed_end, framing, &claimed_end))
      return fail(kOverflow, "header says " + std::to_string(nb_) +
                                 " blocks whose total size overflows 64-bit arithmetic" + at_byte(src_, body_));
  }
  // A file far shorter than its header claims is more likely read with the
  // wrong layout than cut off.
  truncated_score_ = claimed_end / 16 > src_.size() ? kTruncatedFar : kTruncated;
  p_.claimed_end = claimed_end;
  return true;
}

// Block b's data ends the file early: say how many of its nodes are there.
bool LayoutWalk::truncated_data(int64_t b, int64_t data_start) {
  const BlockPlan& bp = p_.blocks[size_t(b)];
  const int64_t per_node = block_len_[size_t(b)] / bp.nodes;
  const int64_t avail = std::max<int64_t>(0, src_.size() - data_start);
  return fail(truncated_score_, block_prefix(b) + "truncated: header says " + dims_text(bp.n, c_.dim) + " = " +
                                   std::to_string(bp.nodes) + " nodes, file holds " +
                                   std::to_string(std::min(bp.nodes, avail / per_node)) + at_byte(src_, data_start));
}

// A Fortran record of block b at the walk's position, `expected` bytes long
// (at least that many when at_least); on success the walk moves past it.
// body_len is null for the data record, whose truncation counts nodes.
bool LayoutWalk::read_record(int64_t b, int64_t expected, bool at_least, int64_t* body_pos, int64_t* body_len,
                             const char* what) {
  if (!src_.has(pos_, M_))
    return fail(truncated_score_, block_prefix(b) + "truncated: file ends before its " + what + " record" +
                                     at_byte(src_, pos_));
  const int64_t m = marker(pos_);
  if (at_least ? m < expected : m != expected)
    return fail(kDataMarker, block_prefix(b) + what + " record marker says " + std::to_string(m) +
                                 " bytes, layout needs " + (at_least ? "at least " : "") + std::to_string(expected) +
                                 at_byte(src_, pos_));
  if (!src_.has(pos_ + M_, m)) {
    if (body_len == nullptr) return truncated_data(b, pos_ + M_);
    return fail(truncated_score_, block_prefix(b) + "truncated: file ends inside its " + what + " record" +
                                     at_byte(src_, pos_ + M_));
  }
  if (!src_.has(pos_ + M_ + m, M_))
    return fail(truncated_score_, block_prefix(b) + "truncated: file ends before the end marker of its " + what +
                                     " record" + at_byte(src_, pos_ + M_ + m));
  if (marker(pos_ + M_ + m) != m)
    return fail(kEndMarker, block_prefix(b) + what + " record end marker says " +
                                std::to_string(marker(pos_ + M_ + m)) + ", its start marker " + std::to_string(m) +
                                at_byte(src_, pos_ + M_ + m));
  *body_pos = pos_ + M_;
  if (body_len) *body_len = m;
  pos_ += m + 2 * M_;
  return true;
}

// Each block's freestream values (Q) and data, in records or back to back.
bool LayoutWalk::walk_blocks() {
  for (int64_t b = 0; b < nb_; ++b) {
    BlockPlan& bp = p_.blocks[size_t(b)];
    const int64_t len = block_len_[size_t(b)];
    if (c_.kind == Kind::Q || c_.kind == Kind::Overflow) {
      const int64_t fs_len = 4 * rr_;
      if (F_) {
        int64_t got_len = 0;
        if (!read_record(b, fs_len, c_.kind == Kind::Overflow, &bp.fs_pos, &got_len, "freestream")) return false;
      } else {
        if (!src_.has(pos_, fs_len))
          return fail(truncated_score_, block_prefix(b) + "truncated: file ends inside its freestream values" +
                                           at_byte(src_, pos_));
        bp.fs_pos = pos_;
        pos_ += fs_len;
      }
    }
    if (F_) {
      if (!read_record(b, len, false, &bp.data_pos, nullptr, "data")) return false;
    } else {
      if (!src_.has(pos_, len)) return truncated_data(b, pos_);
      bp.data_pos = pos_;
      pos_ += len;
    }
    if (c_.kind == Kind::Grid && L_.iblank) bp.iblank_pos = bp.data_pos + bp.nodes * c_.dim * rr_;
  }
  return true;
}

// After the last block: nothing (an exact fit), fewer units than one value
// per node and at most 1% of the file (a fit with trailing bytes), or more
// (no fit: SPEC 2).
bool LayoutWalk::classify_trailing() {
  p_.end = pos_;
  p_.trailing = src_.size() - pos_;
  if (p_.trailing == 0) {
    p_.score = kFitsExact;
    return true;
  }
  // total_nodes * rr is at most the file size here, so it cannot overflow.
  const int64_t one_per_node = p_.total_nodes * rr_;
  if (p_.trailing >= one_per_node)
    return fail(kTrailing, std::to_string(p_.trailing) + " trailing " + units_ +
                               " after the last block, at least one value per node (" +
                               std::to_string(one_per_node) + " " + units_ +
                               "): a misdetected layout or a damaged file" + at_byte(src_, pos_));
  if (p_.trailing > src_.size() / 100)
    return fail(kTrailing, std::to_string(p_.trailing) + " trailing " + units_ + " after the last block, over 1% of the "
                               "file's " + std::to_string(src_.size()) + ": a misdetected layout or a damaged file" +
                               at_byte(src_, pos_));
  p_.score = kFitsTrailing;
  return true;
}

// iblank is the only content that can tell a layout apart: a float read as
// an int is huge, and an all-zero iblank blanks the whole grid.
bool LayoutWalk::check_iblank() {
  if (!(c_.kind == Kind::Grid && L_.iblank)) return true;
  bool any_live = false;
  for (int64_t b = 0; b < nb_; ++b) {
    const BlockPlan& bp = p_.blocks[size_t(b)];
    for (int64_t n = 0; n < bp.nodes; ++n) {
      const int64_t at = bp.iblank_pos + n * ri_;
      int64_t v = 0;
      if (!src_.integer(at, &v) || v < -kMaxPlausibleIblank || v > kMaxPlausibleIblank)
        return fail(kBadContent, block_prefix(b) + node_text(bp, n) + ": iblank " +
                                     std::to_string(src_.integer_as_number(at)) +
                                     " is not a plausible iblank value" + at_byte(src_, at));
      any_live = any_live || v != 0;
    }
  }
  if (!any_live)
    return fail(kBadContent, "every iblank value is 0 (every node blanked)" + at_byte(src_, p_.blocks[0].iblank_pos));
  return true;
}

}  // namespace

Plan plan_layout(const Source& src, const Candidate& c) { return LayoutWalk(src, c).run(); }

std::string dims_text(const int64_t* n, int dim) {
  std::string s = std::to_string(n[0]);
  for (int d = 1; d < dim; ++d) s += "x" + std::to_string(n[d]);
  return s;
}

std::string at_byte(const Source& src, int64_t pos) {
  return " (at byte " + std::to_string(src.byte_offset(pos)) + ")";
}

std::string block_prefix(int64_t b) { return "block " + std::to_string(b) + ": "; }

std::string node_text(const BlockPlan& bp, int64_t n) {
  const int64_t i = n % bp.n[0], j = (n / bp.n[0]) % bp.n[1], k = n / (bp.n[0] * bp.n[1]);
  return "node (" + std::to_string(i) + "," + std::to_string(j) + "," + std::to_string(k) + ")";
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

namespace {

// Binary reals [a, b) of the run at p into out; false when one is not finite.
// The exponent test, not std::isfinite, so that the loops vectorize.
template <class U, class F>
bool convert_run(const uint8_t* p, int64_t a, int64_t b, bool swap, double* out) {
  constexpr int kMant = sizeof(U) == 4 ? 23 : 52;
  constexpr U kExp = sizeof(U) == 4 ? U(0xff) : U(0x7ff);
  U bad = 0;
  for (int64_t i = a; i < b; ++i) {
    U u;
    std::memcpy(&u, p + i * int64_t(sizeof(U)), sizeof(U));
    if (swap) {
      if constexpr (sizeof(U) == 4) u = __builtin_bswap32(u);
      else u = __builtin_bswap64(u);
    }
    bad |= U(((u >> kMant) & kExp) == kExp);
    F f;
    std::memcpy(&f, &u, sizeof(U));
    out[i] = double(f);
  }
  return bad == 0;
}

}  // namespace

bool Source::reals(int64_t pos, int64_t n, double* out) const {
  if (tokens) {
    bool ok = true;
    for (int64_t i = 0; i < n; ++i) {
      out[i] = tokens->values[size_t(pos + i)];
      ok = ok && std::isfinite(out[i]);
    }
    return ok;
  }
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  const bool swap = !big_endian;
#else
  const bool swap = big_endian;
#endif
  const uint8_t* p = bytes + pos;
  auto run = [&](int64_t a, int64_t b) {
    return double_precision ? convert_run<uint64_t, double>(p, a, b, swap, out)
                            : convert_run<uint32_t, float>(p, a, b, swap, out);
  };
  // Large runs on every core: the conversion, not the file, is the cost
  // once the file is in the page cache.
  const unsigned threads = io_threads();
  if (n < (int64_t(1) << 17) || threads == 1) return run(0, n);
  std::vector<char> ok(threads, 1);
  const int64_t step = (n + threads - 1) / threads;
  run_on_threads(threads, [&](unsigned t) { ok[t] = run(std::min(n, t * step), std::min(n, (t + 1) * step)); });
  return std::all_of(ok.begin(), ok.end(), [](char c) { return c != 0; });
}

}  // namespace plot3d_detail

// ---------------------------------------------------------------------------

std::string Plot3DLayout::describe() const {
  std::string s = ascii ? "ASCII" : "binary";
  if (!ascii) {
    s += fortran_records ? (subrecords ? ", Fortran records in subrecords"
                                       : record_marker == 8 ? ", Fortran records (8-byte markers)" : ", Fortran records")
                         : ", raw";
    s += big_endian ? ", big-endian" : ", little-endian";
  }
  s += multi_block ? ", multi-block" : ", single-block";
  if (!ascii) s += double_precision ? ", float64" : ", float32";
  if (iblank) s += ", iblank";
  return s;
}

Plot3DFormatHint Plot3DFormatHint::parse(const std::string& format) {
  using plot3d_detail::lower;
  Plot3DFormatHint h;
  std::vector<std::string> seen;
  std::string token;
  std::istringstream in(format);
  auto set = [&](int* field, int value, const std::string& tok) {
    if (*field >= 0 && *field != value)
      throw InputError("format '" + format + "': '" + tok + "' contradicts an earlier token");
    *field = value;
  };
  while (std::getline(in, token, ',')) {
    const size_t a = token.find_first_not_of(" \t");
    if (a == std::string::npos) continue;
    const size_t b = token.find_last_not_of(" \t");
    const std::string t = lower(token.substr(a, b - a + 1));
    if (t == "auto") continue;
    if (t == "ascii") set(&h.ascii, 1, t);
    else if (t == "binary") set(&h.ascii, 0, t);
    else if (t == "fortran") set(&h.fortran_records, 1, t);
    else if (t == "raw") set(&h.fortran_records, 0, t);
    else if (t == "big") set(&h.big_endian, 1, t);
    else if (t == "little") set(&h.big_endian, 0, t);
    else if (t == "multi") set(&h.multi_block, 1, t);
    else if (t == "single") set(&h.multi_block, 0, t);
    else if (t == "float64") set(&h.double_precision, 1, t);
    else if (t == "float32") set(&h.double_precision, 0, t);
    else if (t == "iblank") set(&h.iblank, 1, t);
    else if (t == "no-iblank") set(&h.iblank, 0, t);
    else if (t == "marker4") set(&h.record_marker, 4, t);
    else if (t == "marker8") set(&h.record_marker, 8, t);
    else if (t == "function") set(&h.function_file, 1, t);
    else if (t == "q") set(&h.function_file, 0, t);
    else
      throw InputError("format '" + format + "': unknown token '" + token.substr(a, b - a + 1) +
                       "' (expected auto or a comma-separated list of ascii|binary, fortran|raw, big|little, "
                       "multi|single, float32|float64, iblank|no-iblank, q|function)");
    seen.push_back(t);
  }
  if (h.ascii == 1) {
    for (const std::string& t : seen)
      if (t == "fortran" || t == "raw" || t == "big" || t == "little" || t == "float32" || t == "float64")
        throw InputError("format '" + format + "': '" + t + "' applies to binary files only, not ascii");
  }
  return h;
}

}  // namespace gridlight
