// Unstructured blocks: the face kernels (kernels/unstructured_faces.cl,
// through UnstructuredSource and setup_grid) against the host's brute-force
// face set (tests/reference/unstructured_reference), and unstructured images
// against the host reference renderer and against the same cells written as
// structured blocks.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <set>

#include "gridlight/renderer.h"
#include "host/grid_setup.h"
#include "host/unstructured_faces.h"
#include "kernel_test_util.h"
#include "reference/unstructured_reference.h"
#include "test_util.h"

using namespace gridlight;
using nlohmann::json;

namespace {

using test::device;

// Cells are added with their VTK type and nodes.
struct MeshBuilder {
  UnstructuredBlock b;
  uint32_t node(double x, double y, double z) {
    b.x.push_back(x);
    b.y.push_back(y);
    b.z.push_back(z);
    return uint32_t(b.x.size() - 1);
  }
  void cell(int type, std::vector<int64_t> nodes) {
    if (b.cell_offsets.empty()) b.cell_offsets.push_back(0);
    b.cell_types.push_back(uint8_t(type));
    b.connectivity.insert(b.connectivity.end(), nodes.begin(), nodes.end());
    b.cell_offsets.push_back(int64_t(b.connectivity.size()));
  }
};

// A lattice of (n+1)^3 nodes, i fastest, over [0, 1]^3 with a mild warp.
MeshBuilder lattice(int n, double warp = 0.04) {
  MeshBuilder m;
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const double x = double(i) / n, y = double(j) / n, z = double(k) / n;
        m.node(x + warp * std::sin(3 * y + z), y + warp * std::sin(2 * z - x), z + warp * std::cos(x + 2 * y));
      }
  return m;
}
int64_t lat(int n, int i, int j, int k) { return i + (n + 1) * (j + (n + 1) * k); }

