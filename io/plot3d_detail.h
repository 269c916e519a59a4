#pragma once
// Internals of the Plot3D reader, shared by io/plot3d_*.cpp only; nothing
// outside io/ includes this header (the public API is io/plot3d_reader.h).
//
// Loading is split in three steps: read the whole file into memory (or take
// a caller's buffer), plan (for every candidate layout, walk the header and
// records and check every size against the file size without allocating
// anything: plot3d_layout.cpp; choosing among the plans: plot3d_detect.cpp),
// build (allocate and fill the blocks of the one plan chosen:
// plot3d_reader.cpp).
//
// Blocks and nodes in messages are numbered from 0, like the scene file's
// "block" keys and node ranges.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "io/plot3d_reader.h"

namespace gridlight::plot3d_detail {

// A header value above this (a block count, a dimension of an untrusted raw
// single-block header) is taken as a sign of a wrong layout, not a real size.
constexpr int64_t kMaxPlausibleCount = int64_t(1) << 24;
// iblank holds 0, 1, small negative donor-block numbers or small codes.
constexpr int64_t kMaxPlausibleIblank = int64_t(1) << 20;

// Candidate scores: higher is more plausible.
enum Score : int {
  kImplausible = 0,     // the first values make no sense for this layout
  kHeaderMarker = 5,    // header record markers disagree with the block count
  kHeaderTooLarge = 10, // the header (block count + dimensions) runs past the end
  kTruncatedFar = 15,   // the file holds under 1/16 of what the header claims
  kBadDims = 20,        // a dimension is zero, negative or not a whole number
  kOverflow = 30,       // sizes overflow 64-bit arithmetic
  kDataMarker = 40,     // a data record marker disagrees with the layout
  kEndMarker = 42,      // a record end marker disagrees with its start marker
  kBadContent = 45,     // values impossible for the layout (iblank, OVERFLOW nq)
  kTruncated = 50,      // the file ends inside a block
  kTrailing = 55,       // too many bytes after the last block
  kFitsTrailing = 60,   // fits, with a few trailing bytes
  kFitsExact = 70,      // fits exactly
};

enum class Kind { Grid, Q, Overflow, Function };

struct Candidate {
  Plot3DLayout layout;
  Kind kind = Kind::Grid;
  int dim = 3;  // 3, or 2 for the layouts tried only to refuse a 2D file
};

// Numbers of an ASCII file, with where each one starts; and, for a binary
// file of Fortran subrecords, the file rewritten as whole records with
// 8-byte markers (what the walk and the build read instead).
struct Tokens {
  std::vector<double> values;
  std::vector<int64_t> offsets;
  std::string joined;
};

// A binary file of Fortran records in which some record is split into
// gfortran subrecords (4-byte markers; a negative leading marker: another
// subrecord follows; a negative trailing one: one came before): the same
// records whole, each framed by 8-byte markers in the file's byte order.
// False (and *out untouched) when the file is not such a file.
bool join_subrecords(std::string_view bytes, std::string* out);

// Values addressed by position: a byte offset in a binary file, a token index
// in an ASCII one.
struct Source {
  const uint8_t* bytes = nullptr;
  int64_t nbytes = 0;
  const Tokens* tokens = nullptr;  // ASCII when set
  bool big_endian = false;
  bool double_precision = false;

