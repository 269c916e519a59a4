// Embedded geometry files (io/geometry_reader): OBJ, STL (ASCII and binary)
// and PLY (ASCII and binary) through assimp, placed by scale, rotate and
// translate, polygons split from their smallest node; bad files refused
// naming the file and the element.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "gridlight/error.h"
#include "io/geometry_reader.h"
#include "test_util.h"

using namespace gridlight;

namespace {

GeometrySpec spec_for(const std::string& path) {
  GeometrySpec g;
  g.file = path;
  return g;
}

std::string error_of(const GeometrySpec& g) {
  try {
    read_geometry(g);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << g.file;
  return "";
}

// A unit square (quad) and a triangle above it, in the formats.
const char* kObj =
    "# a quad and a triangle; the triangle uses relative (negative) indices\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
    "f 1 2 3 4\n"
    "f -5 -4 -1\n";

std::string binary_stl(const std::vector<std::array<float, 9>>& tris) {
  std::string s(80, ' ');
  const uint32_t n = uint32_t(tris.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    const float normal[3] = {0, 0, 1};
    s.append(reinterpret_cast<const char*>(normal), 12);
    s.append(reinterpret_cast<const char*>(t.data()), 36);
    s.append(2, '\0');
  }
  return s;
}

}  // namespace

TEST(GeometryReader, ObjQuadsSplitFromTheirSmallestNodeAndRelativeIndicesResolve) {
  const std::string dir = test::temp_dir();
  test::write_file(dir + "/body.obj", kObj);
  const SurfaceMesh m = read_geometry(spec_for(dir + "/body.obj"));
  ASSERT_EQ(m.x.size(), 5u);
  ASSERT_EQ(m.triangles.size(), 9u);  // the quad as two triangles, then the triangle
  EXPECT_EQ((std::vector<uint32_t>(m.triangles.begin(), m.triangles.begin() + 6)),
            (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}))
      << "a quad splits along the diagonal from its smallest node";
  EXPECT_EQ(m.origin, dir + "/body.obj");
  EXPECT_EQ(m.color, (std::array<double, 3>{0.8, 0.8, 0.8}));
}

TEST(GeometryReader, PlacementIsScaleThenRotateThenTranslate) {
  const std::string dir = test::temp_dir();
  test::write_file(dir + "/p.obj", "v 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n");
  GeometrySpec g = spec_for(dir + "/p.obj");
  g.scale = {2, 3, 4};
  g.rotate = {0, 0, 90};  // about z: x -> y
  g.translate = {10, 20, 30};
  g.color = {0.1, 0.2, 0.3};
  const SurfaceMesh m = read_geometry(g);
  ASSERT_EQ(m.x.size(), 3u);
  // (1,0,0) -> scale (2,0,0) -> rotate (0,2,0) -> translate (10,22,30)
  EXPECT_NEAR(m.x[0], 10, 1e-12);
  EXPECT_NEAR(m.y[0], 22, 1e-12);
  EXPECT_NEAR(m.z[0], 30, 1e-12);
  // (0,1,0) -> (0,3,0) -> (-3,0,0) -> (7,20,30)
  EXPECT_NEAR(m.x[1], 7, 1e-12);
  EXPECT_NEAR(m.y[1], 20, 1e-12);
  // Rx then Ry then Rz: (0,0,1) with rotate (90, 0, 0) goes to (0,-1,0).
  GeometrySpec rx = spec_for(dir + "/p.obj");
  rx.rotate = {90, 0, 0};
  const SurfaceMesh r = read_geometry(rx);
  EXPECT_NEAR(r.y[2], -1, 1e-12);
  EXPECT_NEAR(r.z[2], 0, 1e-12);
  EXPECT_EQ(m.color, g.color);
}

