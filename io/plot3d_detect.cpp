// Plot3D layout detection (SPEC 2): which candidate layouts a file and a
// format hint allow, and which one of them the file is read with.
//
// Choosing a layout. Every candidate gets a score (how far its reading of the
// file got before something did not add up) and a trust level (2: its
// Fortran header record markers agree; 1: a multi-block count and dimensions
// all plausible; 0: neither). An exact fit beats everything. Otherwise the
// more trusted reading wins, then a fit leaving trailing bytes (fewer than one
// value per node: accepted with a warning; fewer such bytes first), then the
// failure that got furthest, whose problem is the error. Ties go to the first
// candidate in this fixed order, and a second exact fit is reported as an
// "ambiguous" warning. The order, outermost first:
//   solution files: plain Q, then OVERFLOW Q (Fortran only), then function
//           layouts (only function layouts for *.f / *.fun or "function");
//   binary: Fortran records before raw, little- before big-endian,
//           multi-block before single-block, float32 before float64,
//           no iblank before iblank;
//   ASCII:  multi-block before single-block, no iblank before iblank.
// iblank values are checked too (each within +-2^20, not all 0): that is what
// tells an iblank layout from garbage after a file without one.
// A 2D layout is tried only to explain a file no 3D layout fits; it is then
// refused with a message saying so.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>

#include "gridlight/error.h"
#include "io/plot3d_detail.h"

namespace gridlight::plot3d_detail {
namespace {

bool allowed(int hint, bool value) { return hint < 0 || (hint != 0) == value; }

}  // namespace

bool looks_like_text(std::string_view bytes, int64_t* bad_at) {
  for (size_t i = 0; i < bytes.size(); ++i) {
    const unsigned char c = bytes[i];
    if (!(c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f' || (c >= 0x20 && c < 0x7f))) {
      *bad_at = int64_t(i);
      return false;
    }
  }
  return true;
}

Tokens tokenize(const std::string& name, std::string_view text) {
  Tokens t;
  const int64_t max_values = std::max<int64_t>(int64_t(1) << 24, 16 * int64_t(text.size()));
  size_t i = 0;
  int64_t line = 1;
  std::string buf;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (std::isspace(static_cast<unsigned char>(c)) || c == ',') {
      ++i;
      continue;
    }
    const size_t start = i;
    while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i])) && text[i] != ',') ++i;
    buf.assign(text, start, i - start);
    auto not_a_number = [&]() {
      std::string shown(text.substr(start, std::min<size_t>(i - start, 32)));
      throw InputError(name + ": line " + std::to_string(line) + ": '" + shown + "' is not a number (at byte " +
                       std::to_string(start) + ")");
    };
    // A Fortran repeat count: 3*0.0 is three zeros (list-directed output).
    int64_t repeat = 1;
    const size_t star = buf.find('*');
    if (star != std::string::npos) {
      const auto rc = std::from_chars(buf.data(), buf.data() + star, repeat);
      if (rc.ec != std::errc() || rc.ptr != buf.data() + star || star == 0 || repeat < 1 || star + 1 == buf.size())
        not_a_number();
      buf.erase(0, star + 1);
      // Repeats may not make more numbers than a file of this size could
      // plausibly hold (a damaged count would ask for gigabytes).
      if (repeat > max_values - int64_t(t.values.size()))
        throw InputError(name + ": line " + std::to_string(line) + ": repeat count " + std::to_string(repeat) +
                         " makes more than " + std::to_string(max_values) + " numbers (at byte " +
                         std::to_string(start) + ")");
    }
    // Fortran writes 1.5D+03; from_chars takes neither D nor a leading +.
    for (char& ch : buf)
      if (ch == 'd' || ch == 'D') ch = 'e';
    const char* first = buf.data();
    if (*first == '+') ++first;
    double v = 0;
    const auto res = std::from_chars(first, buf.data() + buf.size(), v);
    if (res.ec != std::errc() || res.ptr != buf.data() + buf.size() || first == buf.data() + buf.size())
      not_a_number();
    t.values.insert(t.values.end(), size_t(repeat), v);
    t.offsets.insert(t.offsets.end(), size_t(repeat), int64_t(start));
  }
  return t;
}

