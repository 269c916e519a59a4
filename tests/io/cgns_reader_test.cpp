// CGNS reader tests: the shared multi.cgns checked against its arrays read raw
// through libcgns here, and small files written here through libcgns itself
// (ADF and HDF5), one per feature and one per refusal.
#include "io/cgns_reader.h"

#include <cgns_io.h>
#include <cgnslib.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "gridlight/error.h"
#include "io/cgns_test_writer.h"
#include "test_util.h"

// Under AddressSanitizer, libcgns's and assimp's own leaks are suppressed in
// tests/test_util.cpp (every test binary) and cli/main.cpp (the tool).

namespace gridlight {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

using test::input_error_of;

using test::ok;
using test::Writer;


// The unit cube's corners (node order of a HEXA_8: bottom 1-4, top 5-8) and
// an apex above it for a tetrahedron on its top face.
struct Nodes {
  std::vector<double> x, y, z;
};
Nodes cube_and_apex() {
  return {{0, 1, 1, 0, 0, 1, 1, 0, 0.5}, {0, 0, 1, 1, 0, 0, 1, 1, 0.5}, {0, 0, 0, 0, 1, 1, 1, 1, 2}};
}

const UnstructuredBlock& unstructured_of(const MeshBlock& b) { return std::get<UnstructuredBlock>(b.geometry); }
const StructuredBlock& structured_of(const MeshBlock& b) { return std::get<StructuredBlock>(b.geometry); }

std::vector<int64_t> cell_nodes(const UnstructuredBlock& u, int64_t c) {
  return {u.connectivity.begin() + u.cell_offsets[size_t(c)], u.connectivity.begin() + u.cell_offsets[size_t(c + 1)]};
}

std::string notes_text(const MeshFile& f) {
  std::string all;
  for (const auto& n : f.notes) all += n + "\n";
  return all;
}

// A small valid unstructured file (one hexahedron), for the refusals.
void write_one_hexahedron(const std::string& path, int file_type) {
  Writer w(path, file_type);
  const int b = w.base("Base");
  const int z = w.unstructured(b, "Zone", 8, 1);
  const Nodes n = cube_and_apex();
  w.coords(b, z, {n.x.begin(), n.x.end() - 1}, {n.y.begin(), n.y.end() - 1}, {n.z.begin(), n.z.end() - 1});
  w.section(b, z, "Hexes", HEXA_8, 1, 1, {1, 2, 3, 4, 5, 6, 7, 8});
}

// --- The shared multi.cgns ----------------------------------------------------

// What multi.cgns holds, by inspection with libcgns (cg_zone_read, cg_nsols,
// cg_sol_info, cg_rind_read): one base "Base" (cell and physical dimension 3)
// with four thin structured zones (2 nodes in i) and, contrary to the issue
// that asked for this reader, one cell-centred FlowSolution per zone with 8
// fields, stored with one rind plane on each j and k side.
struct MultiZone {
  const char* name;
  int ni, nj, nk;
};
const MultiZone kMultiZones[4] = {
    {"Zone   1", 2, 123, 25}, {"Zone   2", 2, 275, 45}, {"Zone   3", 2, 289, 29}, {"Zone   4", 2, 321, 17}};
const char* const kMultiFields[8] = {
    "Density",       "MomentumX",         "MomentumY",         "MomentumZ", "EnergyStagnationDensity",
    "ViscosityEddy", "TurbulentDistance", "TurbulentSANuTilde"};

// The raw DataArray under zone z's node `parent` ("GridCoordinates_t" or
// "FlowSolution_t", index 1) named `name`, with its dimensions and rind.
struct RawArray {
  std::vector<double> values;
  int dims[3] = {1, 1, 1};
  int rind[6] = {0, 0, 0, 0, 0, 0};
};
RawArray read_raw(int fn, int z, const char* parent, const char* name) {
  RawArray a;
  ok(cg_goto(fn, 1, "Zone_t", z, parent, 1, "end"));
  if (cg_rind_read(a.rind) != CG_OK) std::fill(a.rind, a.rind + 6, 0);
  int narrays = 0;
  ok(cg_narrays(&narrays));
  for (int i = 1; i <= narrays; ++i) {
    char an[33];
    DataType_t type;
    int ndim;
    cgsize_t dims[12];
    ok(cg_array_info(i, an, &type, &ndim, dims));
    if (std::string(an) != name) continue;
    size_t n = 1;
    for (int d = 0; d < ndim; ++d) {
      a.dims[d] = int(dims[d]);
      n *= size_t(dims[d]);
    }
    a.values.resize(n);
    ok(cg_array_read_as(i, RealDouble, a.values.data()));
    return a;
  }
  throw std::runtime_error(std::string("no array ") + name);
}

TEST(CgnsReader, SharedMultiHoldsFourThinStructuredZonesWithACellCentredSolution) {
  if (!test::shared_available()) GTEST_SKIP() << "no shared data";
  const std::string path = test::shared_path("data/cgns/multi.cgns");
  if (!fs::exists(path)) GTEST_SKIP() << "no " << path;
  const MeshFile file = read_cgns_file(path);
  EXPECT_EQ(file.layout, "CGNS (ADF)");
  EXPECT_TRUE(file.notes.empty()) << notes_text(file);
  EXPECT_TRUE(file.warnings.empty());
  EXPECT_EQ(file.active_scalars, "");
  ASSERT_EQ(file.blocks.size(), 4u);

  int fn;
  ok(cg_open(path.c_str(), CG_MODE_READ, &fn));
  struct Close {
    int fn;
    ~Close() { cg_close(fn); }
  } close{fn};
  int nbases = 0, nzones = 0, cell_dim = 0, phys_dim = 0;
  char base_name[33];
  ok(cg_nbases(fn, &nbases));
  ok(cg_base_read(fn, 1, base_name, &cell_dim, &phys_dim));
  ok(cg_nzones(fn, 1, &nzones));
  EXPECT_EQ(nbases, 1);
  EXPECT_EQ(std::string(base_name), "Base");
  EXPECT_EQ(cell_dim, 3);
  EXPECT_EQ(nzones, 4);

  for (int z = 0; z < 4; ++z) {
    SCOPED_TRACE(kMultiZones[z].name);
    const MeshBlock& block = file.blocks[size_t(z)];
    EXPECT_EQ(block.name, std::string("Base/") + kMultiZones[z].name);
    ASSERT_TRUE(std::holds_alternative<StructuredBlock>(block.geometry));
    const StructuredBlock& s = structured_of(block);
    EXPECT_EQ(s.ni, kMultiZones[z].ni);
    EXPECT_EQ(s.nj, kMultiZones[z].nj);
    EXPECT_EQ(s.nk, kMultiZones[z].nk);
    EXPECT_TRUE(s.iblank.empty());

    // The same sizes from libcgns, and the coordinates from the raw arrays.
    char zone_name[33];
    cgsize_t size[9];
    ok(cg_zone_read(fn, 1, z + 1, zone_name, size));
    EXPECT_EQ(std::string(zone_name), kMultiZones[z].name);
    EXPECT_EQ(size[0], s.ni);
    EXPECT_EQ(size[1], s.nj);
    EXPECT_EQ(size[2], s.nk);
    const char* coord_names[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
    const std::vector<double>* coords[3] = {&s.x, &s.y, &s.z};
    for (int d = 0; d < 3; ++d) {
      const RawArray raw = read_raw(fn, z + 1, "GridCoordinates_t", coord_names[d]);
      EXPECT_EQ(raw.dims[0], s.ni);
      EXPECT_EQ(raw.dims[1], s.nj);
      EXPECT_EQ(raw.dims[2], s.nk);
      EXPECT_EQ(*coords[d], raw.values) << coord_names[d];
    }

    // One cell-centred solution: 8 fields of (ni-1)(nj-1)(nk-1) values, i
    // fastest, the rind planes (0 in i, 1 each side in j and k) left out.
    int nsols = 0;
    ok(cg_nsols(fn, 1, z + 1, &nsols));
    EXPECT_EQ(nsols, 1);
    EXPECT_TRUE(block.point_fields.empty());
    ASSERT_EQ(block.cell_fields.size(), 8u);
    const int ci = s.ni - 1, cj = s.nj - 1, ck = s.nk - 1;
    for (int f = 0; f < 8; ++f) {
      const MeshField& field = block.cell_fields[size_t(f)];
      EXPECT_EQ(field.name, kMultiFields[f]);
      EXPECT_EQ(field.components, 1);
      ASSERT_EQ(field.values.size(), size_t(ci) * cj * ck);
      const RawArray raw = read_raw(fn, z + 1, "FlowSolution_t", kMultiFields[f]);
      const int r[6] = {raw.rind[0], raw.rind[1], raw.rind[2], raw.rind[3], raw.rind[4], raw.rind[5]};
      EXPECT_EQ(r[0] + r[1], 0);
      EXPECT_EQ(r[2], 1);
      EXPECT_EQ(r[3], 1);
      EXPECT_EQ(r[4], 1);
      EXPECT_EQ(r[5], 1);
      ASSERT_EQ(raw.dims[0], ci + r[0] + r[1]);
      ASSERT_EQ(raw.dims[1], cj + r[2] + r[3]);
      ASSERT_EQ(raw.dims[2], ck + r[4] + r[5]);
      size_t mismatches = 0;
      for (int k = 0; k < ck; ++k)
        for (int j = 0; j < cj; ++j)
          for (int i = 0; i < ci; ++i) {
            const size_t raw_at =
                size_t(i + r[0]) + size_t(raw.dims[0]) * (size_t(j + r[2]) + size_t(raw.dims[1]) * size_t(k + r[4]));
            if (field.values[size_t(i + ci * (j + cj * k))] != raw.values[raw_at]) ++mismatches;
          }
      EXPECT_EQ(mismatches, 0u) << field.name;
    }
  }
  // Plausible values: density near the freestream's 1 everywhere.
  const MeshField& density = file.blocks[0].cell_fields[0];
  const auto [lo, hi] = std::minmax_element(density.values.begin(), density.values.end());
  EXPECT_GT(*lo, 0.9);
  EXPECT_LT(*hi, 1.1);
}

TEST(CgnsReader, SharedMultiFromBytesEqualsFromDisk) {
  if (!test::shared_available()) GTEST_SKIP() << "no shared data";
  const std::string path = test::shared_path("data/cgns/multi.cgns");
  if (!fs::exists(path)) GTEST_SKIP() << "no " << path;
  const MeshFile disk = read_cgns_file(path);
  const MeshFile memory = read_cgns_bytes(test::read_file(path), "upload.cgns");
  ASSERT_EQ(memory.blocks.size(), disk.blocks.size());
  EXPECT_EQ(memory.layout, disk.layout);
  for (size_t b = 0; b < disk.blocks.size(); ++b) {
    EXPECT_EQ(memory.blocks[b].name, disk.blocks[b].name);
    EXPECT_EQ(structured_of(memory.blocks[b]).z, structured_of(disk.blocks[b]).z);
    ASSERT_EQ(memory.blocks[b].cell_fields.size(), disk.blocks[b].cell_fields.size());
    EXPECT_EQ(memory.blocks[b].cell_fields[7].values, disk.blocks[b].cell_fields[7].values);
  }
}

TEST(CgnsReader, TruncatedSharedMultiIsRefusedWithTheFileNamed) {
  if (!test::shared_available()) GTEST_SKIP() << "no shared data";
  const std::string path = test::shared_path("data/cgns/multi.cgns");
  if (!fs::exists(path)) GTEST_SKIP() << "no " << path;
  const std::string bytes = test::read_file(path);
  for (size_t keep : {bytes.size() / 2, size_t(1000), size_t(10)}) {
    SCOPED_TRACE(keep);
    const std::string cut = test::temp_dir() + "/multi-cut.cgns";
    test::write_file(cut, bytes.substr(0, keep));
    const std::string e = input_error_of([&] { read_cgns_file(cut); });
    EXPECT_EQ(e.rfind(cut + ": ", 0), 0u) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

// --- Hand-made files ---------------------------------------------------------

// A 3x4x5 structured zone: x = i, y = 2j, z = 3k + 0.5 (z stored as float),
// a vertex solution (p = i + 10j + 100k; T as float), a cell-centred one
// whose "p" clashes and becomes "CellSol/p" (vol = i + 10j + 100k over the
// 2x3x4 cells), and a face-centred one that is skipped.
void write_structured(const std::string& path, int file_type) {
  Writer w(path, file_type);
  const int b = w.base("Base");
  const int z = w.structured(b, "Block", 3, 4, 5);
  std::vector<double> x, y, zz, p, t, vol;
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 3; ++i) {
        x.push_back(i);
        y.push_back(2 * j);
        zz.push_back(3 * k + 0.5);
        p.push_back(i + 10 * j + 100 * k);
        t.push_back(0.25 * (i + j + k));
      }
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 2; ++i) vol.push_back(i + 10 * j + 100 * k);
  w.coord(b, z, "CoordinateX", x);
  w.coord(b, z, "CoordinateY", y);
  w.coord_single(b, z, "CoordinateZ", zz);
  const int s1 = w.solution(b, z, "FlowSolution", Vertex);
  w.field(b, z, s1, "p", p);
  w.field_single(b, z, s1, "T", t);
  const int s2 = w.solution(b, z, "CellSol", CellCenter);
  w.field(b, z, s2, "p", vol);
  w.field(b, z, s2, "vol", vol);
  w.solution(b, z, "Faces", IFaceCenter);
}

TEST(CgnsReader, StructuredZoneWithVertexAndCellCentredFieldsInAdfAndHdf5) {
  for (int file_type : {CG_FILE_ADF, CG_FILE_HDF5}) {
    SCOPED_TRACE(file_type);
    const std::string path = test::temp_dir() + "/structured.cgns";
    write_structured(path, file_type);
    const MeshFile file = read_cgns_file(path);
    EXPECT_EQ(file.layout, file_type == CG_FILE_ADF ? "CGNS (ADF)" : "CGNS (HDF5)");
    ASSERT_EQ(file.blocks.size(), 1u);
    const MeshBlock& block = file.blocks[0];
    EXPECT_EQ(block.name, "Base/Block");
    const StructuredBlock& s = structured_of(block);
    ASSERT_EQ(s.ni, 3);
    ASSERT_EQ(s.nj, 4);
    ASSERT_EQ(s.nk, 5);
    ASSERT_EQ(s.x.size(), 60u);
    for (int k = 0; k < 5; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 3; ++i) {
          const size_t n = size_t(s.node_index(i, j, k));
          EXPECT_EQ(s.x[n], i);
          EXPECT_EQ(s.y[n], 2 * j);
          EXPECT_EQ(s.z[n], 3 * k + 0.5);
        }
    ASSERT_EQ(block.point_fields.size(), 2u);
    EXPECT_EQ(block.point_fields[0].name, "p");
    EXPECT_EQ(block.point_fields[1].name, "T");
    ASSERT_EQ(block.point_fields[0].values.size(), 60u);
    EXPECT_EQ(block.point_fields[0].values[size_t(s.node_index(2, 3, 4))], 432);
    EXPECT_EQ(block.point_fields[0].values[size_t(s.node_index(1, 0, 2))], 201);
    EXPECT_EQ(block.point_fields[1].values[size_t(s.node_index(2, 1, 3))], 1.5);
    ASSERT_EQ(block.cell_fields.size(), 2u);
    EXPECT_EQ(block.cell_fields[0].name, "CellSol/p");
    EXPECT_EQ(block.cell_fields[1].name, "vol");
    ASSERT_EQ(block.cell_fields[1].values.size(), 24u);
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 2; ++i)
          EXPECT_EQ(block.cell_fields[1].values[size_t(i + 2 * (j + 3 * k))], i + 10 * j + 100 * k);
    ASSERT_EQ(file.notes.size(), 1u) << notes_text(file);
    EXPECT_TRUE(contains(file.notes[0], "solution 'Faces'")) << file.notes[0];
    EXPECT_TRUE(contains(file.notes[0], "IFaceCenter")) << file.notes[0];
  }
}

// Two sections, written out of element-number order: "Hexes" holds element 2
// (the cube), "Tets" element 1 (the cube's top face to the apex). Cells come
// in section order; cell-centred data is by element number.
TEST(CgnsReader, UnstructuredZoneWithTetraAndHexaSections) {
  const std::string path = test::temp_dir() + "/tet_hex.cgns";
  {
    Writer w(path, CG_FILE_HDF5);
    const int b = w.base("Base");
    const int z = w.unstructured(b, "Mesh", 9, 2);
    const Nodes n = cube_and_apex();
    w.coords(b, z, n.x, n.y, n.z);
    w.section(b, z, "Hexes", HEXA_8, 2, 2, {1, 2, 3, 4, 5, 6, 7, 8});
    w.section(b, z, "Tets", TETRA_4, 1, 1, {5, 6, 7, 9});
    const int sv = w.solution(b, z, "Nodal", Vertex);
    w.field(b, z, sv, "height", n.z);
    const int sc = w.solution(b, z, "Cells", CellCenter);
    w.field(b, z, sc, "element", {1.0, 2.0});
  }
  const MeshFile file = read_cgns_file(path);
  EXPECT_EQ(file.layout, "CGNS (HDF5)");
  EXPECT_TRUE(file.notes.empty()) << notes_text(file);
  ASSERT_EQ(file.blocks.size(), 1u);
  EXPECT_EQ(file.blocks[0].name, "Base/Mesh");
  const UnstructuredBlock& u = unstructured_of(file.blocks[0]);
  EXPECT_EQ(u.node_count(), 9);
  EXPECT_EQ(u.x, cube_and_apex().x);
  EXPECT_EQ(u.z, cube_and_apex().z);
  ASSERT_EQ(u.cell_count(), 2);
  EXPECT_EQ(u.cell_types, (std::vector<uint8_t>{12, 10}));
  EXPECT_EQ(u.cell_offsets, (std::vector<int64_t>{0, 8, 12}));
  EXPECT_EQ(cell_nodes(u, 0), (std::vector<int64_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(cell_nodes(u, 1), (std::vector<int64_t>{4, 5, 6, 8}));
  ASSERT_EQ(file.blocks[0].point_fields.size(), 1u);
  EXPECT_EQ(file.blocks[0].point_fields[0].values, cube_and_apex().z);
  ASSERT_EQ(file.blocks[0].cell_fields.size(), 1u);
  EXPECT_EQ(file.blocks[0].cell_fields[0].name, "element");
  EXPECT_EQ(file.blocks[0].cell_fields[0].values, (std::vector<double>{2.0, 1.0}));
}

// One MIXED section: a tetrahedron, a pyramid, a wedge, a hexahedron and a
// triangle (skipped with a note); node ids written here from 1.
TEST(CgnsReader, MixedSectionGivesEachElementItsType) {
  const std::string path = test::temp_dir() + "/mixed.cgns";
  {
    Writer w(path, CG_FILE_ADF);
    const int b = w.base("Base");
    const int z = w.unstructured(b, "Zone", 12, 4);
    std::vector<double> x, y, zz;
    for (int i = 0; i < 12; ++i) {
      x.push_back(i % 2);
      y.push_back((i / 2) % 2);
      zz.push_back(i / 4);
    }
    w.coords(b, z, x, y, zz);
    const std::vector<cgsize_t> data = {TETRA_4, 1, 2,      3, 5, PYRA_5, 1, 2, 4,  3,  5,  PENTA_6, 1, 2, 3, 5,
                                        6,       7, HEXA_8, 5, 6, 8,      7, 9, 10, 12, 11, TRI_3,   1, 2, 3};
    w.poly_section(b, z, "Mixed", MIXED, 1, 5, data, {0, 5, 11, 18, 27, 31});
    const int sc = w.solution(b, z, "Cells", CellCenter);
    w.field(b, z, sc, "id", {10, 20, 30, 40});
  }
  const MeshFile file = read_cgns_file(path);
  ASSERT_EQ(file.blocks.size(), 1u);
  const UnstructuredBlock& u = unstructured_of(file.blocks[0]);
  EXPECT_EQ(u.cell_types, (std::vector<uint8_t>{10, 14, 13, 12}));
  EXPECT_EQ(u.cell_offsets, (std::vector<int64_t>{0, 4, 9, 15, 23}));
  EXPECT_EQ(cell_nodes(u, 0), (std::vector<int64_t>{0, 1, 2, 4}));
  EXPECT_EQ(cell_nodes(u, 1), (std::vector<int64_t>{0, 1, 3, 2, 4}));
  EXPECT_EQ(cell_nodes(u, 2), (std::vector<int64_t>{0, 1, 2, 4, 5, 6}));
  EXPECT_EQ(cell_nodes(u, 3), (std::vector<int64_t>{4, 5, 7, 6, 8, 9, 11, 10}));
  // The triangle is element 5, after the four cells: the cell data fits them.
  ASSERT_EQ(file.blocks[0].cell_fields.size(), 1u);
  EXPECT_EQ(file.blocks[0].cell_fields[0].values, (std::vector<double>{10, 20, 30, 40}));
  ASSERT_EQ(file.notes.size(), 1u) << notes_text(file);
  EXPECT_TRUE(contains(file.notes[0], "section 'Mixed'")) << file.notes[0];
  EXPECT_TRUE(contains(file.notes[0], "1 lower-dimension element skipped")) << file.notes[0];
}

// Quadratic elements are read through their corners, which lead the node
// list in CGNS as in VTK. The node ids are written reversed (n..1), so the
// corners read must be the first ids written, not 0..corners-1.
TEST(CgnsReader, QuadraticElementsAreReadThroughTheirCorners) {
  struct Case {
    ElementType_t type;
    int npe, vtk, corners;
  };
  const Case cases[] = {{HEXA_20, 20, 12, 8}, {HEXA_27, 27, 12, 8},  {TETRA_10, 10, 10, 4}, {PYRA_13, 13, 14, 5},
                        {PYRA_14, 14, 14, 5}, {PENTA_15, 15, 13, 6}, {PENTA_18, 18, 13, 6}};
  for (const Case& c : cases) {
    SCOPED_TRACE(cg_ElementTypeName(c.type));
    const std::string path = test::temp_dir() + "/quadratic.cgns";
    {
      Writer w(path, CG_FILE_ADF);
      const int b = w.base("Base");
      const int z = w.unstructured(b, "Zone", c.npe, 1);
      std::vector<double> x(size_t(c.npe)), y(size_t(c.npe), 0.0), zz(size_t(c.npe), 0.0);
      for (int i = 0; i < c.npe; ++i) x[size_t(i)] = i;
      w.coords(b, z, x, y, zz);
      std::vector<cgsize_t> nodes;
      for (int i = c.npe; i >= 1; --i) nodes.push_back(i);
      w.section(b, z, "Quadratic", c.type, 1, 1, nodes);
    }
    const MeshFile file = read_cgns_file(path);
    ASSERT_EQ(file.blocks.size(), 1u);
    const UnstructuredBlock& u = unstructured_of(file.blocks[0]);
    EXPECT_EQ(u.node_count(), c.npe);  // mid-edge and face nodes stay nodes
    ASSERT_EQ(u.cell_count(), 1);
    EXPECT_EQ(u.cell_types[0], c.vtk);
    std::vector<int64_t> corners;
    for (int i = 0; i < c.corners; ++i) corners.push_back(c.npe - 1 - i);
    EXPECT_EQ(cell_nodes(u, 0), corners);
  }
}

// A boundary TRI_3 section, an NGON_n section and a 2D base are skipped, one
// note each; the tetrahedra stay.
TEST(CgnsReader, LowerDimensionSectionsAndBasesAreSkippedWithANote) {
  const std::string path = test::temp_dir() + "/with_wall.cgns";
  {
    Writer w(path, CG_FILE_HDF5);
    const int flat = w.base("Flat", 2, 2);
    const int fz = w.unstructured(flat, "Plate", 3, 1);
    w.coord(flat, fz, "CoordinateX", {0, 1, 0});
    w.coord(flat, fz, "CoordinateY", {0, 0, 1});
    w.section(flat, fz, "Tri", TRI_3, 1, 1, {1, 2, 3});
    const int b = w.base("Base");
    const int z = w.unstructured(b, "Zone", 5, 2);
    w.coords(b, z, {0, 1, 0, 0, 1}, {0, 0, 1, 0, 1}, {0, 0, 0, 1, 1});
    w.section(b, z, "Tets", TETRA_4, 1, 2, {1, 2, 3, 4, 2, 3, 4, 5});
    w.section(b, z, "Wall", TRI_3, 3, 4, {1, 2, 3, 2, 3, 5});
    w.poly_section(b, z, "Faces", NGON_n, 5, 5, {1, 2, 3}, {0, 3});
  }
  const MeshFile file = read_cgns_file(path);
  ASSERT_EQ(file.blocks.size(), 1u);
  EXPECT_EQ(file.blocks[0].name, "Base/Zone");
  EXPECT_EQ(unstructured_of(file.blocks[0]).cell_types, (std::vector<uint8_t>{10, 10}));
  ASSERT_EQ(file.notes.size(), 3u) << notes_text(file);
  EXPECT_TRUE(contains(file.notes[0], path + ": base 'Flat': cell dimension 2, 1 zone skipped")) << file.notes[0];
  EXPECT_TRUE(
      contains(file.notes[1], "base 'Base', zone 'Zone', section 'Wall' (TRI_3, 2 elements): 2D elements skipped"))
      << file.notes[1];
  EXPECT_TRUE(contains(file.notes[2], "section 'Faces' (NGON_n, 1 element)")) << file.notes[2];
}

TEST(CgnsReader, AFileWithoutA3DZoneIsRefused) {
  const std::string path = test::temp_dir() + "/flat.cgns";
  {
    Writer w(path, CG_FILE_ADF);
    const int b = w.base("Flat", 2, 3);
    const int z = w.unstructured(b, "Plate", 3, 1);
    w.coords(b, z, {0, 1, 0}, {0, 0, 1}, {0, 0, 0});
    w.section(b, z, "Tri", TRI_3, 1, 1, {1, 2, 3});
  }
  const std::string e = input_error_of([&] { read_cgns_file(path); });
  EXPECT_TRUE(contains(e, path + ": holds no 3D zone")) << e;
  EXPECT_TRUE(contains(e, "cell dimension 2")) << e;
}

TEST(CgnsReader, AnElementNodeOutOfRangeIsRefusedWithZoneSectionAndElement) {
  for (cgsize_t bad : {cgsize_t(6), cgsize_t(0)}) {
    SCOPED_TRACE(bad);
    const std::string path = test::temp_dir() + "/out_of_range.cgns";
    {
      Writer w(path, CG_FILE_ADF);
      const int b = w.base("Base");
      const int z = w.unstructured(b, "Zone", 5, 2);
      w.coords(b, z, {0, 1, 0, 0, 1}, {0, 0, 1, 0, 1}, {0, 0, 0, 1, 1});
      w.section(b, z, "Tets", TETRA_4, 1, 2, {1, 2, 3, 4, 2, 3, bad, 5});
    }
    const std::string e = input_error_of([&] { read_cgns_file(path); });
    EXPECT_EQ(e, path + ": base 'Base', zone 'Zone', section 'Tets' element 2: node " + std::to_string(bad) +
                     " is out of range 1..5");
  }
}

TEST(CgnsReader, ANonFiniteCoordinateIsRefusedWithTheZoneNamed) {
  const std::string path = test::temp_dir() + "/nan.cgns";
  {
    Writer w(path, CG_FILE_HDF5);
    const int b = w.base("Base");
    const int z = w.structured(b, "Block", 2, 2, 2);
    std::vector<double> x = {0, 1, 0, 1, 0, 1, 0, 1}, y = {0, 0, 1, 1, 0, 0, 1, 1}, zz = {0, 0, 0, 0, 1, 1, 1, 1};
    y[5] = std::nan("");
    w.coords(b, z, x, y, zz);
  }
  EXPECT_EQ(input_error_of([&] { read_cgns_file(path); }),
            path + ": base 'Base', zone 'Block': CoordinateY of node 5 (from 0) is NaN");
}

TEST(CgnsReader, CubicElementsAreRefusedNamingSectionAndElement) {
  const std::string path = test::temp_dir() + "/cubic.cgns";
  {
    Writer w(path, CG_FILE_ADF);
    const int b = w.base("Base");
    const int z = w.unstructured(b, "Zone", 20, 1);
    std::vector<double> x(20), zero(20, 0.0);
    std::vector<cgsize_t> nodes;
    for (int i = 0; i < 20; ++i) {
      x[size_t(i)] = i;
      nodes.push_back(i + 1);
    }
    w.coords(b, z, x, zero, zero);
    w.section(b, z, "Cubic", TETRA_20, 7, 7, nodes);
  }
  const std::string e = input_error_of([&] { read_cgns_file(path); });
  EXPECT_TRUE(
      contains(e, path + ": base 'Base', zone 'Zone', section 'Cubic' element 7: element type TETRA_20 is not read"))
      << e;
}

TEST(CgnsReader, AMissingFileIsRefusedWithItsName) {
  const std::string path = test::temp_dir() + "/nothing_here.cgns";
  const std::string e = input_error_of([&] { read_cgns_file(path); });
  EXPECT_EQ(e, path + ": cannot open file (No such file or directory)");
  const std::string dir = test::temp_dir();
  EXPECT_EQ(input_error_of([&] { read_cgns_file(dir); }), dir + ": cannot open file (not a regular file)");
}

TEST(CgnsReader, TruncatedFilesAreRefusedWithTheFileNamed) {
  for (int file_type : {CG_FILE_ADF, CG_FILE_HDF5}) {
    SCOPED_TRACE(file_type);
    const std::string whole = test::temp_dir() + "/whole.cgns";
    write_structured(whole, file_type);
    const std::string bytes = test::read_file(whole);
    ASSERT_GT(bytes.size(), 1000u);
    // 50 bytes after a failed ADF read: libcgns's ADF code would abort on it.
    for (size_t keep : {bytes.size() / 2, size_t(50), size_t(0)}) {
      SCOPED_TRACE(keep);
      const std::string cut = test::temp_dir() + "/cut.cgns";
      test::write_file(cut, bytes.substr(0, keep));
      const std::string e = input_error_of([&] { read_cgns_file(cut); });
      EXPECT_EQ(e.rfind(cut + ": ", 0), 0u) << e;
      EXPECT_TRUE(contains(e, "opening the file") || contains(e, "reading")) << e;
      EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    }
  }
}

TEST(CgnsReader, FilesThatAreNeitherHdf5NorAdfAreRefusedBeforeLibcgnsSeesThem) {
  const std::string path = test::temp_dir() + "/notes.cgns";
  test::write_file(path, std::string(300, 'x'));
  EXPECT_EQ(input_error_of([&] { read_cgns_file(path); }),
            path + ": opening the file: not a CGNS file (neither an HDF5 signature nor an ADF header)");
  test::write_file(path, "hello\n");
  EXPECT_EQ(input_error_of([&] { read_cgns_file(path); }),
            path + ": opening the file: not a CGNS file (6 bytes, no HDF5 signature, too short for an ADF header)");
}

// Bytes in memory: the same blocks; errors name the given name, never the
// temporary file, and the temporary file is gone afterwards.
TEST(CgnsReader, BytesAreReadThroughAPrivateTemporaryFileThatIsRemoved) {
  const std::string tmp = test::temp_dir();
  test::ScopedEnv env("TMPDIR", tmp.c_str());
  const std::string path = test::temp_dir() + "/structured.cgns";
  write_structured(path, CG_FILE_HDF5);
  const std::string bytes = test::read_file(path);
  const MeshFile disk = read_cgns_file(path);
  const MeshFile memory = read_cgns_bytes(bytes, "upload 7");
  ASSERT_EQ(memory.blocks.size(), 1u);
  EXPECT_EQ(memory.blocks[0].name, disk.blocks[0].name);
  EXPECT_EQ(structured_of(memory.blocks[0]).y, structured_of(disk.blocks[0]).y);
  EXPECT_EQ(memory.blocks[0].cell_fields[1].values, disk.blocks[0].cell_fields[1].values);
  ASSERT_EQ(memory.notes.size(), 1u);
  EXPECT_EQ(memory.notes[0].rfind("upload 7: ", 0), 0u) << memory.notes[0];
  EXPECT_TRUE(fs::is_empty(tmp));

  const std::string e = input_error_of([&] { read_cgns_bytes(bytes.substr(0, bytes.size() / 3), "upload 8"); });
  EXPECT_EQ(e.rfind("upload 8: ", 0), 0u) << e;
  EXPECT_FALSE(contains(e, "gridlight-cgns-")) << e;
  EXPECT_FALSE(contains(e, tmp)) << e;
  EXPECT_TRUE(fs::is_empty(tmp));
}

// libcgns 3.4 aborts the process when a message that names the file overflows
// its 200-byte buffer; long paths are opened through /proc/self/fd. A file
// written by a newer CGNS (4.x) is refused by this libcgns with such a message.
TEST(CgnsReader, LongPathsAndFilesOfANewerCgnsGiveOneLineErrors) {
  std::string dir = test::temp_dir();
  while (dir.size() < 260) dir += "/a_rather_long_directory_name_for_testing";
  fs::create_directories(dir);
  const std::string path = dir + "/hexahedron.cgns";
  write_one_hexahedron(path, CG_FILE_ADF);
  const MeshFile file = read_cgns_file(path);
  ASSERT_EQ(file.blocks.size(), 1u);
  EXPECT_EQ(unstructured_of(file.blocks[0]).cell_types, (std::vector<uint8_t>{12}));

  const std::string missing = dir + "/missing.cgns";
  EXPECT_EQ(input_error_of([&] { read_cgns_file(missing); }), missing + ": cannot open file (No such file or directory)");

  // Claim CGNS 4.2 in the file's CGNSLibraryVersion.
  int cgio;
  ok(cgio_open_file(path.c_str(), CG_MODE_MODIFY, CG_FILE_NONE, &cgio));
  double root, version;
  ok(cgio_get_root_id(cgio, &root));
  ok(cgio_get_node_id(cgio, root, "CGNSLibraryVersion", &version));
  const float v = 4.2f;
  ok(cgio_write_all_data(cgio, version, &v));
  ok(cgio_close_file(cgio));
  const std::string e = input_error_of([&] { read_cgns_file(path); });
  EXPECT_EQ(e.rfind(path + ": opening the file: ", 0), 0u) << e;
  EXPECT_TRUE(contains(e, "more recent version")) << e;
  EXPECT_FALSE(contains(e, "/proc/self/fd")) << e;
}

}  // namespace
}  // namespace gridlight

namespace gridlight {
namespace {

std::string corpus_file(const std::string& name) {
  return std::string(GRIDLIGHT_SOURCE_DIR) + "/tests/fuzz/corpus/cgns/" + name;
}

// Found by tests/fuzz/fuzz_cgns (issue 11). libcgns 3.4 asserts (aborting
// the process) on an ADF header whose size byte is not 'L' or 'B': now the
// header is checked first. And after failing to read a damaged node list
// it crashes in cg_close: now every read runs first in a forked child that
// never closes, and this process refuses the file with the child's message
// without running libcgns on it.
TEST(CgnsReader, DamagedFilesThatCrashLibcgnsAreRefusedInstead) {
  const std::string header = input_error_of([&] { read_cgns_file(corpus_file("crash-adf-os-size-assert.bin")); });
  EXPECT_TRUE(contains(header, "damaged ADF header")) << header;
  EXPECT_TRUE(contains(header, "size '\\x00'")) << header;
  const std::string nodes = input_error_of([&] { read_cgns_file(corpus_file("crash-cg-close-after-bad-children.bin")); });
  EXPECT_TRUE(contains(nodes, "crash-cg-close-after-bad-children.bin: ")) << nodes;
  EXPECT_FALSE(nodes.empty());
  // The seeds still read, through the child and then here.
  EXPECT_EQ(read_cgns_file(corpus_file("structured_adf.cgns")).blocks.size(), 1u);
  EXPECT_EQ(read_cgns_file(corpus_file("tetra_hdf5.cgns")).blocks.size(), 1u);
}

}  // namespace
}  // namespace gridlight
