// Writes the CGNS seeds of tests/fuzz/corpus/cgns/ through libcgns itself:
//   g++ -std=c++17 -Itests tests/fuzz/make_cgns_seeds.cpp -lcgns -o /tmp/make_cgns_seeds
//   /tmp/make_cgns_seeds tests/fuzz/corpus/cgns
// (the writer is the CgnsReader tests' own).
#include "io/cgns_test_writer.h"

using gridlight::test::Writer;

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string dir = argv[1];
  {
    // A structured 2x2x2 zone with a vertex field, ADF.
    Writer w(dir + "/structured_adf.cgns", CG_FILE_ADF);
    const int b = w.base("Base");
    const int z = w.structured(b, "Zone", 2, 2, 2);
    std::vector<double> x, y, zz, p;
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          x.push_back(i);
          y.push_back(j);
          zz.push_back(k);
          p.push_back(i + 2 * j + 4 * k);
        }
    w.coords(b, z, x, y, zz);
    const int s = w.solution(b, z, "Flow", Vertex);
    w.field(b, z, s, "Pressure", p);
  }
  {
    // An unstructured zone with one tetrahedron and a cell field, HDF5.
    Writer w(dir + "/tetra_hdf5.cgns", CG_FILE_HDF5);
    const int b = w.base("Base");
    const int z = w.unstructured(b, "Tets", 4, 1);
    w.coords(b, z, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1});
    w.section(b, z, "Cells", TETRA_4, 1, 1, {1, 2, 3, 4});
    const int s = w.solution(b, z, "Flow", CellCenter);
    w.field(b, z, s, "Density", {1.5});
  }
  return 0;
}