std::string hint_text(const Plot3DFormatHint& h, bool solution) {
  std::string s;
  auto add = [&](int v, const char* yes, const char* no) {
    if (v < 0) return;
    if (!s.empty()) s += ",";
    s += v ? yes : no;
  };
  add(h.ascii, "ascii", "binary");
  add(h.fortran_records, "fortran", "raw");
  add(h.big_endian, "big", "little");
  add(h.multi_block, "multi", "single");
  add(h.double_precision, "float64", "float32");
  if (h.record_marker > 0) add(1, h.record_marker == 8 ? "marker8" : "marker4", "");
  if (!solution) add(h.iblank, "iblank", "no-iblank");
  if (solution) add(h.function_file, "function", "q");
  return s.empty() ? "auto" : s;
}

bool join_subrecords(std::string_view bytes, std::string* out) {
  const auto* b = reinterpret_cast<const uint8_t*>(bytes.data());
  const int64_t n = int64_t(bytes.size());
  for (const bool big : {false, true}) {
    auto i32 = [&](int64_t at) {
      uint32_t v = 0;
      for (int k = 0; k < 4; ++k) v = (v << 8) | b[at + (big ? k : 3 - k)];
      return int64_t(int32_t(v));
    };
    auto put8 = [&](std::string& s, uint64_t v) {
      for (int k = 0; k < 8; ++k) s.push_back(char((v >> (8 * (big ? 7 - k : k))) & 0xff));
    };
    std::string joined;
    bool split = false, ok = true;
    int64_t pos = 0;
    while (ok && pos < n) {
      std::string record;
      bool first = true, more = true;
      while (more) {
        if (pos + 4 > n) { ok = false; break; }
        const int64_t lead = i32(pos), len = lead < 0 ? -lead : lead;
        if (len > n - pos - 8) { ok = false; break; }
        const int64_t trail = i32(pos + 4 + len);
        // |trail| == len; trail < 0 exactly when a subrecord came before.
        if ((trail < 0 ? -trail : trail) != len || (trail < 0) == first) {
          ok = false;
          break;
        }
        record.append(bytes, size_t(pos + 4), size_t(len));
        pos += len + 8;
        more = lead < 0;
        split = split || more;
        first = false;
      }
      if (!ok) break;
      put8(joined, record.size());
      joined += record;
      put8(joined, record.size());
    }
    if (ok && split) {
      *out = std::move(joined);
      return true;
    }
  }
  return false;
}

std::vector<Candidate> enumerate(const Plot3DFormatHint& h, bool ascii, const std::vector<Kind>& kinds) {
  std::vector<Candidate> out;
  for (int dim : {3, 2}) {
    for (Kind kind : kinds) {
      if (dim == 2 && kind == Kind::Overflow) continue;
      for (int fortran : {1, 8, 0}) {  // 1: 4-byte markers, 8: 8-byte markers
        if (ascii && fortran) continue;
        if (!ascii && !allowed(h.fortran_records, fortran != 0)) continue;
        if (fortran && h.record_marker > 0 && h.record_marker != (fortran == 8 ? 8 : 4)) continue;
        if (kind == Kind::Overflow && !fortran) continue;
        for (int big : {0, 1}) {
          if (ascii && big) continue;
          if (!ascii && !allowed(h.big_endian, big)) continue;
          for (int multi : {1, 0}) {
            if (!allowed(h.multi_block, multi)) continue;
            for (int dbl : {0, 1}) {
              if (ascii && dbl) continue;
              if (!ascii && !allowed(h.double_precision, dbl)) continue;
              for (int ib : {0, 1}) {
                if (ib && kind != Kind::Grid) continue;
                if (kind == Kind::Grid && !allowed(h.iblank, ib)) continue;
                Candidate c;
                c.kind = kind;
                c.dim = dim;
                c.layout.ascii = ascii;
                c.layout.fortran_records = fortran != 0;
                c.layout.record_marker = fortran == 8 ? 8 : 4;
                c.layout.big_endian = big;
                c.layout.multi_block = multi;
                c.layout.double_precision = dbl;
                c.layout.iblank = ib;
                out.push_back(c);
              }
            }
          }
        }
      }
    }
  }
  return out;
}

