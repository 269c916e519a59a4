// The structured_faces kernel (grid setup of structured blocks, through
// StructuredSource and setup_grid) against an independent host computation: for every
// block, enumerate cells, mark live cells, and derive each face's kind from
// the cells that list it (a face map keyed by its sorted node set).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>

#include "host/grid_setup.h"
#include "host/structured_faces.h"
#include "kernel_test_util.h"
#include "io/demo_dataset.h"
#include "io/plot3d_reader.h"
#include "test_util.h"

using namespace gridlight;

namespace {

struct HostFace {
  std::array<uint32_t, 4> cyclic;  // as written by the cell, rotated to start at the smallest
  int live_cells = 0;
  int cells = 0;
};

// Brute force: every cell emits its six faces; faces are merged by node set.
std::map<std::array<uint32_t, 4>, HostFace> host_faces(const StructuredGrid& g) {
  std::map<std::array<uint32_t, 4>, HostFace> faces;
  uint32_t offset = 0;
  for (const StructuredBlock& b : g.blocks) {
    auto id = [&](int i, int j, int k) { return offset + uint32_t(i + b.ni * (j + b.nj * k)); };
    for (int k = 0; k + 1 < b.nk; ++k)
      for (int j = 0; j + 1 < b.nj; ++j)
        for (int i = 0; i + 1 < b.ni; ++i) {
          bool live = true;
          for (int c = 0; c < 8; ++c)
            live = live && b.live(b.node_index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)));
          const std::array<std::array<uint32_t, 4>, 6> quads = {{
              {id(i, j, k), id(i, j + 1, k), id(i, j + 1, k + 1), id(i, j, k + 1)},
              {id(i + 1, j, k), id(i + 1, j + 1, k), id(i + 1, j + 1, k + 1), id(i + 1, j, k + 1)},
              {id(i, j, k), id(i + 1, j, k), id(i + 1, j, k + 1), id(i, j, k + 1)},
              {id(i, j + 1, k), id(i + 1, j + 1, k), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)},
              {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k)},
              {id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)},
          }};
          for (auto q : quads) {
            auto key = q;
            std::sort(key.begin(), key.end());
            HostFace& f = faces[key];
            auto m = std::min_element(q.begin(), q.end()) - q.begin();
            std::rotate(q.begin(), q.begin() + m, q.end());
            f.cyclic = q;
            f.cells++;
            f.live_cells += live ? 1 : 0;
          }
        }
    offset += uint32_t(b.node_count());
  }
  return faces;
}

void compare(const StructuredGrid& g) {
  std::vector<std::unique_ptr<StructuredSource>> owned;
  std::vector<const FaceSource*> sources;
  for (size_t b = 0; b < g.blocks.size(); ++b) {
    owned.push_back(std::make_unique<StructuredSource>(g.blocks[b], "(test grid)", b));
    sources.push_back(owned.back().get());
  }
  DeviceGrid dg = setup_grid(test::queue(), sources, {}, "(test grid)");
  std::vector<GlFace> dev = dg.faces.download(test::queue(), "faces");
  auto ref = host_faces(g);
  ASSERT_EQ(dev.size(), ref.size()) << "every face slot exactly once";
  FaceCounts want;
  uint32_t prev_v0 = 0;
  int prev_family = -1;
  for (size_t f = 0; f < dev.size(); ++f) {
    std::array<uint32_t, 4> key = {dev[f].v[0], dev[f].v[1], dev[f].v[2], dev[f].v[3]};
    std::sort(key.begin(), key.end());
    auto it = ref.find(key);
    ASSERT_NE(it, ref.end()) << "face " << f << " is not a cell face";
    const HostFace& h = it->second;
    // Cyclic order starting at the smallest index; the orientation may differ.
    EXPECT_EQ(dev[f].v[0], h.cyclic[0]);
    EXPECT_EQ(dev[f].v[2], h.cyclic[2]) << "diagonal from the smallest node";
    EXPECT_TRUE((dev[f].v[1] == h.cyclic[1] && dev[f].v[3] == h.cyclic[3]) ||
                (dev[f].v[1] == h.cyclic[3] && dev[f].v[3] == h.cyclic[1]));
    const int kind = h.live_cells == 2 ? GL_FACE_INTERNAL : h.live_cells == 1 ? GL_FACE_EXTERNAL : GL_FACE_NONE;
    EXPECT_EQ(GL_META_KIND(dev[f].meta), uint32_t(kind)) << "face " << f;
    // Family order: within one block, faces come i, then j, then k, each
    // family sorted by lowest node.
    const uint32_t d = dev[f].v[1] - dev[f].v[0], e = dev[f].v[3] - dev[f].v[0];
    const StructuredBlock& blk = g.blocks[GL_META_BLOCK(dev[f].meta)];
    const uint32_t si = 1, sj = uint32_t(blk.ni);
    const int family = (std::min(d, e) == si) ? (std::max(d, e) == sj ? 2 : 1) : 0;
    if (f > 0 && GL_META_BLOCK(dev[f].meta) == GL_META_BLOCK(dev[f - 1].meta)) {
      EXPECT_GE(family, prev_family);
      if (family == prev_family) {
        EXPECT_GT(dev[f].v[0], prev_v0);
      }
    }
    prev_family = family;
    prev_v0 = dev[f].v[0];
    if (kind == GL_FACE_INTERNAL) ++want.internal;
    if (kind == GL_FACE_EXTERNAL) ++want.external;
  }
  FaceCounts got = count_faces(dev.data(), dev.size());
  EXPECT_EQ(got.internal, want.internal);
  EXPECT_EQ(got.external, want.external);
}

void compare_file(const std::string& rel) {
  if (!test::shared_available()) GTEST_SKIP() << "../shared/data not present";
  Plot3DReadResult r = read_plot3d_grid(test::shared_path(rel));
  compare(r.grid);
}

}  // namespace

TEST(StructuredFacesKernel, SmallBlockWithHoleMatchesHostFaceMap) {
  StructuredGrid g;
  StructuredBlock b;
  b.ni = 6;
  b.nj = 5;
  b.nk = 4;
  for (int k = 0; k < b.nk; ++k)
    for (int j = 0; j < b.nj; ++j)
      for (int i = 0; i < b.ni; ++i) {
        b.x.push_back(i);
        b.y.push_back(j);
        b.z.push_back(k);
        b.iblank.push_back((i == 2 && j == 2 && k == 1) ? 0 : (i == 5 && j == 0) ? -1 : 1);
      }
  g.blocks.push_back(b);
  compare(g);
}

TEST(StructuredFacesKernel, DemoMatchesHostFaceMap) { compare(make_demo_dataset().grid); }
TEST(StructuredFacesKernel, BluntfinMatchesHostFaceMap) { compare_file("data/plot3d/bluntfinxyz.bin"); }
TEST(StructuredFacesKernel, PostMatchesHostFaceMap) { compare_file("data/plot3d/postxyz.bin"); }
TEST(StructuredFacesKernel, MultiBlockFortranMatchesHostFaceMap) { compare_file("data/plot3d/multi-bin.xyz"); }
TEST(StructuredFacesKernel, MultiBlockRawMatchesHostFaceMap) { compare_file("data/plot3d/multi-bin-C.xyz"); }
TEST(StructuredFacesKernel, MultiBlockAsciiMatchesHostFaceMap) { compare_file("data/plot3d/multi-ascii.xyz"); }
TEST(StructuredFacesKernel, WaveletAsciiMatchesHostFaceMap) { compare_file("data/plot3d/mbwavelet_ascii.xyz"); }