  int64_t size() const { return tokens ? int64_t(tokens->values.size()) : nbytes; }
  int64_t real_units() const { return tokens ? 1 : (double_precision ? 8 : 4); }
  int64_t int_units() const { return tokens ? 1 : 4; }
  const char* unit_name() const { return tokens ? "numbers" : "bytes"; }
  bool has(int64_t pos, int64_t len) const {
    return pos >= 0 && len >= 0 && pos <= size() && len <= size() - pos;
  }
  uint64_t load(int64_t pos, int n) const {
    uint64_t v = 0;
    for (int b = 0; b < n; ++b) {
      const uint64_t byte = bytes[pos + (big_endian ? b : n - 1 - b)];
      v = (v << 8) | byte;
    }
    return v;
  }
  // Caller has checked has(pos, int_units()). ASCII: false when the token is
  // not a whole number in int32 range.
  bool integer(int64_t pos, int64_t* out) const {
    if (tokens) {
      const double v = tokens->values[size_t(pos)];
      if (!(v == std::floor(v)) || v < -2147483648.0 || v > 2147483647.0) return false;
      *out = int64_t(v);
      return true;
    }
    *out = int32_t(uint32_t(load(pos, 4)));
    return true;
  }
  double real(int64_t pos) const {
    if (tokens) return tokens->values[size_t(pos)];
    if (double_precision) {
      const uint64_t u = load(pos, 8);
      double d;
      std::memcpy(&d, &u, 8);
      return d;
    }
    const uint32_t u = uint32_t(load(pos, 4));
    float f;
    std::memcpy(&f, &u, 4);
    return f;
  }
  // n reals from pos on into out, converted (binary: in parallel for large
  // counts); false when one of them is NaN or infinite. Caller has checked
  // has(pos, n * real_units()).
  bool reals(int64_t pos, int64_t n, double* out) const;
  // The value at an integer's position as a number for messages: the token
  // (ASCII), or its 4 bytes read as a float32 (binary), so that a real read as
  // an integer shows as the real it is. Never reads past the integer's bytes.
  double integer_as_number(int64_t pos) const {
    if (tokens) return tokens->values[size_t(pos)];
    const uint32_t u = uint32_t(load(pos, 4));
    float f;
    std::memcpy(&f, &u, 4);
    return f;
  }
  int64_t byte_offset(int64_t pos) const {
    if (!tokens) return pos;
    return pos < size() ? tokens->offsets[size_t(pos)] : nbytes;
  }
};

struct BlockPlan {
  int64_t n[3] = {1, 1, 1};
  int64_t nodes = 0;
  int64_t nvar = 0;        // reals per node in the data (grid: coordinates)
  int64_t dims_pos = 0;    // where its dimensions are in the header
  int64_t fs_pos = -1;     // freestream values (Q), -1 if none
  int64_t data_pos = 0;    // first real of the data
  int64_t iblank_pos = -1; // first iblank, -1 if none
};

struct Plan {
  Candidate cand;
  int score = kImplausible;
  // How self-consistent the header is: 2 its Fortran record markers agree,
  // 1 a multi-block count and dimensions all plausible, 0 neither. A more
  // trusted header's failure outranks those of other layouts.
  int trust = 0;
  std::string problem;  // why it does not fit (score < kFitsTrailing)
  std::vector<BlockPlan> blocks;
  int64_t end = 0;       // position after the last block
  int64_t trailing = 0;  // units after the last block
  int64_t total_nodes = 0;
  int64_t claimed_end = -1;  // the size the header asks for, in units (-1: header not read)
};

// The plan chosen for a file, the source it reads (pointing into the
// caller's bytes and tokens, which must outlive it) and its warnings.
struct Detection {
  Plan plan;
  Source src;
  std::vector<std::string> warnings;
};

// --- plot3d_layout.cpp --------------------------------------------------------

// Walk one candidate layout over the file; allocate nothing. The plan's score
// says how far the walk got, its problem why it stopped.
Plan plan_layout(const Source& src, const Candidate& c);

// Message pieces: "40x32x32", " (at byte 12)", "block 3: ", "node (i,j,k)".
std::string dims_text(const int64_t* n, int dim);
std::string at_byte(const Source& src, int64_t pos);
std::string block_prefix(int64_t b);
std::string node_text(const BlockPlan& bp, int64_t n);

std::string lower(std::string s);
bool ends_with(const std::string& s, const std::string& suffix);

// --- plot3d_detect.cpp --------------------------------------------------------

// True when every byte is printable ASCII or whitespace; else the first other
// byte's offset in *bad_at.
bool looks_like_text(std::string_view bytes, int64_t* bad_at);
// The numbers of an ASCII file; `name` (the path) is for messages.
Tokens tokenize(const std::string& name, std::string_view text);
// The hint as a format string ("auto" when it pins nothing).
std::string hint_text(const Plot3DFormatHint& h, bool solution);
// Candidates in the documented order.
std::vector<Candidate> enumerate(const Plot3DFormatHint& h, bool ascii, const std::vector<Kind>& kinds);
// Larger is better; see plot3d_detect.cpp.
std::tuple<int, int, int64_t> rank(const Plan& p);

// Score every candidate; return the chosen fit or throw the best-explained
// problem. `name` (the path) prefixes messages, `what` is "grid" or
// "solution"; ASCII tokens (or joined subrecords) are kept in *tokens_storage.
Detection detect(const std::string& name, std::string_view bytes, const Plot3DFormatHint& hint,
                 const std::vector<Kind>& kinds, const char* what, Tokens* tokens_storage);

}  // namespace gridlight::plot3d_detail