// An exact fit beats everything. Otherwise the more trusted header wins (a
// raw reading of a damaged Fortran file can fit by chance with a few trailing
// bytes), then a fit with fewer trailing bytes, then the failure that got
// furthest.
std::tuple<int, int, int64_t> rank(const Plan& p) {
  if (p.score == kFitsExact) return {3, 1, 0};
  if (p.score == kFitsTrailing) return {p.trust, 1, -p.trailing};
  return {p.trust, 0, p.score};
}

Detection detect(const std::string& name, std::string_view bytes, const Plot3DFormatHint& hint,
                 const std::vector<Kind>& kinds, const char* what, Tokens* tokens_storage) {
  const bool solution = std::string(what) != "grid";
  if (bytes.empty()) throw InputError(name + ": file is empty");
  int64_t bad_at = 0;
  const bool text = looks_like_text(bytes, &bad_at);
  bool ascii = text;
  if (hint.ascii == 1 && !text) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", unsigned(static_cast<unsigned char>(bytes[size_t(bad_at)])));
    throw InputError(name + ": format says ascii, but byte " + std::to_string(bad_at) + " is " + hex +
                     ", not text");
  }
  // Pinning a binary-only property (fortran, raw, big, little, float32,
  // float64) says the file is binary.
  const bool binary_pinned =
      hint.fortran_records >= 0 || hint.big_endian >= 0 || hint.double_precision >= 0 || hint.record_marker > 0;
  if (hint.ascii == 0 || (hint.ascii < 0 && binary_pinned)) ascii = false;

  Source base;
  base.bytes = reinterpret_cast<const uint8_t*>(bytes.data());
  base.nbytes = int64_t(bytes.size());
  if (ascii) {
    *tokens_storage = tokenize(name, bytes);
    base.tokens = tokens_storage;
    if (tokens_storage->values.empty()) throw InputError(name + ": text file holds no numbers");
  }

  // gfortran subrecords (records over 2 GiB, or a smaller
  // -fmax-subrecord-length): read the records joined, with 8-byte markers.
  bool joined = false;
  if (!ascii && hint.fortran_records != 0 && join_subrecords(bytes, &tokens_storage->joined)) {
    base.bytes = reinterpret_cast<const uint8_t*>(tokens_storage->joined.data());
    base.nbytes = int64_t(tokens_storage->joined.size());
    joined = true;
  }
  Plot3DFormatHint candidate_hint = hint;
  if (joined) candidate_hint.record_marker = -1;  // joined records carry 8-byte markers
  std::vector<Candidate> cands = enumerate(candidate_hint, ascii, kinds);
  if (joined) {
    std::vector<Candidate> fortran8;
    for (Candidate c : cands)
      if (c.layout.fortran_records && c.layout.record_marker == 8) {
        c.layout.subrecords = true;
        fortran8.push_back(c);
      }
    cands = std::move(fortran8);
  }
  Detection best3, best2;
  bool have3 = false, have2 = false;
  // The 3D layout the file is nearest to being cut off from: truncated, and
  // short by a few values (at most 8, or 1% of the size its header asks for;
  // SPEC 2).
  Plan near_cut;
  int64_t near_short = -1;
  std::string ambiguous;
  for (const Candidate& c : cands) {
    Source src = base;
    src.big_endian = c.layout.big_endian;
    src.double_precision = c.layout.double_precision;
    Plan p = plan_layout(src, c);
    Detection& best = c.dim == 3 ? best3 : best2;
    bool& have = c.dim == 3 ? have3 : have2;
    if (c.dim == 3 && have && p.score == kFitsExact && best.plan.score == kFitsExact && ambiguous.empty())
      ambiguous = c.layout.describe();
    if (c.dim == 3 && p.score == kTruncated && p.claimed_end > src.size()) {
      const int64_t shortfall = p.claimed_end - src.size();
      const int64_t few = std::max<int64_t>(p.claimed_end / 100, 8 * src.real_units());
      if (shortfall <= few && (near_short < 0 || shortfall < near_short)) {
        near_short = shortfall;
        near_cut = p;
      }
    }
    const bool better = !have || rank(p) > rank(best.plan);
    if (better) {
      best.plan = std::move(p);
      best.src = src;
      have = true;
    }
  }

  const std::string hint_note =
      hint_text(hint, solution) == "auto" ? "" : " allowed by format '" + hint_text(hint, solution) + "'";
  if (have3 && best3.plan.score >= kFitsTrailing) {
    const Plan& p = best3.plan;
    if (!ambiguous.empty())
      best3.warnings.push_back(name + ": layout is ambiguous: read as " + p.cand.layout.describe() +
                               ", but it also fits " + ambiguous + " (set the format to choose)");
    if (p.score == kFitsTrailing)
      best3.warnings.push_back(name + ": ignored " + std::to_string(p.trailing) + " trailing " +
                               best3.src.unit_name() + " after the last block (at byte " +
                               std::to_string(best3.src.byte_offset(p.end)) + "), fewer than one value per node");
    return best3;
  }
  // A 2D reading explains the file only if its header is as trustworthy as
  // that of the best 3D failure (a raw reading of a damaged Fortran file can
  // fit a 2D layout by chance).
  if (have2 && best2.plan.score >= kFitsTrailing && (!have3 || best2.plan.trust >= best3.plan.trust)) {
    const Plan& p = best2.plan;
    throw InputError(name + ": a 2D " + what + " (" + std::to_string(p.blocks.size()) + " block" +
                     (p.blocks.size() == 1 ? "" : "s") + ", block 0 is " + dims_text(p.blocks[0].n, 2) +
                     " nodes; read as " + p.cand.layout.describe() + "): gridlight needs 3D grids");
  }
  const bool near_is_best = near_short >= 0 && have3 && best3.plan.cand.layout.describe() == near_cut.cand.layout.describe() &&
                            best3.plan.cand.kind == near_cut.cand.kind;
  if (near_short >= 0 && !near_is_best) {
    // No layout fits, and one with another section (iblank, a block, a
    // variable) is a few values short: say the file looks truncated.
    const Plot3DLayout& L = near_cut.cand.layout;
    const char* unit = ascii ? "numbers" : "bytes";
    std::string kind = solution ? (near_cut.cand.kind == Kind::Function ? "function file" : "Q file") : "grid";
    std::string what_layout = std::string(L.multi_block ? "multi-block " : "single-block ") + kind +
                              (!solution && L.iblank ? " with iblank" : "");
    std::string advice;
    if (!solution && L.iblank && hint.iblank < 0) advice = "; if it has no iblank, say data.format=no-iblank";
    throw InputError(name + ": " + std::to_string(near_short) + " " + unit + " short of a " + what_layout +
                     " (expected " + std::to_string(near_cut.claimed_end) + ", found " + std::to_string(base.size()) +
                     "): the file looks truncated; read as " + L.describe() + advice);
  }
  if (!have3 || best3.plan.score == kImplausible) {
    if (!ascii && hint.ascii < 0 && !binary_pinned) {
      // Text with a few stray bytes is a damaged ASCII file, not binary.
      int64_t printable = 0;
      for (char ch : bytes) {
        const unsigned char u = static_cast<unsigned char>(ch);
        printable += (u >= 0x20 && u < 0x7f) || u == '\n' || u == '\r' || u == '\t';
      }
      if (printable >= int64_t(bytes.size()) - int64_t(bytes.size()) / 100) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", unsigned(static_cast<unsigned char>(bytes[size_t(bad_at)])));
        throw InputError(name + ": looks like an ASCII Plot3D file, but byte " + std::to_string(bad_at) + " is " +
                         hex + ", not text");
      }
    }
    if (ascii)
      throw InputError(name + ": not a Plot3D " + what + " file: its " + std::to_string(base.size()) +
                       " numbers fit no ASCII layout" + hint_note);
    throw InputError(name + ": not a Plot3D " + what + " file: its " + std::to_string(base.size()) +
                     " bytes fit no layout" + hint_note +
                     " (Fortran records or raw, either byte order, single- or multi-block, float32 or float64" +
                     (solution ? "" : ", with or without iblank") + ")");
  }
  throw InputError(name + ": " + best3.plan.problem + "; read as " + best3.plan.cand.layout.describe() +
                   (near_is_best ? "; " + std::to_string(near_short) + (ascii ? " numbers" : " bytes") +
                                       " short of the size its header asks for (expected " +
                                       std::to_string(near_cut.claimed_end) + ", found " +
                                       std::to_string(base.size()) + ")"
                                 : ""));
}

}  // namespace gridlight::plot3d_detail