TEST(GeometryReader, StlAsciiAndBinaryAndPlyAsciiAndBinaryGiveTheSameTriangles) {
  const std::string dir = test::temp_dir();
  test::write_file(dir + "/a.stl",
                   "solid t\n"
                   " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n  endloop\n"
                   " endfacet\n"
                   " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n"
                   " endfacet\n"
                   "endsolid t\n");
  test::write_file(dir + "/b.stl", binary_stl({{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0}}));
  test::write_file(dir + "/c.ply",
                   "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                   "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                   "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  {
    std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    const float v[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    ply.append(reinterpret_cast<const char*>(v), sizeof v);
    ply.push_back(char(4));
    const int32_t idx[4] = {0, 1, 2, 3};
    ply.append(reinterpret_cast<const char*>(idx), sizeof idx);
    test::write_file(dir + "/d.ply", ply);
  }
  for (const char* f : {"a.stl", "b.stl", "c.ply", "d.ply"}) {
    SCOPED_TRACE(f);
    const SurfaceMesh m = read_geometry(spec_for(dir + "/" + f));
    EXPECT_EQ(m.x.size(), 4u) << "identical vertices joined: the two triangles share an edge";
    ASSERT_EQ(m.triangles.size(), 6u);
    double area = 0;
    for (size_t t = 0; t < 6; t += 3) {
      const uint32_t a = m.triangles[t], b = m.triangles[t + 1], c = m.triangles[t + 2];
      area += 0.5 * std::fabs((m.x[b] - m.x[a]) * (m.y[c] - m.y[a]) - (m.y[b] - m.y[a]) * (m.x[c] - m.x[a]));
    }
    EXPECT_NEAR(area, 1.0, 1e-6) << "the unit square";
  }
}

TEST(GeometryReader, BadFilesAreRefusedNamingTheFileAndTheElement) {
  const std::string dir = test::temp_dir();
  test::write_file(dir + "/range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
  std::string m = error_of(spec_for(dir + "/range.obj"));
  EXPECT_EQ(m.rfind(dir + "/range.obj: line 5: face index 9 is out of range", 0), 0u) << m;
  test::write_file(dir + "/none.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n");
  m = error_of(spec_for(dir + "/none.obj"));
  EXPECT_NE(m.find("none.obj"), std::string::npos) << m;
  test::write_file(dir + "/nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
  m = error_of(spec_for(dir + "/nan.obj"));
  EXPECT_NE(m.find("nan.obj"), std::string::npos) << m;
  test::write_file(dir + "/body.gltf", "{}");
  m = error_of(spec_for(dir + "/body.gltf"));
  EXPECT_NE(m.find("OBJ, STL or PLY"), std::string::npos) << m;
  test::write_file(dir + "/broken.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0");
  m = error_of(spec_for(dir + "/broken.stl"));
  EXPECT_EQ(m.rfind(dir + "/broken.stl: ", 0), 0u) << m;
  m = error_of(spec_for(dir + "/missing.obj"));
  EXPECT_NE(m.find("missing.obj: cannot open file"), std::string::npos) << m;
}

namespace {

std::string corpus_input(const std::string& target, const std::string& name) {
  return test::read_file(std::string(GRIDLIGHT_SOURCE_DIR) + "/tests/fuzz/corpus/" + target + "/" + name);
}

// Found by tests/fuzz/fuzz_geometry (issue 11): assimp 5.2 loops forever on
// these PLY headers (a property with no name; a line that is not PLY). Now
// the header is checked first and refused, naming the line (or the
// missing end_header line).
TEST(GeometryReader, PlyHeadersThatHangAssimpAreRefusedNamingTheLine) {
  for (const char* name : {"timeout-ply-header-loop.bin", "timeout-ply-bad-property.bin"}) {
    const std::string bytes = corpus_input("geometry", name).substr(1);  // after the selector byte
    try {
      read_geometry_bytes(bytes, "hang.ply", {});
      FAIL() << name << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("hang.ply: PLY header"), std::string::npos) << e.what();
    }
  }
  // An element count the file cannot hold is refused before assimp allocates it.
  const std::string big = "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n0 0 0\n";
  EXPECT_NE(test::input_error_of([&] { read_geometry_bytes(big, "big.ply", {}); }).find("truncated or damaged"),
            std::string::npos);
  // The seeds' good PLY still reads.
  EXPECT_EQ(read_geometry_bytes(corpus_input("geometry", "quad.ply").substr(1), "quad.ply", {}).triangles.size(), 6u);
}

}  // namespace
