// Plot3D reader tests: every shared file, values checked against bytes decoded
// here by hand, one generated bad file per error (each with its own message),
// write/read round trips and the derived scalars of SPEC 2.
#include "io/plot3d_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "gridlight/error.h"
#include "io/scalars.h"
#include "test_util.h"

namespace gridlight {
namespace {

#define SKIP_WITHOUT_SHARED()                                        \
  do {                                                               \
    if (!test::shared_available()) GTEST_SKIP() << "no shared data"; \
  } while (0)

std::string data(const std::string& name) { return test::shared_path("data/plot3d/" + name); }

// --- Hand decoding and encoding of bytes -----------------------------------

uint32_t be32(const std::string& b, size_t at) {
  return uint32_t(uint8_t(b[at])) << 24 | uint32_t(uint8_t(b[at + 1])) << 16 | uint32_t(uint8_t(b[at + 2])) << 8 |
         uint32_t(uint8_t(b[at + 3]));
}
float be_f32(const std::string& b, size_t at) {
  const uint32_t u = be32(b, at);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
uint64_t le64(const std::string& b, size_t at) {
  uint64_t u = 0;
  for (int i = 7; i >= 0; --i) u = (u << 8) | uint8_t(b[at + size_t(i)]);
  return u;
}
double le_f64(const std::string& b, size_t at) {
  const uint64_t u = le64(b, at);
  double d;
  std::memcpy(&d, &u, 8);
  return d;
}

std::string i32le(int32_t v) {
  std::string s;
  for (int i = 0; i < 4; ++i) s.push_back(char((uint32_t(v) >> (8 * i)) & 0xff));
  return s;
}
std::string f64le(double v) {
  uint64_t u;
  std::memcpy(&u, &v, 8);
  std::string s;
  for (int i = 0; i < 8; ++i) s.push_back(char((u >> (8 * i)) & 0xff));
  return s;
}
std::string record(const std::string& body) { return i32le(int32_t(body.size())) + body + i32le(int32_t(body.size())); }

using test::input_error_of;

std::string error_reading_grid(const std::string& path, const Plot3DFormatHint& hint = {}) {
  return input_error_of([&] { read_plot3d_grid(path, hint); });
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A small 2-block grid with known coordinates; `iblank` adds a pattern of
// blanked and overset nodes.
StructuredGrid make_grid(bool iblank) {
  StructuredGrid g;
  const int dims[2][3] = {{3, 4, 5}, {2, 3, 2}};
  for (int b = 0; b < 2; ++b) {
    StructuredBlock blk;
    blk.ni = dims[b][0];
    blk.nj = dims[b][1];
    blk.nk = dims[b][2];
    for (int k = 0; k < blk.nk; ++k)
      for (int j = 0; j < blk.nj; ++j)
        for (int i = 0; i < blk.ni; ++i) {
          blk.x.push_back(i * 0.1 + b + 1.0 / 3.0);
          blk.y.push_back(j * 0.25 - k * 1e-7);
          blk.z.push_back(k * 1.5 + i * j * 1e-3);
          if (iblank) blk.iblank.push_back((i + j + k) % 3 == 0 ? 0 : ((i + k) % 4 == 1 ? -2 : 1));
        }
    g.blocks.push_back(blk);
  }
  return g;
}

Solution make_q(const StructuredGrid& g) {
  Solution q;
  for (size_t b = 0; b < g.blocks.size(); ++b) {
    BlockVariables bv;
    bv.freestream = {0.8, 2.5, 1e6, double(b) + 0.125};
    const int64_t n = g.blocks[b].node_count();
    bv.vars.assign(5, std::vector<double>(size_t(n)));
    for (int64_t i = 0; i < n; ++i) {
      bv.vars[0][size_t(i)] = 1.0 + 0.01 * double(i);
      bv.vars[1][size_t(i)] = 0.5 - 0.003 * double(i);
      bv.vars[2][size_t(i)] = 0.1 * double(b);
      bv.vars[3][size_t(i)] = -0.2;
      bv.vars[4][size_t(i)] = 2.5 + 1e-3 * double(i);
    }
    q.blocks.push_back(bv);
  }
  return q;
}

// --- Format hints ----------------------------------------------------------

TEST(Plot3DFormatHint, AutoLeavesEverythingToDetection) {
  for (const char* s : {"auto", "", " auto "}) {
    const Plot3DFormatHint h = Plot3DFormatHint::parse(s);
    EXPECT_EQ(h.ascii, -1);
    EXPECT_EQ(h.fortran_records, -1);
    EXPECT_EQ(h.big_endian, -1);
    EXPECT_EQ(h.multi_block, -1);
    EXPECT_EQ(h.double_precision, -1);
    EXPECT_EQ(h.iblank, -1);
    EXPECT_EQ(h.function_file, -1);
  }
}

TEST(Plot3DFormatHint, TokensPinProperties) {
  const Plot3DFormatHint h = Plot3DFormatHint::parse("fortran,big,float32,multi,iblank");
  EXPECT_EQ(h.ascii, -1);
  EXPECT_EQ(h.fortran_records, 1);
  EXPECT_EQ(h.big_endian, 1);
  EXPECT_EQ(h.double_precision, 0);
  EXPECT_EQ(h.multi_block, 1);
  EXPECT_EQ(h.iblank, 1);
  const Plot3DFormatHint g = Plot3DFormatHint::parse("binary, raw, little, single, float64, no-iblank, function");
  EXPECT_EQ(g.ascii, 0);
  EXPECT_EQ(g.fortran_records, 0);
  EXPECT_EQ(g.big_endian, 0);
  EXPECT_EQ(g.multi_block, 0);
  EXPECT_EQ(g.double_precision, 1);
  EXPECT_EQ(g.iblank, 0);
  EXPECT_EQ(g.function_file, 1);
  EXPECT_EQ(Plot3DFormatHint::parse("ascii,q").function_file, 0);
}

TEST(Plot3DFormatHint, BadTokensAreErrors) {
  EXPECT_TRUE(contains(input_error_of([] { Plot3DFormatHint::parse("fortran,bigendian"); }),
                       "unknown token 'bigendian'"));
  EXPECT_TRUE(contains(input_error_of([] { Plot3DFormatHint::parse("big,little"); }), "'little' contradicts"));
  EXPECT_TRUE(contains(input_error_of([] { Plot3DFormatHint::parse("ascii,float64"); }), "binary files only"));
}

TEST(Plot3DLayout, DescribeNamesEveryProperty) {
  Plot3DLayout l;
  l.fortran_records = true;
  l.big_endian = true;
  l.multi_block = true;
  l.double_precision = true;
  l.iblank = true;
  EXPECT_EQ(l.describe(), "binary, Fortran records, big-endian, multi-block, float64, iblank");
  Plot3DLayout a;
  a.ascii = true;
  EXPECT_EQ(a.describe(), "ASCII, single-block");
}

// --- Shared files ----------------------------------------------------------

TEST(Plot3DShared, BluntfinGridLayoutDimsAndHandDecodedValues) {
  SKIP_WITHOUT_SHARED();
  const Plot3DReadResult r = read_plot3d_grid(data("bluntfinxyz.bin"));
  EXPECT_EQ(r.layout.describe(), "binary, raw, big-endian, single-block, float32");
  EXPECT_TRUE(r.warnings.empty());
  ASSERT_EQ(r.grid.blocks.size(), 1u);
  const StructuredBlock& b = r.grid.blocks[0];
  EXPECT_EQ(b.ni, 40);
  EXPECT_EQ(b.nj, 32);
  EXPECT_EQ(b.nk, 32);
  EXPECT_TRUE(b.iblank.empty());
  // Bytes: 12 header bytes, then x[0..N), y[0..N), z[0..N) as BE float32.
  const std::string bytes = test::read_file(data("bluntfinxyz.bin"));
  const size_t n = 40 * 32 * 32;
  EXPECT_EQ(be32(bytes, 0), 40u);
  EXPECT_EQ(be32(bytes, 16), 0xba318000u);  // x of node (1,0,0)
  EXPECT_EQ(b.x[1], double(be_f32(bytes, 16)));
  EXPECT_NEAR(b.x[1], -6.771087646484375e-4, 0);
  const size_t node = b.node_index(7, 20, 30);
  EXPECT_EQ(b.x[node], double(be_f32(bytes, 12 + 4 * node)));
  EXPECT_EQ(b.y[node], double(be_f32(bytes, 12 + 4 * (n + node))));
  EXPECT_EQ(b.z[node], double(be_f32(bytes, 12 + 4 * (2 * n + node))));
}

TEST(Plot3DShared, BluntfinQWarnsAboutTrailingBytes) {
  SKIP_WITHOUT_SHARED();
  const Plot3DReadResult g = read_plot3d_grid(data("bluntfinxyz.bin"));
  const SolutionReadResult r = read_plot3d_solution(data("bluntfinq.bin"), g.grid);
  EXPECT_EQ(r.layout.describe(), "binary, raw, big-endian, single-block, float32");
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_TRUE(contains(r.warnings[0], "484 trailing bytes")) << r.warnings[0];
  EXPECT_TRUE(contains(r.warnings[0], "at byte 819228")) << r.warnings[0];
  EXPECT_FALSE(r.solution.is_function_file);
  ASSERT_EQ(r.solution.blocks.size(), 1u);
  const BlockVariables& bv = r.solution.blocks[0];
  ASSERT_EQ(bv.vars.size(), 5u);
  // Freestream Mach at byte 12 is 0x403ccccd = 2.95f.
  const std::string bytes = test::read_file(data("bluntfinq.bin"));
  EXPECT_EQ(be32(bytes, 12), 0x403ccccdu);
  EXPECT_EQ(bv.freestream[0], double(2.95f));
  EXPECT_EQ(bv.freestream[2], 2.1e6);
  // Density of node 0 at byte 28: 0x400af1aa = 2.171f.
  EXPECT_EQ(be32(bytes, 28), 0x400af1aau);
  EXPECT_EQ(bv.vars[0][0], double(2.171f));
  const size_t n = 40960, node = 12345;
  for (size_t v = 0; v < 5; ++v) EXPECT_EQ(bv.vars[v][node], double(be_f32(bytes, 28 + 4 * (v * n + node))));
}

TEST(Plot3DShared, PostGridHasIblank) {
  SKIP_WITHOUT_SHARED();
  const Plot3DReadResult r = read_plot3d_grid(data("postxyz.bin"));
  EXPECT_EQ(r.layout.describe(), "binary, raw, big-endian, single-block, float32, iblank");
  ASSERT_EQ(r.grid.blocks.size(), 1u);
  const StructuredBlock& b = r.grid.blocks[0];
  EXPECT_EQ(b.ni, 38);
  EXPECT_EQ(b.nj, 76);
  EXPECT_EQ(b.nk, 38);
  ASSERT_EQ(b.iblank.size(), size_t(b.node_count()));
  int64_t ones = 0, minus_ones = 0, zeros = 0, other = 0;
  for (int32_t v : b.iblank) {
    if (v == 1) ++ones;
    else if (v == -1) ++minus_ones;
    else if (v == 0) ++zeros;
    else ++other;
  }
  EXPECT_EQ(ones, 105412);
  EXPECT_EQ(minus_ones, 4332);
  EXPECT_EQ(zeros, 0);
  EXPECT_EQ(other, 0);
  EXPECT_EQ(b.x[0], 0.5);  // 0x3f000000 at byte 12

  const SolutionReadResult q = read_plot3d_solution(data("postq.bin"), r.grid);
  EXPECT_EQ(q.layout.describe(), "binary, raw, big-endian, single-block, float32");
  EXPECT_TRUE(q.warnings.empty());
  EXPECT_EQ(q.solution.blocks[0].freestream[2], 1000.0);  // 0x447a0000
}

TEST(Plot3DShared, MultiBlockFortranAndRawReadTheSameBlocks) {
  SKIP_WITHOUT_SHARED();
  for (const char* name : {"multi-bin.xyz", "multi-bin-C.xyz"}) {
    SCOPED_TRACE(name);
    const bool fortran = std::string(name) == "multi-bin.xyz";
    const Plot3DReadResult r = read_plot3d_grid(data(name));
    EXPECT_EQ(r.layout.describe(),
              std::string("binary, ") + (fortran ? "Fortran records" : "raw") + ", little-endian, multi-block, float64");
    ASSERT_EQ(r.grid.blocks.size(), 2u);
    for (const StructuredBlock& b : r.grid.blocks) {
      EXPECT_EQ(b.ni, 8);
      EXPECT_EQ(b.nj, 12);
      EXPECT_EQ(b.nk, 12);
    }
    // Block 1, z of its last node, decoded from the bytes by hand.
    const std::string bytes = test::read_file(data(name));
    const size_t header = fortran ? 12 + 8 + 24 : 4 + 24;
    const size_t rec = fortran ? 8 : 0, n = 1152;
    const size_t block1 = header + (rec + 3 * n * 8) + (fortran ? 4 : 0);
    const size_t at = block1 + 8 * (2 * n + n - 1);
    EXPECT_EQ(r.grid.blocks[1].z[n - 1], le_f64(bytes, at));
    EXPECT_EQ(r.grid.blocks[0].x[2], le_f64(bytes, header + (fortran ? 4 : 0) + 16));

    const std::string qname = fortran ? "multi-bin.q" : "multi-bin-C.q";
    const SolutionReadResult q = read_plot3d_solution(data(qname), r.grid);
    EXPECT_EQ(q.layout.describe(),
              std::string("binary, ") + (fortran ? "Fortran records" : "raw") + ", little-endian, multi-block, float64");
    ASSERT_EQ(q.solution.blocks.size(), 2u);
    EXPECT_EQ(q.solution.blocks[1].freestream[3], q.solution.blocks[0].freestream[3]);
    EXPECT_NEAR(q.solution.blocks[0].freestream[3], 1.3911, 1e-6);
  }
}

TEST(Plot3DShared, OverflowQKeepsFirstFiveAndMatchesPlainQ) {
  SKIP_WITHOUT_SHARED();
  const Plot3DReadResult g = read_plot3d_grid(data("multi-bin.xyz"));
  const SolutionReadResult plain = read_plot3d_solution(data("multi-bin.q"), g.grid);
  const SolutionReadResult oflow = read_plot3d_solution(data("multi-bin-oflow.q"), g.grid);
  EXPECT_EQ(oflow.layout.describe(), "binary, Fortran records, little-endian, multi-block, float64");
  ASSERT_EQ(oflow.solution.blocks.size(), 2u);
  for (size_t b = 0; b < 2; ++b) {
    // nq = 5 in its header: exactly the five Q variables.
    ASSERT_EQ(oflow.solution.blocks[b].vars.size(), 5u);
    EXPECT_EQ(oflow.solution.blocks[b].vars, plain.solution.blocks[b].vars);
    EXPECT_EQ(oflow.solution.blocks[b].freestream, plain.solution.blocks[b].freestream);
  }
  // The freestream record is 124 bytes long (marker at byte 52).
  const std::string bytes = test::read_file(data("multi-bin-oflow.q"));
  EXPECT_EQ(le64(bytes, 52) & 0xffffffffu, 124u);
  EXPECT_EQ(oflow.solution.blocks[0].freestream[0], le_f64(bytes, 56));
}

TEST(Plot3DShared, AsciiFilesGiveTheirDimsAndFirstValues) {
  SKIP_WITHOUT_SHARED();
  struct Case {
    const char* xyz;
    const char* q;
    size_t blocks;
    int ni, nj, nk;
    double x0, rho0;
  } cases[] = {{"multi-ascii.xyz", "multi-ascii.q", 2, 8, 12, 12, 0.0, 2.171},
               {"mbwavelet_ascii.xyz", "mbwavelet_ascii.q", 3, 4, 11, 11, -5.0, 60.7635}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.xyz);
    const Plot3DReadResult r = read_plot3d_grid(data(c.xyz));
    // mbwavelet: 1 + 3*3 + 3*484*3 = 4366 numbers: no iblank.
    EXPECT_EQ(r.layout.describe(), "ASCII, multi-block");
    ASSERT_EQ(r.grid.blocks.size(), c.blocks);
    for (const StructuredBlock& b : r.grid.blocks) {
      EXPECT_EQ(b.ni, c.ni);
      EXPECT_EQ(b.nj, c.nj);
      EXPECT_EQ(b.nk, c.nk);
      EXPECT_TRUE(b.iblank.empty());
    }
    EXPECT_EQ(r.grid.blocks[0].x[0], c.x0);
    const SolutionReadResult q = read_plot3d_solution(data(c.q), r.grid);
    EXPECT_EQ(q.layout.describe(), "ASCII, multi-block");
    EXPECT_EQ(q.solution.blocks[0].vars[0][0], c.rho0);
  }
  // multi-ascii.xyz: the second number of block 0 is x of node (1,0,0).
  const Plot3DReadResult r = read_plot3d_grid(data("multi-ascii.xyz"));
  EXPECT_EQ(r.grid.blocks[0].x[1], 0.007709);
}

TEST(Plot3DShared, TwoDimensionalGridIsRefused) {
  SKIP_WITHOUT_SHARED();
  const std::string e = error_reading_grid(data("multi-bin-2D.xyz"));
  EXPECT_TRUE(contains(e, "multi-bin-2D.xyz: a 2D grid")) << e;
  EXPECT_TRUE(contains(e, "11x17")) << e;
  EXPECT_TRUE(contains(e, "needs 3D")) << e;

  const Plot3DReadResult g = read_plot3d_grid(data("multi-bin.xyz"));
  const std::string q = input_error_of([&] { read_plot3d_solution(data("multi-bin-2D.q"), g.grid); });
  EXPECT_TRUE(contains(q, "a 2D solution")) << q;
}

TEST(Plot3DShared, HintPinsOrRefusesLayout) {
  SKIP_WITHOUT_SHARED();
  const Plot3DReadResult r = read_plot3d_grid(data("postxyz.bin"), Plot3DFormatHint::parse("raw,big,single,iblank"));
  EXPECT_TRUE(r.layout.iblank);
  const std::string e = error_reading_grid(data("bluntfinxyz.bin"), Plot3DFormatHint::parse("little"));
  EXPECT_TRUE(contains(e, "allowed by format 'little'")) << e;
  // Pinned to no iblank, post's 16 bytes per node leave 4 of them trailing.
  const std::string t = error_reading_grid(data("postxyz.bin"), Plot3DFormatHint::parse("no-iblank"));
  EXPECT_TRUE(contains(t, "438976 trailing bytes")) << t;
}

TEST(Plot3DShared, MismatchedGridAndQ) {
  SKIP_WITHOUT_SHARED();
  const Plot3DReadResult g = read_plot3d_grid(data("bluntfinxyz.bin"));
  const std::string e = input_error_of([&] { read_plot3d_solution(data("multi-bin.q"), g.grid); });
  EXPECT_TRUE(contains(e, "holds 2 blocks")) << e;
}

// --- Generated bad files: each refused with its own message ----------------

class Plot3DBadFile : public ::testing::Test {
 protected:
  std::string dir = test::temp_dir();
  std::string write(const std::string& name, const std::string& bytes) {
    const std::string path = dir + "/" + name;
    test::write_file(path, bytes);
    return path;
  }
  // A valid Fortran LE multi-block float64 grid of make_grid(false).
  std::string good_grid_bytes() {
    const std::string p = dir + "/good.xyz";
    write_plot3d_grid(p, make_grid(false));
    return test::read_file(p);
  }
};

TEST_F(Plot3DBadFile, Truncated) {
  std::string bytes = good_grid_bytes();
  // Block 1 is 2x3x2 = 12 nodes: 288 bytes of data; keep 100 of them.
  const size_t block1_data = bytes.size() - 4 - 288;
  bytes.resize(block1_data + 100);
  const std::string e = error_reading_grid(write("cut.xyz", bytes));
  EXPECT_TRUE(contains(e, "cut.xyz: block 1: truncated: header says 2x3x2 = 12 nodes, file holds 4 (at byte " +
                              std::to_string(block1_data) + ")"))
      << e;
}

// SPEC 2 (updated, issue 11): a file a few values short of a layout with one
// more section says it looks truncated, by how many bytes, and what to set
// if the section is not there. Before, postxyz.bin without its last 1000
// bytes read as a grid without iblank with a warning: the blanking was lost.
TEST_F(Plot3DBadFile, AGridWithIblankCutShortLooksTruncatedInsteadOfLosingItsIblank) {
  SKIP_WITHOUT_SHARED();
  std::string bytes = test::read_file(data("postxyz.bin"));
  bytes.resize(bytes.size() - 1000);
  const std::string e = error_reading_grid(write("postxyz.bin", bytes));
  EXPECT_TRUE(contains(e, "postxyz.bin: 1000 bytes short of a single-block grid with iblank (expected 1755916, "
                          "found 1754916): the file looks truncated"))
      << e;
  EXPECT_TRUE(contains(e, "if it has no iblank, say data.format=no-iblank")) << e;
}

TEST_F(Plot3DBadFile, HandMadeFilesAFewValuesShortSayHowManyBytes) {
  // A raw little-endian single-block float32 grid with iblank, 3x2x2 nodes,
  // without its last iblank value.
  std::string raw;
  auto put = [&](const void* p, size_t n) { raw.append(static_cast<const char*>(p), n); };
  const int32_t dims[3] = {3, 2, 2};
  put(dims, sizeof dims);
  for (int c = 0; c < 3; ++c)
    for (int n = 0; n < 12; ++n) {
      const float v = float(c == 0 ? n % 3 : c == 1 ? (n / 3) % 2 : n / 6);
      put(&v, 4);
    }
  for (int n = 0; n < 12; ++n) {
    const int32_t ib = 1;
    put(&ib, 4);
  }
  const std::string whole = raw;
  raw.resize(raw.size() - 4);
  std::string e = error_reading_grid(write("raw.xyz", raw));
  EXPECT_TRUE(contains(e, "raw.xyz: 4 bytes short of a single-block grid with iblank (expected " +
                              std::to_string(whole.size()) + ", found " + std::to_string(raw.size()) + ")"))
      << e;
  // With the iblank pinned away, the 44 bytes left over are an error too:
  // more than 1% of the file.
  e = error_reading_grid(write("raw.xyz", raw), Plot3DFormatHint::parse("no-iblank"));
  EXPECT_TRUE(contains(e, "44 trailing bytes")) << e;

  // A Q file 8 bytes short of its last block, no other layout near: the
  // walk's own message, with the shortfall; no iblank advice.
  StructuredGrid g = make_grid(false);
  const std::string qpath = dir + "/q.q";
  write_plot3d_q(qpath, g, make_q(g));
  std::string q = test::read_file(qpath);
  const size_t q_size = q.size();
  q.resize(q_size - 8);
  const std::string qe = input_error_of([&] { read_plot3d_solution(write("cut.q", q), g); });
  EXPECT_TRUE(contains(qe, "cut.q: block 1: truncated")) << qe;
  EXPECT_TRUE(contains(qe, "; 8 bytes short of the size its header asks for (expected " + std::to_string(q_size) +
                               ", found " + std::to_string(q_size - 8) + ")"))
      << qe;
  EXPECT_FALSE(contains(qe, "no-iblank")) << qe;
}

TEST_F(Plot3DBadFile, TruncatedRawSingleBlock) {
  SKIP_WITHOUT_SHARED();
  std::string bytes = test::read_file(data("bluntfinxyz.bin"));
  bytes.resize(bytes.size() / 2);
  const std::string e = error_reading_grid(write("half.bin", bytes));
  EXPECT_TRUE(contains(e, "block 0: truncated: header says 40x32x32 = 40960 nodes, file holds 20479 (at byte 12)"))
      << e;
}

TEST_F(Plot3DBadFile, HeaderClaimsMoreBlocksThanFileHolds) {
  const std::string bytes = i32le(1000000) + std::string(60, '\0');
  const std::string e = error_reading_grid(write("blocks.xyz", bytes));
  EXPECT_TRUE(contains(e, "header says 1000000 blocks, whose dimensions end at byte 12000004, past the end of the "
                          "file (64 bytes) (at byte 4)"))
      << e;
}

TEST_F(Plot3DBadFile, OverflowingDimensions) {
  const int32_t big = 1 << 24;
  const std::string bytes = i32le(1) + i32le(big) + i32le(big) + i32le(big) + std::string(64, '\0');
  const std::string e = error_reading_grid(write("huge.xyz", bytes));
  EXPECT_TRUE(contains(e, "block 0: header says 16777216x16777216x16777216 nodes, a size that overflows")) << e;
}

TEST_F(Plot3DBadFile, NonPositiveDimension) {
  const std::string bytes =
      record(i32le(1)) + record(i32le(4) + i32le(0) + i32le(4)) + record(std::string(0, '\0'));
  const std::string e = error_reading_grid(write("zero.xyz", bytes));
  EXPECT_TRUE(contains(e, "block 0: dimension nj = 0 is not positive (at byte 20)")) << e;
}

TEST_F(Plot3DBadFile, NaNCoordinate) {
  StructuredGrid g;
  StructuredBlock b;
  b.ni = 2;
  b.nj = 3;
  b.nk = 4;
  b.x.assign(24, 1.0);
  b.y.assign(24, 2.0);
  b.z.assign(24, 3.0);
  b.y[size_t(b.node_index(1, 2, 3))] = std::numeric_limits<double>::quiet_NaN();
  g.blocks.push_back(b);
  const std::string path = dir + "/nan.xyz";
  write_plot3d_grid(path, g);
  // 12 (count record) + 20 (dims record) + 4 (marker) + 24*8 (x) + 23*8.
  const std::string e = error_reading_grid(path);
  EXPECT_TRUE(contains(e, "nan.xyz: block 0: node (1,2,3): y is NaN (at byte 412)")) << e;

  b.y[23] = 2.0;
  b.z[0] = std::numeric_limits<double>::infinity();
  g.blocks[0] = b;
  write_plot3d_grid(path, g);
  EXPECT_TRUE(contains(error_reading_grid(path), "node (0,0,0): z is infinite"));
}

TEST_F(Plot3DBadFile, RandomBytes) {
  std::mt19937 rng(12345);  // fixed seed
  std::string bytes(4096, '\0');
  for (char& c : bytes) c = char(rng() & 0xff);
  const std::string e = error_reading_grid(write("random.bin", bytes));
  EXPECT_TRUE(contains(e, "random.bin: not a Plot3D grid file: its 4096 bytes fit no layout")) << e;
  const std::string q = input_error_of([&] { read_plot3d_solution(write("random.q", bytes), make_grid(false)); });
  EXPECT_TRUE(contains(q, "not a Plot3D solution file")) << q;
}

TEST_F(Plot3DBadFile, TrailingGarbage) {
  const std::string good = good_grid_bytes();
  // make_grid has 60 + 12 = 72 nodes: 576 bytes is one float64 per node.
  // SPEC 2: fewer than one value per node and at most 1% of the file is a
  // warning; 100 bytes of this 1888-byte file are over 1%, an error.
  std::string few = good + std::string(12, '\xab');
  const Plot3DReadResult r = read_plot3d_grid(write("few.xyz", few));
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_TRUE(contains(r.warnings[0], "ignored 12 trailing bytes")) << r.warnings[0];
  std::string some = good + std::string(100, '\xab');
  const std::string over = error_reading_grid(write("some.xyz", some));
  EXPECT_TRUE(contains(over, "100 trailing bytes after the last block, over 1% of the file's 1888")) << over;

  std::string many = good + std::string(576, '\xab');
  const std::string e = error_reading_grid(write("many.xyz", many));
  EXPECT_TRUE(contains(e, "576 trailing bytes after the last block, at least one value per node (576 bytes)")) << e;
}

TEST_F(Plot3DBadFile, TrailingGarbageAfterRawFileIsNotReadAsIblank) {
  SKIP_WITHOUT_SHARED();
  // 200000 bytes after bluntfin would fit an iblank layout with a few
  // trailing bytes; the garbage is not a plausible iblank, so it is an error.
  for (char fill : {'\xab', '\0'}) {
    const std::string bytes = test::read_file(data("bluntfinxyz.bin")) + std::string(200000, fill);
    const std::string e = error_reading_grid(write("garbage.bin", bytes));
    EXPECT_TRUE(contains(e, "200000 trailing bytes")) << e;
  }
}

TEST_F(Plot3DBadFile, MismatchedGridAndQ) {
  StructuredGrid g = make_grid(false);
  const std::string qpath = dir + "/m.q";
  write_plot3d_q(qpath, g, make_q(g));
  StructuredGrid other = make_grid(false);
  other.path = "other.xyz";
  other.blocks[1].nk = 7;  // only the dims matter for the comparison
  const std::string e = input_error_of([&] { read_plot3d_solution(qpath, other); });
  EXPECT_TRUE(contains(e, "m.q: block 1: solution is 2x3x2, grid other.xyz block 1 is 2x3x7 (at byte 28)")) << e;
}

TEST_F(Plot3DBadFile, AsciiProblems) {
  const std::string e = error_reading_grid(write("word.xyz", "1\n2 2 2\n0 1 0 1\n0 1 zero\n"));
  EXPECT_TRUE(contains(e, "word.xyz: line 4: 'zero' is not a number (at byte 20)")) << e;
  // 1 block 2x2x2 needs 24 coordinates; give 20.
  std::string text = "1\n2 2 2\n";
  for (int i = 0; i < 20; ++i) text += std::to_string(i) + " ";
  const std::string t = error_reading_grid(write("short.xyz", text));
  EXPECT_TRUE(contains(t, "block 0: truncated: header says 2x2x2 = 8 nodes, file holds 6 (at byte 8)")) << t;
}

TEST_F(Plot3DBadFile, AsciiWithStrayBinaryBytes) {
  std::string text = "1\n2 2 2\n";
  for (int i = 0; i < 24; ++i) text += std::to_string(i) + ".5 ";
  text[12] = '\x01';
  const std::string e = error_reading_grid(write("stray.xyz", text));
  EXPECT_TRUE(contains(e, "stray.xyz: looks like an ASCII Plot3D file, but byte 12 is 0x01, not text")) << e;
}

TEST(Plot3DBadPath, MissingFile) {
  EXPECT_TRUE(contains(error_reading_grid("/nonexistent/dir/g.xyz"), "g.xyz: cannot open file"));
}

// --- In-memory entry points -------------------------------------------------

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

void expect_same_grid(const Plot3DReadResult& a, const Plot3DReadResult& b) {
  EXPECT_EQ(a.layout.describe(), b.layout.describe());
  EXPECT_EQ(a.warnings, b.warnings);
  EXPECT_EQ(a.grid.path, b.grid.path);
  ASSERT_EQ(a.grid.blocks.size(), b.grid.blocks.size());
  for (size_t i = 0; i < a.grid.blocks.size(); ++i) {
    const StructuredBlock &x = a.grid.blocks[i], &y = b.grid.blocks[i];
    EXPECT_EQ(x.ni, y.ni);
    EXPECT_EQ(x.nj, y.nj);
    EXPECT_EQ(x.nk, y.nk);
    EXPECT_EQ(x.x, y.x);
    EXPECT_EQ(x.y, y.y);
    EXPECT_EQ(x.z, y.z);
    EXPECT_EQ(x.iblank, y.iblank);
  }
}

void expect_same_solution(const SolutionReadResult& a, const SolutionReadResult& b) {
  EXPECT_EQ(a.layout.describe(), b.layout.describe());
  EXPECT_EQ(a.warnings, b.warnings);
  EXPECT_EQ(a.solution.is_function_file, b.solution.is_function_file);
  ASSERT_EQ(a.solution.blocks.size(), b.solution.blocks.size());
  for (size_t i = 0; i < a.solution.blocks.size(); ++i) {
    EXPECT_EQ(a.solution.blocks[i].freestream, b.solution.blocks[i].freestream);
    EXPECT_EQ(a.solution.blocks[i].vars, b.solution.blocks[i].vars);
  }
}

TEST(Plot3DBytes, SharedFilesReadAsFromTheirPaths) {
  SKIP_WITHOUT_SHARED();
  const char* const pairs[][2] = {{"bluntfinxyz.bin", "bluntfinq.bin"},  // raw BE float32, trailing-bytes warning
                                  {"postxyz.bin", "postq.bin"},          // iblank
                                  {"multi-bin.xyz", "multi-bin-oflow.q"},
                                  {"multi-bin-C.xyz", "multi-bin-C.q"},
                                  {"mbwavelet_ascii.xyz", "mbwavelet_ascii.q"}};
  for (const auto& pair : pairs) {
    SCOPED_TRACE(pair[0]);
    const std::string gpath = data(pair[0]), qpath = data(pair[1]);
    const Plot3DReadResult g = read_plot3d_grid(gpath);
    const Plot3DReadResult gb = read_plot3d_grid_bytes(test::read_file(gpath), gpath);
    expect_same_grid(g, gb);
    const SolutionReadResult q = read_plot3d_solution(qpath, g.grid);
    const SolutionReadResult qb = read_plot3d_solution_bytes(test::read_file(qpath), qpath, gb.grid);
    expect_same_solution(q, qb);
  }
  // A name that is not a path is used as given.
  const Plot3DReadResult r = read_plot3d_grid_bytes(test::read_file(data("bluntfinxyz.bin")), "upload #3");
  EXPECT_EQ(r.grid.path, "upload #3");
  const SolutionReadResult q = read_plot3d_solution_bytes(test::read_file(data("bluntfinq.bin")), "upload #4", r.grid);
  ASSERT_EQ(q.warnings.size(), 1u);
  EXPECT_EQ(q.warnings[0].rfind("upload #4: ignored 484 trailing bytes", 0), 0u) << q.warnings[0];
}

TEST(Plot3DBytes, SharedFileErrorsMatchTheirPaths) {
  SKIP_WITHOUT_SHARED();
  const std::string path = data("multi-bin-2D.xyz");
  const std::string bytes = test::read_file(path);
  const std::string from_path = error_reading_grid(path);
  EXPECT_EQ(input_error_of([&] { read_plot3d_grid_bytes(bytes, path); }), from_path);
  EXPECT_EQ(input_error_of([&] { read_plot3d_grid_bytes(bytes, "2d.xyz"); }), replace_all(from_path, path, "2d.xyz"));
  const Plot3DFormatHint little = Plot3DFormatHint::parse("little");
  const std::string blunt = data("bluntfinxyz.bin");
  EXPECT_EQ(input_error_of([&] { read_plot3d_grid_bytes(test::read_file(blunt), "b", little); }),
            replace_all(error_reading_grid(blunt, little), blunt, "b"));
}

TEST_F(Plot3DBadFile, TruncatedBufferFailsAsTheTruncatedFile) {
  const std::string good = good_grid_bytes();
  StructuredGrid g = make_grid(false);
  write_plot3d_q(dir + "/good.q", g, make_q(g));
  const std::string good_q = test::read_file(dir + "/good.q");
  // Inside the count record, the dimensions, block 0's data, block 1's end marker.
  for (size_t keep : {size_t(0), size_t(7), size_t(30), size_t(200), good.size() - 2}) {
    SCOPED_TRACE(keep);
    const std::string bytes = good.substr(0, keep);
    const std::string path = write("cut.xyz", bytes);
    const std::string from_file = error_reading_grid(path);
    EXPECT_EQ(input_error_of([&] { read_plot3d_grid_bytes(bytes, path); }), from_file);
    EXPECT_EQ(input_error_of([&] { read_plot3d_grid_bytes(bytes, "mem.xyz"); }), replace_all(from_file, path, "mem.xyz"));

    const std::string qbytes = good_q.substr(0, keep);
    const std::string qpath = write("cut.q", qbytes);
    const std::string q_from_file = input_error_of([&] { read_plot3d_solution(qpath, g); });
    EXPECT_EQ(input_error_of([&] { read_plot3d_solution_bytes(qbytes, "mem.q", g); }),
              replace_all(q_from_file, qpath, "mem.q"));
  }
  EXPECT_EQ(input_error_of([&] { read_plot3d_grid_bytes("", "mem.xyz"); }), "mem.xyz: file is empty");
}

TEST_F(Plot3DBadFile, BufferNameDecidesFunctionFile) {
  StructuredGrid g = make_grid(false);
  write_plot3d_q(dir + "/q.q", g, make_q(g));
  const std::string bytes = test::read_file(dir + "/q.q");
  EXPECT_FALSE(read_plot3d_solution_bytes(bytes, "q.q", g).solution.is_function_file);
  // Named *.f, only function layouts are tried: a Q file fits none of them.
  const std::string path = write("q.F", bytes);
  const std::string from_file = input_error_of([&] { read_plot3d_solution(path, g); });
  EXPECT_TRUE(contains(from_file, "q.F: ")) << from_file;
  EXPECT_EQ(input_error_of([&] { read_plot3d_solution_bytes(bytes, "upload.fun", g); }),
            replace_all(from_file, path, "upload.fun"));
}

// --- Generated good files ---------------------------------------------------

TEST(Plot3DRoundTrip, GridAndQReadBackExactly) {
  const std::string dir = test::temp_dir();
  for (bool iblank : {false, true}) {
    SCOPED_TRACE(iblank);
    const StructuredGrid g = make_grid(iblank);
    const Solution q = make_q(g);
    const std::string gp = dir + "/rt.xyz", qp = dir + "/rt.q";
    write_plot3d_grid(gp, g);
    write_plot3d_q(qp, g, q);
    const Plot3DReadResult r = read_plot3d_grid(gp);
    EXPECT_EQ(r.layout.describe(), std::string("binary, Fortran records, little-endian, multi-block, float64") +
                                       (iblank ? ", iblank" : ""));
    EXPECT_TRUE(r.warnings.empty());
    ASSERT_EQ(r.grid.blocks.size(), g.blocks.size());
    for (size_t b = 0; b < g.blocks.size(); ++b) {
      EXPECT_EQ(r.grid.blocks[b].ni, g.blocks[b].ni);
      EXPECT_EQ(r.grid.blocks[b].nj, g.blocks[b].nj);
      EXPECT_EQ(r.grid.blocks[b].nk, g.blocks[b].nk);
      EXPECT_EQ(r.grid.blocks[b].x, g.blocks[b].x);
      EXPECT_EQ(r.grid.blocks[b].y, g.blocks[b].y);
      EXPECT_EQ(r.grid.blocks[b].z, g.blocks[b].z);
      EXPECT_EQ(r.grid.blocks[b].iblank, g.blocks[b].iblank);
    }
    const SolutionReadResult s = read_plot3d_solution(qp, r.grid);
    EXPECT_EQ(s.layout.describe(), "binary, Fortran records, little-endian, multi-block, float64");
    ASSERT_EQ(s.solution.blocks.size(), q.blocks.size());
    for (size_t b = 0; b < q.blocks.size(); ++b) {
      EXPECT_EQ(s.solution.blocks[b].freestream, q.blocks[b].freestream);
      EXPECT_EQ(s.solution.blocks[b].vars, q.blocks[b].vars);
    }
  }
  // The bytes of the written grid are the Fortran layout of the header.
  const std::string bytes = test::read_file(dir + "/rt.xyz");
  EXPECT_EQ(bytes.substr(0, 12), record(i32le(2)));
  EXPECT_EQ(bytes.substr(12, 32), record(i32le(3) + i32le(4) + i32le(5) + i32le(2) + i32le(3) + i32le(2)));
}

TEST(Plot3DRoundTrip, AsciiSingleBlockWithIblankAndFortranExponents) {
  const std::string dir = test::temp_dir();
  std::string text = "2 1 2\n";
  text += "0.0 1.0 0.0 1.0\n";      // x
  text += "0 0 0 0\n";              // y
  text += "0.0D0 0.0 1.5d+00 +1.5\n"; // z
  text += "1 0 -1 1\n";             // iblank
  test::write_file(dir + "/a.xyz", text);
  const Plot3DReadResult r = read_plot3d_grid(dir + "/a.xyz");
  EXPECT_EQ(r.layout.describe(), "ASCII, single-block, iblank");
  ASSERT_EQ(r.grid.blocks.size(), 1u);
  EXPECT_EQ(r.grid.blocks[0].z, (std::vector<double>{0, 0, 1.5, 1.5}));
  EXPECT_EQ(r.grid.blocks[0].iblank, (std::vector<int32_t>{1, 0, -1, 1}));
}

TEST(Plot3DRoundTrip, FunctionFileReadsBackExactly) {
  const std::string dir = test::temp_dir();
  const StructuredGrid g = make_grid(false);
  std::string body;
  for (const StructuredBlock& b : g.blocks) body += i32le(b.ni) + i32le(b.nj) + i32le(b.nk) + i32le(3);
  std::string bytes = record(i32le(2)) + record(body);
  for (const StructuredBlock& b : g.blocks) {
    std::string vals;
    for (int v = 0; v < 3; ++v)
      for (int64_t n = 0; n < b.node_count(); ++n) vals += f64le(100.0 * v + double(n));
    bytes += record(vals);
  }
  test::write_file(dir + "/vars.f", bytes);
  const SolutionReadResult r = read_plot3d_solution(dir + "/vars.f", g);
  EXPECT_TRUE(r.solution.is_function_file);
  EXPECT_EQ(scalar_names(r.solution), (std::vector<std::string>{"f0", "f1", "f2"}));
  const std::vector<double> f2 = derive_scalar(r.solution, 1, "f2");
  ASSERT_EQ(f2.size(), 12u);
  EXPECT_EQ(f2[5], 205.0);
  const std::string e = input_error_of([&] { derive_scalar(r.solution, 0, "f3"); });
  EXPECT_TRUE(contains(e, "unknown scalar 'f3'")) << e;
  EXPECT_TRUE(contains(e, "f0, f1, f2")) << e;

  // Same bytes under another name: found by trying the function layouts after Q.
  test::write_file(dir + "/vars.dat", bytes);
  EXPECT_TRUE(read_plot3d_solution(dir + "/vars.dat", g).solution.is_function_file);
}

// --- Derived scalars ---------------------------------------------------------

TEST(ScalarDerived, HandComputedNode) {
  Solution s;
  BlockVariables bv;
  // rho = 2, m = (2, 4, 4): |m| = 6, speed 3; E = 20:
  // p = 0.4 (20 - 36/4) = 4.4; c = sqrt(1.4 * 4.4 / 2) = sqrt(3.08).
  bv.vars = {{1.0, 2.0}, {0.0, 2.0}, {0.0, 4.0}, {0.0, 4.0}, {2.5, 20.0}};
  s.blocks.push_back(bv);
  EXPECT_EQ(derive_scalar(s, 0, "density")[1], 2.0);
  EXPECT_EQ(derive_scalar(s, 0, "momentum_y")[1], 4.0);
  EXPECT_EQ(derive_scalar(s, 0, "energy")[1], 20.0);
  EXPECT_DOUBLE_EQ(derive_scalar(s, 0, "velocity_magnitude")[1], 3.0);
  EXPECT_DOUBLE_EQ(derive_scalar(s, 0, "pressure")[1], 4.4);
  EXPECT_DOUBLE_EQ(derive_scalar(s, 0, "mach")[1], 3.0 / std::sqrt(3.08));
  // At rest: p = 0.4 * 2.5 = 1, Mach 0.
  EXPECT_DOUBLE_EQ(derive_scalar(s, 0, "pressure")[0], 1.0);
  EXPECT_EQ(derive_scalar(s, 0, "mach")[0], 0.0);
  // gamma = 5/3: p = (2/3) * 11.
  EXPECT_DOUBLE_EQ(derive_scalar(s, 0, "pressure", 5.0 / 3.0)[1], 22.0 / 3.0);
  EXPECT_EQ(scalar_names(s).size(), 8u);
}

TEST(ScalarDerived, BluntfinNodeFromBytes) {
  SKIP_WITHOUT_SHARED();
  const Plot3DReadResult g = read_plot3d_grid(data("bluntfinxyz.bin"));
  const SolutionReadResult q = read_plot3d_solution(data("bluntfinq.bin"), g.grid);
  const std::string bytes = test::read_file(data("bluntfinq.bin"));
  const size_t n = 40960, node = g.grid.blocks[0].node_index(20, 16, 16);
  double v[5];
  for (size_t i = 0; i < 5; ++i) v[i] = be_f32(bytes, 28 + 4 * (i * n + node));
  const double m = std::sqrt(v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
  const double p = 0.4 * (v[4] - m * m / (2 * v[0]));
  EXPECT_GT(m, 0.1);
  EXPECT_GT(p, 0.0);
  EXPECT_DOUBLE_EQ(derive_scalar(q.solution, 0, "velocity_magnitude")[node], m / v[0]);
  EXPECT_DOUBLE_EQ(derive_scalar(q.solution, 0, "pressure")[node], p);
  EXPECT_DOUBLE_EQ(derive_scalar(q.solution, 0, "mach")[node], (m / v[0]) / std::sqrt(1.4 * p / v[0]));
}

TEST(ScalarDerived, UnknownNameListsValidOnes) {
  Solution s;
  BlockVariables bv;
  bv.vars.assign(5, std::vector<double>(3, 1.0));
  s.blocks.push_back(bv);
  const std::string e = input_error_of([&] { derive_scalar(s, 0, "temperature"); });
  EXPECT_TRUE(contains(e, "unknown scalar 'temperature'")) << e;
  EXPECT_TRUE(contains(e, "density, momentum_x, momentum_y, momentum_z, energy, velocity_magnitude, pressure, mach"))
      << e;
  EXPECT_TRUE(contains(input_error_of([&] { derive_scalar(s, 3, "density"); }), "block 3 does not exist"));
  EXPECT_TRUE(contains(input_error_of([&] { derive_scalar(s, 0, "mach", 1.0); }), "gamma must be"));
}

}  // namespace
}  // namespace gridlight

// --- Plot3D variants (issue 11): 8-byte record markers, gfortran
// subrecords, ASCII repeat counts and D exponents, each detected by itself.
namespace gridlight {
namespace {

// The records of a file with 4-byte little-endian markers.
std::vector<std::string> records_of(const std::string& bytes) {
  std::vector<std::string> out;
  size_t pos = 0;
  while (pos + 8 <= bytes.size()) {
    uint32_t n = 0;
    std::memcpy(&n, bytes.data() + pos, 4);
    out.push_back(bytes.substr(pos + 4, n));
    pos += n + 8;
  }
  return out;
}

// The records written again: with 8-byte markers, or split into gfortran
// subrecords of at most `sub` bytes (4-byte markers, the signs marking
// continuation).
std::string with_markers8(const std::vector<std::string>& records) {
  std::string out;
  for (const std::string& r : records) {
    const uint64_t n = r.size();
    out.append(reinterpret_cast<const char*>(&n), 8).append(r).append(reinterpret_cast<const char*>(&n), 8);
  }
  return out;
}
std::string in_subrecords(const std::vector<std::string>& records, size_t sub) {
  std::string out;
  for (const std::string& r : records) {
    size_t at = 0;
    do {
      const size_t len = std::min(sub, r.size() - at);
      const bool first = at == 0, last = at + len == r.size();
      const int32_t lead = last ? int32_t(len) : -int32_t(len), trail = first ? int32_t(len) : -int32_t(len);
      out.append(reinterpret_cast<const char*>(&lead), 4).append(r, at, len).append(reinterpret_cast<const char*>(&trail), 4);
      at += len;
    } while (at < r.size());
  }
  return out;
}

void expect_same_grid(const StructuredGrid& a, const StructuredGrid& b) {
  ASSERT_EQ(a.blocks.size(), b.blocks.size());
  for (size_t k = 0; k < a.blocks.size(); ++k) {
    EXPECT_EQ(a.blocks[k].x, b.blocks[k].x);
    EXPECT_EQ(a.blocks[k].y, b.blocks[k].y);
    EXPECT_EQ(a.blocks[k].z, b.blocks[k].z);
    EXPECT_EQ(a.blocks[k].iblank, b.blocks[k].iblank);
  }
}

class Plot3DVariants : public ::testing::Test {
 protected:
  std::string dir = test::temp_dir();
  std::string write(const std::string& name, const std::string& bytes) {
    test::write_file(dir + "/" + name, bytes);
    return dir + "/" + name;
  }
};

TEST_F(Plot3DVariants, EightByteRecordMarkersAreDetected) {
  const StructuredGrid g = make_grid(true);
  write_plot3d_grid(dir + "/four.xyz", g);
  write_plot3d_q(dir + "/four.q", g, make_q(g));
  const Plot3DReadResult four = read_plot3d_grid(dir + "/four.xyz");
  const Plot3DReadResult eight =
      read_plot3d_grid(write("eight.xyz", with_markers8(records_of(test::read_file(dir + "/four.xyz")))));
  EXPECT_EQ(eight.layout.describe(), "binary, Fortran records (8-byte markers), little-endian, multi-block, float64, iblank");
  expect_same_grid(four.grid, eight.grid);
  const SolutionReadResult q8 =
      read_plot3d_solution(write("eight.q", with_markers8(records_of(test::read_file(dir + "/four.q")))), eight.grid);
  const SolutionReadResult q4 = read_plot3d_solution(dir + "/four.q", four.grid);
  EXPECT_EQ(q8.layout.record_marker, 8);
  ASSERT_EQ(q8.solution.blocks.size(), 2u);
  EXPECT_EQ(q8.solution.blocks[1].vars, q4.solution.blocks[1].vars);
  EXPECT_EQ(q8.solution.blocks[1].freestream, q4.solution.blocks[1].freestream);
  // Pinned: marker4 refuses the 8-byte file, marker8 reads it.
  EXPECT_FALSE(error_reading_grid(dir + "/eight.xyz", Plot3DFormatHint::parse("marker4")).empty());
  EXPECT_EQ(read_plot3d_grid(dir + "/eight.xyz", Plot3DFormatHint::parse("marker8")).layout.record_marker, 8);
}

TEST_F(Plot3DVariants, GfortranSubrecordsAreJoined) {
  // gfortran splits records over 2 GiB - 9 bytes into subrecords; the
  // convention is the same at any length (-fmax-subrecord-length=16 here).
  const StructuredGrid g = make_grid(true);
  write_plot3d_grid(dir + "/whole.xyz", g);
  write_plot3d_q(dir + "/whole.q", g, make_q(g));
  const std::string split = in_subrecords(records_of(test::read_file(dir + "/whole.xyz")), 16);
  const Plot3DReadResult r = read_plot3d_grid(write("split.xyz", split));
  EXPECT_TRUE(r.layout.subrecords);
  EXPECT_NE(r.layout.describe().find("Fortran records in subrecords"), std::string::npos) << r.layout.describe();
  expect_same_grid(read_plot3d_grid(dir + "/whole.xyz").grid, r.grid);
  const SolutionReadResult q =
      read_plot3d_solution(write("split.q", in_subrecords(records_of(test::read_file(dir + "/whole.q")), 24)), r.grid);
  EXPECT_EQ(q.solution.blocks[0].vars, read_plot3d_solution(dir + "/whole.q", r.grid).solution.blocks[0].vars);
  // A continuation whose trailing marker lacks its sign is not gfortran's:
  // the file is refused, not misread.
  std::string bad = split;
  // The 24 bytes of dimensions are a 16-byte and an 8-byte subrecord after
  // the 12-byte block-count record; the second's trailer (-8) is at 48.
  const int32_t wrong = 8;
  const size_t second_trailer = 12 + (4 + 16 + 4) + 4 + 8;
  std::memcpy(&bad[second_trailer], &wrong, 4);
  EXPECT_FALSE(error_reading_grid(write("bad.xyz", bad)).empty());
}

TEST_F(Plot3DVariants, AsciiRepeatCountsAndDExponentsRead) {
  const std::string plain = "1\n2 2 2\n0 1 0 1 0 1 0 1\n0 0 1 1 0 0 1 1\n0 0 0 0 2.5 2.5 2.5 2.5\n";
  const std::string fortran = "1\n2 2 2\n0 1.0D0 0 1 0 1 0 1\n2*0 2*1.D0 2*0 2*1\n4*0.0 4*0.25d+01\n";
  expect_same_grid(read_plot3d_grid(write("plain.xyz", plain)).grid, read_plot3d_grid(write("f.xyz", fortran)).grid);
  for (const char* bad : {"0*1", "*1", "3*", "x*1", "-2*1", "2*1*1"}) {
    const std::string text = std::string("1\n2 2 2\n") + bad + " 1 0 1 0 1 0 1\n0 0 1 1 0 0 1 1\n0 0 0 0 1 1 1 1\n";
    const std::string e = error_reading_grid(write("bad.xyz", text));
    EXPECT_NE(e.find("line 3: '" + std::string(bad) + "' is not a number"), std::string::npos) << bad << ": " << e;
  }
  const std::string e = error_reading_grid(write("huge.xyz", "1\n2 2 2\n999999999999*1\n"));
  EXPECT_NE(e.find("repeat count 999999999999 makes more than"), std::string::npos) << e;
}

}  // namespace
}  // namespace gridlight