// Hexahedra of the lattice, VTK node order.
MeshBuilder hexes(int n) {
  MeshBuilder m = lattice(n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        m.cell(12, {lat(n, i, j, k), lat(n, i + 1, j, k), lat(n, i + 1, j + 1, k), lat(n, i, j + 1, k),
                    lat(n, i, j, k + 1), lat(n, i + 1, j, k + 1), lat(n, i + 1, j + 1, k + 1), lat(n, i, j + 1, k + 1)});
  return m;
}

// Each lattice cube as five tetrahedra (alternating, so neighbours share faces).
MeshBuilder tets(int n) {
  MeshBuilder m = lattice(n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        int64_t c[8];
        for (int q = 0; q < 8; ++q) c[q] = lat(n, i + (q & 1), j + ((q >> 1) & 1), k + (q >> 2));
        if ((i + j + k) % 2 == 0) {
          m.cell(10, {c[0], c[1], c[2], c[4]});
          m.cell(10, {c[1], c[3], c[2], c[7]});
          m.cell(10, {c[1], c[4], c[5], c[7]});
          m.cell(10, {c[2], c[4], c[7], c[6]});
          m.cell(10, {c[1], c[2], c[4], c[7]});
        } else {
          m.cell(10, {c[0], c[1], c[3], c[5]});
          m.cell(10, {c[0], c[3], c[2], c[6]});
          m.cell(10, {c[0], c[5], c[4], c[6]});
          m.cell(10, {c[3], c[5], c[6], c[7]});
          m.cell(10, {c[0], c[3], c[5], c[6]});
        }
      }
  return m;
}

// The device's faces of one unstructured block.
std::vector<GlFace> device_faces(const UnstructuredBlock& b) {
  UnstructuredSource source(b, "(test mesh)", 0);
  DeviceGrid g = setup_grid(test::queue(), {&source}, {}, "(test mesh)");
  return g.faces.download(test::queue(), "faces");
}

void expect_faces_match_reference(const UnstructuredBlock& b) {
  const std::vector<GlFace> dev = device_faces(b);
  const std::vector<reference::ReferenceFace> ref = reference::unstructured_faces(b);
  ASSERT_EQ(dev.size(), ref.size()) << "face count";
  for (size_t f = 0; f < ref.size(); ++f) {
    SCOPED_TRACE("face " + std::to_string(f));
    for (int k = 0; k < 4; ++k) {
      ASSERT_EQ(dev[f].v[k], ref[f].nodes[size_t(k)]) << "node " << k << " (faces in order of first use)";
    }
    ASSERT_EQ(GL_META_KIND(dev[f].meta), uint32_t(ref[f].cells == 2 ? GL_FACE_INTERNAL : GL_FACE_EXTERNAL));
    ASSERT_EQ(GL_META_BLOCK(dev[f].meta), 0u);
  }
}

json base_scene(int w, int h) {
  return json{{"data", {{"grid", "unused"}}},
              {"image", {{"width", w}, {"height", h}}},
              {"camera", {{"position", {2.2, 1.6, 3.0}}, {"focal_point", {0.5, 0.5, 0.5}}, {"view_up", {0, 1, 0}},
                          {"parallel_scale", 0.95}}},
              {"transfer_function",
               {{"color", json::array({json::array({0, 0.1, 0.3, 1}), json::array({1, 1, 0.7, 0.1})})},
                {"opacity", json::array({json::array({0, 0.1}), json::array({1, 0.7})})}}}};
}

std::vector<double> field(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z) {
  std::vector<double> s;
  for (size_t n = 0; n < x.size(); ++n) s.push_back(0.5 + 0.4 * std::sin(4 * x[n]) * std::cos(3 * y[n]) + 0.1 * z[n]);
  return s;
}

SceneData mesh_data(const UnstructuredBlock& b) {
  SceneData d;
  d.blocks.push_back({b, field(b.x, b.y, b.z), "(test mesh)"});
  d.path = "(test mesh)";
  return d;
}

::testing::AssertionResult same_rgba(const Image& a, const Image& b) {
  if (a.rgba.size() != b.rgba.size() || a.rgba.empty()) return ::testing::AssertionFailure() << "sizes differ";
  size_t differ = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) differ += std::memcmp(&a.rgba[i], &b.rgba[i], sizeof(float)) != 0;
  if (differ) return ::testing::AssertionFailure() << differ << " channel values differ";
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST(UnstructuredFacesKernel, TwoTetrahedraShareOneInternalFace) {
  MeshBuilder m;
  for (auto p : {std::array<double, 3>{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}}) m.node(p[0], p[1], p[2]);
  m.cell(10, {0, 1, 2, 3});
  m.cell(10, {1, 2, 3, 4});
  const std::vector<GlFace> f = device_faces(m.b);
  ASSERT_EQ(f.size(), 7u);  // 4 + 4 - 1 shared
  int internal = 0;
  for (const GlFace& g : f) internal += GL_META_KIND(g.meta) == GL_FACE_INTERNAL;
  EXPECT_EQ(internal, 1);
  expect_faces_match_reference(m.b);
}

TEST(UnstructuredFacesKernel, HexahedraMatchHostFaceSet) {
  const MeshBuilder m = hexes(4);
  expect_faces_match_reference(m.b);
  EXPECT_EQ(device_faces(m.b).size(), size_t(3 * 4 * 4 * 5));  // the lattice's faces
}

TEST(UnstructuredFacesKernel, TetrahedraMatchHostFaceSet) { expect_faces_match_reference(tets(4).b); }

TEST(UnstructuredFacesKernel, EveryCellTypeIncludingPrismsQuadraticAndVoxelsMatchesHostFaceSet) {
  MeshBuilder m = lattice(2, 0.0);
  const int n = 2;
  auto L = [&](int i, int j, int k) { return lat(n, i, j, k); };
  // A hexahedron, a voxel (node order i, j, k bits), a wedge and a pyramid
  // and a tetra filling neighbouring cubes, sharing faces.
  m.cell(12, {L(0, 0, 0), L(1, 0, 0), L(1, 1, 0), L(0, 1, 0), L(0, 0, 1), L(1, 0, 1), L(1, 1, 1), L(0, 1, 1)});
  m.cell(11, {L(1, 0, 0), L(2, 0, 0), L(1, 1, 0), L(2, 1, 0), L(1, 0, 1), L(2, 0, 1), L(1, 1, 1), L(2, 1, 1)});
  m.cell(13, {L(0, 1, 0), L(1, 1, 0), L(0, 2, 0), L(0, 1, 1), L(1, 1, 1), L(0, 2, 1)});
  m.cell(13, {L(1, 1, 0), L(1, 2, 0), L(0, 2, 0), L(1, 1, 1), L(1, 2, 1), L(0, 2, 1)});
  m.cell(14, {L(0, 0, 1), L(1, 0, 1), L(1, 1, 1), L(0, 1, 1), L(0, 0, 2)});
  m.cell(10, {L(1, 0, 1), L(1, 1, 1), L(0, 0, 2), L(1, 0, 2)});
  // Quadratic tetra and hexahedron through their corners (mid-edge nodes are
  // extra nodes the faces must not use).
  const int64_t mid = m.node(1.5, 1.5, 1.5);
  std::vector<int64_t> qt = {L(1, 1, 1), L(2, 1, 1), L(1, 2, 1), L(1, 1, 2)};
  qt.insert(qt.end(), 6, mid);
  m.cell(24, qt);
  std::vector<int64_t> qh = {L(1, 1, 0), L(2, 1, 0), L(2, 2, 0), L(1, 2, 0), L(1, 1, 1), L(2, 1, 1), L(2, 2, 1), L(1, 2, 1)};
  qh.insert(qh.end(), 12, mid);
  m.cell(25, qh);
  // Pentagonal and hexagonal prisms: their big faces are fanned, and the
  // same fan on both sides of a shared face pairs.
  MeshBuilder p;
  std::vector<int64_t> ring0, ring1, ring2;
  for (int a = 0; a < 6; ++a) ring0.push_back(p.node(std::cos(a), std::sin(a), 0));
  for (int a = 0; a < 6; ++a) ring1.push_back(p.node(std::cos(a), std::sin(a), 1));
  for (int a = 0; a < 6; ++a) ring2.push_back(p.node(std::cos(a), std::sin(a), 2));
  std::vector<int64_t> hp = ring0;
  hp.insert(hp.end(), ring1.begin(), ring1.end());
  p.cell(16, hp);
  std::vector<int64_t> hp2 = ring1;
  hp2.insert(hp2.end(), ring2.begin(), ring2.end());
  p.cell(16, hp2);
  std::vector<int64_t> pp = {ring0[0], ring0[1], ring0[2], ring0[3], ring0[4]};
  const int64_t apex = p.node(0, 0, -1);
  pp.insert(pp.end(), {apex, apex, apex, apex, apex});  // a degenerate pentagonal prism: a pyramid
  p.cell(15, pp);
  expect_faces_match_reference(m.b);
  expect_faces_match_reference(p.b);
  // The hexagon between the two hexagonal prisms is fanned into four
  // triangles, each internal; the pyramid's pentagon under the lower
  // hexagon is fanned from the same node and shares three of its triangles.
  const std::vector<GlFace> f = device_faces(p.b);
  int internal = 0;
  for (const GlFace& g : f) internal += GL_META_KIND(g.meta) == GL_FACE_INTERNAL;
  EXPECT_EQ(internal, 4 + 3);
}

TEST(UnstructuredFacesKernel, DegenerateHexahedraGiveTheFacesOfTheirWedges) {
  // Wedges written as hexahedra with a repeated node pair.
  MeshBuilder a = lattice(2, 0.0), b = lattice(2, 0.0);
  const int n = 2;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 2; ++i) {
      const int64_t p0 = lat(n, i, 0, k), p1 = lat(n, i + 1, 0, k), p2 = lat(n, i, 1, k);
      const int64_t q0 = lat(n, i, 0, k + 1), q1 = lat(n, i + 1, 0, k + 1), q2 = lat(n, i, 1, k + 1);
      a.cell(13, {p0, p1, p2, q0, q1, q2});
      b.cell(12, {p0, p1, p2, p2, q0, q1, q2, q2});
    }
  const std::vector<GlFace> fa = device_faces(a.b), fb = device_faces(b.b);
  EXPECT_EQ(fa.size(), fb.size());
  // The same faces, up to where their loop starts and which way it runs: as
  // sets of distinct nodes with their kind.
  auto faces = [](const std::vector<GlFace>& fs) {
    std::multiset<std::pair<std::set<uint32_t>, uint32_t>> out;
    for (const GlFace& f : fs) out.insert({{f.v[0], f.v[1], f.v[2], f.v[3]}, uint32_t(GL_META_KIND_WORD(f.meta))});
    return out;
  };
  const auto sa = faces(fa), sb = faces(fb);
  EXPECT_EQ(sa, sb) << "the same faces (nodes and kind)";
  expect_faces_match_reference(b.b);
}

