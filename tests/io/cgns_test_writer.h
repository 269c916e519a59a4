#pragma once
// Writing small CGNS files through libcgns itself, for the CGNS reader's
// tests (tests/io/cgns_reader_test.cpp) and the fuzz seeds
// (tests/fuzz/make_cgns_seeds.cpp). Throws std::runtime_error on a libcgns
// failure.
#include <cgnslib.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace gridlight::test {

inline void ok(int rc) {
  if (rc != CG_OK) throw std::runtime_error(std::string("libcgns: ") + cg_get_error());
}


class Writer {
 public:
  Writer(const std::string& path, int file_type) {
    ok(cg_set_file_type(file_type));
    ok(cg_open(path.c_str(), CG_MODE_WRITE, &fn_));
  }
  ~Writer() { cg_close(fn_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  int base(const char* name, int cell_dim = 3, int phys_dim = 3) {
    int b;
    ok(cg_base_write(fn_, name, cell_dim, phys_dim, &b));
    return b;
  }
  int structured(int b, const char* name, int ni, int nj, int nk) {
    const cgsize_t size[9] = {ni, nj, nk, ni - 1, nj - 1, nk - 1, 0, 0, 0};
    int z;
    ok(cg_zone_write(fn_, b, name, size, Structured, &z));
    return z;
  }
  int unstructured(int b, const char* name, int nodes, int cells) {
    const cgsize_t size[3] = {nodes, cells, 0};
    int z;
    ok(cg_zone_write(fn_, b, name, size, Unstructured, &z));
    return z;
  }
  void coord(int b, int z, const char* name, const std::vector<double>& v) {
    int c;
    ok(cg_coord_write(fn_, b, z, RealDouble, name, v.data(), &c));
  }
  void coord_single(int b, int z, const char* name, const std::vector<double>& v) {
    std::vector<float> f(v.begin(), v.end());
    int c;
    ok(cg_coord_write(fn_, b, z, RealSingle, name, f.data(), &c));
  }
  void coords(int b, int z, const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& zz) {
    coord(b, z, "CoordinateX", x);
    coord(b, z, "CoordinateY", y);
    coord(b, z, "CoordinateZ", zz);
  }
  void section(int b, int z, const char* name, ElementType_t type, int start, int end,
               const std::vector<cgsize_t>& nodes) {
    int s;
    ok(cg_section_write(fn_, b, z, name, type, start, end, 0, nodes.data(), &s));
  }
  // MIXED, NGON_n and NFACE_n: nodes with offsets (this libcgns's layout).
  void poly_section(int b, int z, const char* name, ElementType_t type, int start, int end,
                    const std::vector<cgsize_t>& data, const std::vector<cgsize_t>& offsets) {
    int s;
    ok(cg_poly_section_write(fn_, b, z, name, type, start, end, 0, data.data(), offsets.data(), &s));
  }
  int solution(int b, int z, const char* name, GridLocation_t location) {
    int s;
    ok(cg_sol_write(fn_, b, z, name, location, &s));
    return s;
  }
  void field(int b, int z, int s, const char* name, const std::vector<double>& v) {
    int f;
    ok(cg_field_write(fn_, b, z, s, RealDouble, name, v.data(), &f));
  }
  void field_single(int b, int z, int s, const char* name, const std::vector<double>& v) {
    std::vector<float> f32(v.begin(), v.end());
    int f;
    ok(cg_field_write(fn_, b, z, s, RealSingle, name, f32.data(), &f));
  }

 private:
  int fn_ = -1;
};

}  // namespace gridlight::test