TEST(UnstructuredFacesKernel, AFaceOfThreeCellsIsRefusedNamingTheFirstCell) {
  MeshBuilder m;
  for (auto p : {std::array<double, 3>{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {1, 1, 1}})
    m.node(p[0], p[1], p[2]);
  m.cell(10, {0, 1, 3, 5});  // does not touch face (0,1,2)
  m.cell(10, {0, 1, 2, 3});
  m.cell(10, {0, 1, 2, 4});
  m.cell(10, {0, 2, 1, 5});  // a third cell on face (0, 1, 2)
  try {
    device_faces(m.b);
    ADD_FAILURE() << "a non-manifold face must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(test mesh): block 0: cell 1: a face of it is shared by three or more cells"),
              std::string::npos)
        << e.what();
  }
}

TEST(UnstructuredFacesKernel, BadCellsAreRefusedNamingTheCell) {
  auto refused = [](MeshBuilder m, const std::string& part) {
    try {
      UnstructuredSource s(m.b, "(test mesh)", 3);
      ADD_FAILURE() << "must be refused: " << part;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  MeshBuilder m;
  for (int q = 0; q < 5; ++q) m.node(q, q * q, 1);
  MeshBuilder range = m;
  range.cell(10, {0, 1, 2, 7});
  refused(range, "block 3: cell 0: node 7 is out of range");
  MeshBuilder count = m;
  count.cell(10, {0, 1, 2, 3});
  count.cell(12, {0, 1, 2, 3, 4});
  refused(count, "cell 1: a hexahedron has 8 nodes, the cell lists 5");
  MeshBuilder type = m;
  type.cell(42, {0, 1, 2, 3});
  refused(type, "cell 0: VTK cell type 42 is not rendered");
}

TEST(UnstructuredRender, HexahedraRenderLikeTheSameCellsAsAStructuredBlock) {
  const int n = 5;
  const MeshBuilder m = hexes(n);
  StructuredBlock s;
  s.ni = s.nj = s.nk = n + 1;
  s.x = m.b.x;
  s.y = m.b.y;
  s.z = m.b.z;
  SceneData structured;
  structured.blocks.push_back({s, field(s.x, s.y, s.z), "(test grid)"});
  structured.path = "(test grid)";
  const SceneData unstructured = mesh_data(m.b);
  for (const char* projection : {"orthographic", "perspective"}) {
    SCOPED_TRACE(projection);
    json j = base_scene(48, 40);
    j["camera"]["projection"] = projection;
    const Scene sc = parse_scene(j, "");
    const Image a = render_scene(device(), sc, structured).image, b = render_scene(device(), sc, unstructured).image;
    EXPECT_GT(test::mean_alpha(a), 0.05);
    EXPECT_TRUE(same_rgba(a, b)) << "same nodes, same triangles, same crossings";
  }
}

TEST(UnstructuredRender, DegenerateHexahedraRenderLikeTrueWedges) {
  // A 3x3x3 lattice cut into wedges: once as VTK wedges, once as hexahedra
  // with a repeated node pair (SPEC 2's degenerate cells).
  const int n = 3;
  MeshBuilder a = lattice(n, 0.03), b = lattice(n, 0.03);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int64_t c000 = lat(n, i, j, k), c100 = lat(n, i + 1, j, k), c010 = lat(n, i, j + 1, k),
                      c110 = lat(n, i + 1, j + 1, k);
        const int64_t c001 = lat(n, i, j, k + 1), c101 = lat(n, i + 1, j, k + 1), c011 = lat(n, i, j + 1, k + 1),
                      c111 = lat(n, i + 1, j + 1, k + 1);
        a.cell(13, {c000, c100, c010, c001, c101, c011});
        a.cell(13, {c100, c110, c010, c101, c111, c011});
        b.cell(12, {c000, c100, c010, c010, c001, c101, c011, c011});
        b.cell(12, {c100, c110, c010, c010, c101, c111, c011, c011});
      }
  const SceneData wedges = mesh_data(a.b), degenerate = mesh_data(b.b);
  const Scene sc = parse_scene(base_scene(48, 40), "");
  const Image ia = render_scene(device(), sc, wedges).image, ib = render_scene(device(), sc, degenerate).image;
  EXPECT_GT(test::mean_alpha(ia), 0.05);
  EXPECT_TRUE(same_rgba(ia, ib)) << "the same faces, so the same image";
  test::expect_reference_tolerance(test::versus_reference(sc, degenerate));
}

TEST(UnstructuredRender, TetrahedraMatchTheReference) {
  const SceneData d = mesh_data(tets(4).b);
  for (const char* model : {"preintegrated", "averaged", "exact"}) {
    SCOPED_TRACE(model);
    json j = base_scene(40, 36);
    j["render"]["optical_model"] = model;
    reference::ReferenceStats rs;
    const test::VersusReference v = test::versus_reference(parse_scene(j, ""), d, &rs);
    EXPECT_GT(test::mean_alpha(v.reference), 0.05);
    test::expect_reference_tolerance(v);
    EXPECT_EQ(rs.odd_samples, 0u) << "every ray crosses the closed surface an even number of times";
    for (size_t p = 0; p < v.reference.n.size(); ++p) ASSERT_EQ(v.kernel.n[p], v.reference.n[p]) << "pixel " << p;
  }
}

TEST(UnstructuredRender, ANonConvexMeshShowsEmptySpaceBetweenItsParts) {
  // Two separate boxes of tetrahedra side by side: rays between them see nothing.
  MeshBuilder left = tets(3);
  MeshBuilder m = left;
  const size_t offset = m.b.x.size();
  for (size_t i = 0; i < offset; ++i) m.node(left.b.x[i] + 1.6, left.b.y[i], left.b.z[i]);
  const size_t cells = size_t(left.b.cell_count());
  for (size_t c = 0; c < cells; ++c) {
    std::vector<int64_t> nodes;
    for (int64_t k = left.b.cell_offsets[c]; k < left.b.cell_offsets[c + 1]; ++k)
      nodes.push_back(left.b.connectivity[size_t(k)] + int64_t(offset));
    m.cell(10, nodes);
  }
  const SceneData d = mesh_data(m.b);
  json j = base_scene(64, 32);
  j["camera"] = {{"position", {1.3, 0.5, 5}}, {"focal_point", {1.3, 0.5, 0.5}}, {"view_up", {0, 1, 0}},
                 {"parallel_scale", 0.8}};
  const test::VersusReference v = test::versus_reference(parse_scene(j, ""), d);
  test::expect_reference_tolerance(v);
  // The gap, x in (1.05, 1.55), sits at pixel columns around the image centre.
  const Image& k = v.kernel;
  EXPECT_EQ(k.rgba[4 * (size_t(16) * 64 + 32) + 3], 0.0f) << "between the parts";
  EXPECT_GT(k.rgba[4 * (size_t(16) * 64 + 12) + 3], 0.0f) << "the left part";
  EXPECT_GT(k.rgba[4 * (size_t(16) * 64 + 52) + 3], 0.0f) << "the right part";
}

TEST(UnstructuredRender, StructuredAndUnstructuredBlocksMixInOneScene) {
  MeshBuilder m = tets(3);
  StructuredBlock s;
  s.ni = s.nj = s.nk = 4;
  for (int k = 0; k < 4; ++k)
    for (int jj = 0; jj < 4; ++jj)
      for (int i = 0; i < 4; ++i) {
        s.x.push_back(1.2 + i / 3.0);
        s.y.push_back(jj / 3.0);
        s.z.push_back(k / 3.0);
      }
  SceneData d = mesh_data(m.b);
  d.blocks.push_back({s, field(s.x, s.y, s.z), "(test grid)"});
  json j = base_scene(56, 32);
  j["camera"] = {{"position", {2.0, 1.5, 4}}, {"focal_point", {1.1, 0.5, 0.5}}, {"view_up", {0, 1, 0}},
                 {"parallel_scale", 0.9}};
  const test::VersusReference v = test::versus_reference(parse_scene(j, ""), d);
  EXPECT_GT(test::mean_alpha(v.reference), 0.05);
  test::expect_reference_tolerance(v);
}

// Every mesh file of ../shared/data: the device finds the host reference's
// faces of each unstructured block (same nodes, same order, same kinds), and
// the automatic view of the file's default scalar renders like the host
// reference.
TEST(UnstructuredShared, EverySharedMeshHasTheReferenceFacesAndRendersLikeTheReference) {
  if (!test::shared_available()) GTEST_SKIP() << "needs ../shared/data";
  for (const char* file : {"unstructured/AngularSector.vtk", "unstructured/PentaHexa.vtk", "unstructured/can.vtu",
                           "unstructured/hexa.vtk", "unstructured/notch_disp.vtu", "unstructured/SampleStructGrid.vtk",
                           "cgns/multi.cgns"}) {
    SCOPED_TRACE(file);
    json j = {{"data", {{"grid", test::shared_path(std::string("data/") + file)}}},
              {"image", {{"width", 40}, {"height", 40}}},
              {"transfer_function",
               {{"color", json::array({json::array({0, 0.1, 0.3, 1}), json::array({1, 1, 0.7, 0.1})})},
                {"opacity", json::array({json::array({0, 0.2}), json::array({1, 0.8})})}}}};
    const Scene scene = parse_scene(j, "");
    const SceneData d = load_scene_data(scene);
    // SampleStructGrid and multi.cgns are structured: their faces are the
    // structured source's, checked in structured_faces_test.
    for (const DataBlock& b : d.blocks)
      if (const auto* u = std::get_if<UnstructuredBlock>(&b.geometry)) expect_faces_match_reference(*u);
    const test::VersusReference v = test::versus_reference(scene, d);
    EXPECT_GT(test::mean_alpha(v.reference), 0.01) << "the mesh shows (multi.cgns edge-on: a strip)";
    test::expect_reference_tolerance(v);
  }
}
