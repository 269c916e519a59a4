#include "io/cgns_reader.h"

#include <cgnslib.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <new>
#include <utility>
#include <vector>

#include "gridlight/error.h"

namespace gridlight {
namespace {

// A zone of more nodes or cells than this is refused (node and cell indices
// must fit 32 bits further down the pipeline).
constexpr int64_t kMaxCount = (int64_t(1) << 31) - 1;

// libcgns 3.4 formats its messages with vsprintf into a 200-byte buffer; a
// message that names the file (a missing file, a file newer than the library)
// overflows it for a long path and the process aborts. Paths longer than this
// are therefore handed to libcgns as /proc/self/fd/N.
constexpr size_t kLongPath = 96;

std::mutex& cgns_mutex() {
  static std::mutex m;
  return m;
}

// libcgns prints its warnings to stdout unless a handler takes them; while a
// file is read they are collected here (under cgns_mutex).
std::vector<std::string>* g_library_warnings = nullptr;
void collect_library_message(int is_error, char* message) {
  if (is_error == 0 && g_library_warnings && message) g_library_warnings->push_back(message);
}

std::string quoted(const char* s) { return std::string("'") + s + "'"; }

// Shape of an element type: its dimension and, for the 3D types gridlight
// reads, the VTK type and how many corner nodes lead its node list (CGNS and
// VTK number the corners of these four shapes alike; mid-edge, mid-face and
// interior nodes follow and are dropped).
struct Shape {
  int dim = -1;      // -1: not a fixed-size element type (MIXED, NGON_n, NFACE_n, Null, UserDefined)
  int vtk_type = 0;  // 0: a 3D type gridlight does not read (cubic and quartic)
  int corners = 0;
};

// clang-format off
Shape shape_of(int type) {
  switch (ElementType_t(type)) {
    case NODE: return {0, 0, 0};
    case BAR_2: case BAR_3: case BAR_4: case BAR_5: return {1, 0, 0};
    case TRI_3: case TRI_6: case TRI_9: case TRI_10: case TRI_12: case TRI_15:
    case QUAD_4: case QUAD_8: case QUAD_9: case QUAD_12: case QUAD_16: case QUAD_P4_16: case QUAD_25:
      return {2, 0, 0};
    case TETRA_4: case TETRA_10: return {3, 10, 4};
    case PYRA_5: case PYRA_13: case PYRA_14: return {3, 14, 5};
    case PENTA_6: case PENTA_15: case PENTA_18: return {3, 13, 6};
    case HEXA_8: case HEXA_20: case HEXA_27: return {3, 12, 8};
    case TETRA_16: case TETRA_20: case TETRA_22: case TETRA_34: case TETRA_35:
    case PYRA_21: case PYRA_29: case PYRA_30: case PYRA_P4_29: case PYRA_50: case PYRA_55:
    case PENTA_24: case PENTA_38: case PENTA_40: case PENTA_33: case PENTA_66: case PENTA_75:
    case HEXA_32: case HEXA_56: case HEXA_64: case HEXA_44: case HEXA_98: case HEXA_125:
      return {3, 0, 0};
    default: return {};
  }
}
// clang-format on

std::string type_name(int type) {
  if (type >= 0 && type < NofValidElementTypes) return cg_ElementTypeName(ElementType_t(type));
  return "type code " + std::to_string(type);
}

std::string count_text(int64_t n, const char* what) { return std::to_string(n) + " " + what + (n == 1 ? "" : "s"); }

// Set in the probe child of crashes_libcgns, which exits without closing.
bool g_probe_child = false;

// Closes the CGNS file on every path (but in the probe child: cg_close is
// where libcgns 3.4 crashes after some damaged files fail to read).
struct OpenFile {
  int fn = -1;
  OpenFile() = default;
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
  ~OpenFile() {
    if (fn != -1 && !g_probe_child) cg_close(fn);
  }
};

// Whether the file has the HDF5 signature where HDF5 looks for it (offset 0,
// or 512, 1024, 2048, ... after a user block).
bool has_hdf5_signature(int fd, int64_t size) {
  static const char kSignature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  for (int64_t at = 0; at + 8 <= size; at = at == 0 ? 512 : 2 * at) {
    char buf[8];
    if (::pread(fd, buf, 8, off_t(at)) == 8 && std::memcmp(buf, kSignature, 8) == 0) return true;
  }
  return false;
}

// What is wrong with the file's first bytes as an ADF header ("" when they
// are one): the header is 186 bytes with the tags AdF0..AdF5 at fixed places.
// libcgns takes any file without an HDF5 signature for ADF, and its ADF code
// trips an assertion (aborting the process) on a file shorter than the header
// once an earlier ADF file failed to read; such files never reach it.
std::string adf_header_problem(int fd, int64_t size) {
  constexpr int64_t kHeaderSize = 186;
  if (size < kHeaderSize)
    return "not a CGNS file (" + count_text(size, "byte") + ", no HDF5 signature, too short for an ADF header)";
  char header[kHeaderSize];
  if (::pread(fd, header, kHeaderSize, 0) != kHeaderSize)
    return std::string("cannot read (") + std::strerror(errno) + ")";
  static const int kTagAt[6] = {32, 64, 96, 102, 130, 182};
  for (int t = 0; t < 6; ++t) {
    const char tag[4] = {'A', 'd', 'F', char('0' + t)};
    if (std::memcmp(header + kTagAt[t], tag, 4) != 0)
      return "not a CGNS file (neither an HDF5 signature nor an ADF header)";
  }
  // After AdF2: the numeric format (IEEE big or little endian, Cray,
  // native) and the operating system's size (little/big: 32/64 bit). libcgns
  // asserts on any other value (found by tests/fuzz/fuzz_cgns).
  if (std::strchr("BLCN", header[100]) == nullptr || header[100] == 0 || (header[101] != 'L' && header[101] != 'B'))
  {
    auto shown = [](char c) {
      if (c > 32 && c < 127) return std::string(1, c);
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", unsigned(static_cast<unsigned char>(c)));
      return std::string(hex);
    };
    return "damaged ADF header (numeric format '" + shown(header[100]) + "' and size '" + shown(header[101]) +
           "' at byte 100 are not ADF's)";
  }
  return "";
}

// The path libcgns opens for `path`: the path itself, or /proc/self/fd/N of a
// descriptor held open for the read when the path is long (see kLongPath).
// Opening it first also gives a missing file, a directory or a file that is
// neither HDF5 nor ADF its own message.
class FileHandle {
 public:
  FileHandle(const std::string& path, const std::string& name) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw InputError(name + ": cannot open file (" + std::strerror(errno) + ")");
    struct stat st;
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw InputError(name + ": cannot open file (not a regular file)");
    }
    if (!has_hdf5_signature(fd_, int64_t(st.st_size))) {
      const std::string problem = adf_header_problem(fd_, int64_t(st.st_size));
      if (!problem.empty()) {
        ::close(fd_);
        throw InputError(name + ": opening the file: " + problem);
      }
    }
    cgns_path_ = path;
    if (path.size() > kLongPath) {
      const std::string alias = "/proc/self/fd/" + std::to_string(fd_);
      if (::access(alias.c_str(), R_OK) == 0) cgns_path_ = alias;
    }
  }
  ~FileHandle() { ::close(fd_); }
  FileHandle(const FileHandle&) = delete;
  FileHandle& operator=(const FileHandle&) = delete;
  const std::string& cgns_path() const { return cgns_path_; }

 private:
  int fd_ = -1;
  std::string cgns_path_;
};

class CgnsReader {
 public:
  CgnsReader(std::string cgns_path, std::string name) : cgns_path_(std::move(cgns_path)), name_(std::move(name)) {}

  MeshFile read() {
    if (cg_open(cgns_path_.c_str(), CG_MODE_READ, &file_.fn) != CG_OK) library_error("opening the file");
    int file_type = CG_FILE_NONE;
    check(cg_get_file_type(file_.fn, &file_type), "reading the file type");
    out_.layout = file_type == CG_FILE_HDF5                                 ? "CGNS (HDF5)"
                  : (file_type == CG_FILE_ADF || file_type == CG_FILE_ADF2) ? "CGNS (ADF)"
                                                                            : "CGNS";
    int nbases = 0;
    check(cg_nbases(file_.fn, &nbases), "counting the bases");
    for (int b = 1; b <= nbases; ++b) read_base(b);
    if (out_.blocks.empty())
      throw InputError(name_ + ": holds no 3D zone that gridlight reads" +
                       (out_.notes.empty() ? std::string() : " (" + out_.notes.front().substr(name_.size() + 2) + ")"));
    return std::move(out_);
  }

 private:
  // --- Messages ---
  std::string library_message() const {
    std::string m = cg_get_error();
    for (size_t at = m.find(cgns_path_); !cgns_path_.empty() && at != std::string::npos;
         at = m.find(cgns_path_, at + name_.size()))
      m.replace(at, cgns_path_.size(), name_);
    while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
    return m;
  }
  [[noreturn]] void library_error(const std::string& what) const {
    throw InputError(name_ + ": " + what + ": " + library_message());
  }
  void check(int rc, const std::string& what) const {
    if (rc != CG_OK) library_error(what);
  }
  [[noreturn]] void fail(const std::string& where, const std::string& problem) const {
    throw InputError(name_ + ": " + where + ": " + problem);
  }
  void note(const std::string& where, const std::string& text) {
    out_.notes.push_back(name_ + ": " + where + ": " + text);
  }

  template <typename T>
  std::vector<T> allocate(int64_t n, const std::string& where) const {
    try {
      return std::vector<T>(size_t(n));
    } catch (const std::bad_alloc&) {
      fail(where, "cannot allocate " + std::to_string(n) + " values");
    }
  }

  // --- Bases and zones ---
  void read_base(int b) {
    char base_name[33] = {};
    int cell_dim = 0, phys_dim = 0;
    check(cg_base_read(file_.fn, b, base_name, &cell_dim, &phys_dim), "reading base " + std::to_string(b));
    const std::string where = "base " + quoted(base_name);
    int nzones = 0;
    check(cg_nzones(file_.fn, b, &nzones), "counting the zones of " + where);
    if (cell_dim < 3) {
      note(where, "cell dimension " + std::to_string(cell_dim) + ", " + count_text(nzones, "zone") +
                      " skipped (gridlight renders 3D cells)");
      return;
    }
    for (int z = 1; z <= nzones; ++z) read_zone(b, base_name, z);
  }

  struct Zone {
    int b = 0, z = 0;
    std::string where;  // "base 'B', zone 'Z'"
    bool structured = false;
    cgsize_t size[9] = {};
    int64_t nodes = 0, cells = 0;  // cells: the zone's own count (size[1] when unstructured)
  };

  void read_zone(int b, const char* base_name, int z) {
    Zone zone;
    zone.b = b;
    zone.z = z;
    char zone_name[33] = {};
    check(cg_zone_read(file_.fn, b, z, zone_name, zone.size),
          "reading zone " + std::to_string(z) + " of base " + quoted(base_name));
    zone.where = "base " + quoted(base_name) + ", zone " + quoted(zone_name);
    ZoneType_t type = ZoneTypeNull;
    check(cg_zone_type(file_.fn, b, z, &type), "reading the type of " + zone.where);
    MeshBlock block;
    block.name = std::string(base_name) + "/" + zone_name;
    if (type == Structured) {
      int index_dim = 0;
      check(cg_index_dim(file_.fn, b, z, &index_dim), "reading the index dimension of " + zone.where);
      if (index_dim != 3) {
        note(zone.where, "a " + std::to_string(index_dim) + "D structured zone: skipped");
        return;
      }
      zone.structured = true;
      read_structured(zone, &block);
    } else if (type == Unstructured) {
      if (!read_unstructured(zone, &block)) return;
    } else {
      fail(zone.where, "zone type " + std::string(cg_ZoneTypeName(type)) + " (expected Structured or Unstructured)");
    }
    read_solutions(zone, &block);
    out_.blocks.push_back(std::move(block));
  }

  // CoordinateX/Y/Z as doubles, rmin..rmax; non-finite values are refused.
  void read_coordinates(const Zone& zone, const cgsize_t* rmax, int64_t count, std::vector<double>* x,
                        std::vector<double>* y, std::vector<double>* z) {
    int ncoords = 0;
    check(cg_ncoords(file_.fn, zone.b, zone.z, &ncoords), "counting the coordinates of " + zone.where);
    std::vector<std::string> names;
    for (int c = 1; c <= ncoords; ++c) {
      DataType_t type;
      char name[33] = {};
      check(cg_coord_info(file_.fn, zone.b, zone.z, c, &type, name),
            "reading coordinate " + std::to_string(c) + " of " + zone.where);
      names.push_back(name);
    }
    const cgsize_t rmin[3] = {1, 1, 1};
    const char* wanted[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
    std::vector<double>* into[3] = {x, y, z};
    for (int d = 0; d < 3; ++d) {
      if (std::find(names.begin(), names.end(), wanted[d]) == names.end()) {
        std::string held;
        for (const auto& n : names) held += (held.empty() ? "" : ", ") + n;
        fail(zone.where, std::string("no ") + wanted[d] + " in GridCoordinates (it holds " +
                             (held.empty() ? std::string("nothing") : held) + ")");
      }
      *into[d] = allocate<double>(count, zone.where);
      check(cg_coord_read(file_.fn, zone.b, zone.z, wanted[d], RealDouble, rmin, rmax, into[d]->data()),
            "reading " + std::string(wanted[d]) + " of " + zone.where);
      for (int64_t n = 0; n < count; ++n)
        if (!std::isfinite((*into[d])[size_t(n)]))
          fail(zone.where, std::string(wanted[d]) + " of node " + std::to_string(n) + " (from 0) is " +
                               (std::isnan((*into[d])[size_t(n)]) ? "NaN" : "infinite"));
    }
  }

  void read_structured(Zone& zone, MeshBlock* block) {
    int64_t n[3];
    for (int d = 0; d < 3; ++d) {
      n[d] = zone.size[d];
      if (n[d] < 1) fail(zone.where, "vertex size " + std::to_string(n[d]) + " in " + "ijk"[d]);
    }
    if (n[0] > kMaxCount / n[1] || n[0] * n[1] > kMaxCount / n[2])
      fail(zone.where, std::to_string(n[0]) + "x" + std::to_string(n[1]) + "x" + std::to_string(n[2]) +
                           " nodes are more than gridlight reads in one zone (" + std::to_string(kMaxCount) + ")");
    zone.nodes = n[0] * n[1] * n[2];
    zone.cells = (n[0] - 1) * (n[1] - 1) * (n[2] - 1);
    if (zone.cells == 0)
      out_.warnings.push_back(name_ + ": " + zone.where + " is " + std::to_string(n[0]) + "x" + std::to_string(n[1]) +
                              "x" + std::to_string(n[2]) + ": a dimension of 1 leaves it without cells");
    StructuredBlock s;
    s.ni = int32_t(n[0]);
    s.nj = int32_t(n[1]);
    s.nk = int32_t(n[2]);
    read_coordinates(zone, zone.size, zone.nodes, &s.x, &s.y, &s.z);
    block->geometry = std::move(s);
  }

  // A kept cell: the CGNS element number (for cell-centred data).
  std::vector<cgsize_t> kept_elements_;
  // Element numbers of 3D cells that were skipped (NFACE_n), also counted by
  // cell-centred data.
  std::vector<cgsize_t> skipped_cells_;

  bool read_unstructured(Zone& zone, MeshBlock* block) {
    zone.nodes = zone.size[0];
    zone.cells = zone.size[1];
    if (zone.nodes < 1) fail(zone.where, "vertex count " + std::to_string(zone.nodes));
    UnstructuredBlock u;
    read_coordinates(zone, zone.size, zone.nodes, &u.x, &u.y, &u.z);
    u.cell_offsets.push_back(0);
    kept_elements_.clear();
    skipped_cells_.clear();
    int nsections = 0;
    check(cg_nsections(file_.fn, zone.b, zone.z, &nsections), "counting the element sections of " + zone.where);
    for (int s = 1; s <= nsections; ++s) read_section(zone, s, &u);
    if (u.cell_count() == 0) {
      note(zone.where, "no 3D element gridlight reads: skipped");
      return false;
    }
    if (u.cell_count() > kMaxCount) fail(zone.where, "more than " + std::to_string(kMaxCount) + " cells");
    block->geometry = std::move(u);
    return true;
  }

  void read_section(const Zone& zone, int s, UnstructuredBlock* u) {
    char section_name[33] = {};
    ElementType_t type = ElementTypeNull;
    cgsize_t start = 0, end = 0;
    int nbndry = 0, parent_flag = 0;
    check(cg_section_read(file_.fn, zone.b, zone.z, s, section_name, &type, &start, &end, &nbndry, &parent_flag),
          "reading element section " + std::to_string(s) + " of " + zone.where);
    const std::string where = zone.where + ", section " + quoted(section_name);
    const int64_t count = int64_t(end) - int64_t(start) + 1;
    if (count < 1 || start < 1) fail(where, "element range " + std::to_string(start) + ".." + std::to_string(end));
    const std::string what = "(" + type_name(type) + ", " + count_text(count, "element") + ")";
    if (type == NGON_n || type == NFACE_n) {
      note(where + " " + what, "polygon and polyhedron sections are not read: skipped");
      if (type == NFACE_n)
        for (int64_t e = 0; e < count; ++e) skipped_cells_.push_back(cgsize_t(start + e));
      return;
    }
    cgsize_t data_size = 0;
    check(cg_ElementDataSize(file_.fn, zone.b, zone.z, s, &data_size), "reading the size of " + where);

    if (type == MIXED) {
      // Each element is its type code followed by its nodes: at least 2 values.
      if (int64_t(data_size) < 2 * count)
        fail(where, "holds " + std::to_string(data_size) + " values for " + count_text(count, "element"));
      std::vector<cgsize_t> data = allocate<cgsize_t>(data_size, where);
      std::vector<cgsize_t> offsets = allocate<cgsize_t>(count + 1, where);
      check(cg_poly_elements_read(file_.fn, zone.b, zone.z, s, data.data(), offsets.data(), nullptr),
            "reading the elements of " + where);
      if (offsets[0] != 0 || offsets[size_t(count)] != data_size)
        fail(where, "element offsets run from " + std::to_string(offsets[0]) + " to " +
                        std::to_string(offsets[size_t(count)]) + ", expected 0 to " + std::to_string(data_size));
      int64_t skipped = 0;
      for (int64_t e = 0; e < count; ++e) {
        const std::string element = where + " element " + std::to_string(start + e);
        const cgsize_t from = offsets[size_t(e)], to = offsets[size_t(e + 1)];
        if (to <= from || to > data_size) fail(element, "offsets " + std::to_string(from) + ".." + std::to_string(to));
        const int code = int(data[size_t(from)]);
        const Shape shape = shape_of(code);
        int npe = 0;
        if (shape.dim < 0 || cg_npe(ElementType_t(code), &npe) != CG_OK)
          fail(element, "element " + type_name(code) + " cannot be part of a MIXED section");
        if (to - from != npe + 1)
          fail(element,
               type_name(code) + " with " + std::to_string(to - from - 1) + " nodes, expected " + std::to_string(npe));
        if (shape.dim < 3) {
          ++skipped;
          continue;
        }
        if (shape.vtk_type == 0) fail(element, unsupported(code));
        add_cell(element, shape, &data[size_t(from + 1)], npe, zone.nodes, cgsize_t(start + e), u);
      }
      if (skipped > 0) note(where + " " + what, count_text(skipped, "lower-dimension element") + " skipped");
      return;
    }

    const Shape shape = shape_of(type);
    int npe = 0;
    if (shape.dim < 0 || cg_npe(type, &npe) != CG_OK || npe < 1)
      fail(where + " element " + std::to_string(start), "element type " + type_name(type) + " is not valid here");
    if (shape.dim < 3) {
      note(where + " " + what, std::to_string(shape.dim) + "D elements skipped");
      return;
    }
    if (shape.vtk_type == 0) fail(where + " element " + std::to_string(start), unsupported(type));
    if (int64_t(data_size) != count * npe)
      fail(where, "holds " + std::to_string(data_size) + " node indices, " + count_text(count, "element") + " of " +
                      type_name(type) + " need " + std::to_string(count * npe));
    std::vector<cgsize_t> data = allocate<cgsize_t>(data_size, where);
    check(cg_elements_read(file_.fn, zone.b, zone.z, s, data.data(), nullptr), "reading the elements of " + where);
    for (int64_t e = 0; e < count; ++e)
      add_cell(where + " element " + std::to_string(start + e), shape, &data[size_t(e * npe)], npe, zone.nodes,
               cgsize_t(start + e), u);
  }

  static std::string unsupported(int type) {
    return "element type " + type_name(type) +
           " is not read (gridlight reads TETRA, PYRA, PENTA and HEXA elements, linear and quadratic)";
  }

  // Appends one cell through its corner nodes (every node is range-checked).
  void add_cell(const std::string& element, const Shape& shape, const cgsize_t* nodes, int npe, int64_t node_count,
                cgsize_t number, UnstructuredBlock* u) {
    for (int k = 0; k < npe; ++k)
      if (nodes[k] < 1 || nodes[k] > node_count)
        fail(element, "node " + std::to_string(nodes[k]) + " is out of range 1.." + std::to_string(node_count));
    for (int k = 0; k < shape.corners; ++k) u->connectivity.push_back(int64_t(nodes[k]) - 1);
    u->cell_types.push_back(uint8_t(shape.vtk_type));
    u->cell_offsets.push_back(int64_t(u->connectivity.size()));
    kept_elements_.push_back(number);
  }

  // For each kept cell, its position in the zone's cell-centred arrays (3D
  // elements by element number); empty when those arrays cannot be placed.
  std::vector<int64_t> cell_data_index(const Zone& zone, std::string* why) const {
    std::vector<std::pair<cgsize_t, int64_t>> all;  // element number, kept cell or -1
    all.reserve(kept_elements_.size() + skipped_cells_.size());
    for (size_t c = 0; c < kept_elements_.size(); ++c) all.emplace_back(kept_elements_[c], int64_t(c));
    for (cgsize_t e : skipped_cells_) all.emplace_back(e, -1);
    if (int64_t(all.size()) != zone.cells) {
      *why = "the zone counts " + count_text(zone.cells, "cell") + " but holds " +
             count_text(int64_t(all.size()), "3D element");
      return {};
    }
    std::sort(all.begin(), all.end());
    for (size_t i = 1; i < all.size(); ++i)
      if (all[i].first == all[i - 1].first) {
        *why = "element " + std::to_string(all[i].first) + " is numbered twice";
        return {};
      }
    std::vector<int64_t> index(kept_elements_.size());
    for (size_t i = 0; i < all.size(); ++i)
      if (all[i].second >= 0) index[size_t(all[i].second)] = int64_t(i);
    return index;
  }

  // --- Solutions ---
  void read_solutions(const Zone& zone, MeshBlock* block) {
    int nsols = 0;
    check(cg_nsols(file_.fn, zone.b, zone.z, &nsols), "counting the solutions of " + zone.where);
    std::vector<int64_t> cell_index;  // unstructured only
    std::string cell_problem;
    bool cell_index_done = false;
    for (int s = 1; s <= nsols; ++s) {
      char sol_name[33] = {};
      GridLocation_t location = GridLocationNull;
      check(cg_sol_info(file_.fn, zone.b, zone.z, s, sol_name, &location),
            "reading solution " + std::to_string(s) + " of " + zone.where);
      const std::string where = zone.where + ", solution " + quoted(sol_name);
      PointSetType_t ptset = PointSetTypeNull;
      cgsize_t npnts = 0;
      check(cg_sol_ptset_info(file_.fn, zone.b, zone.z, s, &ptset, &npnts), "reading the extent of " + where);
      if (ptset != PointSetTypeNull) {
        note(where, "defined on a point set, not the whole zone: skipped");
        continue;
      }
      if (location != Vertex && location != CellCenter) {
        note(where,
             std::string("at ") + cg_GridLocationName(location) + ": skipped (gridlight reads Vertex and CellCenter)");
        continue;
      }
      const bool cell = location == CellCenter;
      cgsize_t rmax[3] = {1, 1, 1};
      int64_t count = 0;
      if (zone.structured) {
        for (int d = 0; d < 3; ++d) rmax[d] = zone.size[d] - (cell ? 1 : 0);
        count = cell ? zone.cells : zone.nodes;
        if (count == 0) {
          note(where, "cell-centred, and the zone has no cells: skipped");
          continue;
        }
      } else if (cell) {
        if (!cell_index_done) {
          cell_index = cell_data_index(zone, &cell_problem);
          cell_index_done = true;
        }
        if (cell_index.empty()) {
          note(where, "cell-centred data cannot be placed (" + cell_problem + "): skipped");
          continue;
        }
        rmax[0] = cgsize_t(zone.cells);
        count = zone.cells;
      } else {
        rmax[0] = cgsize_t(zone.nodes);
        count = zone.nodes;
      }
      int nfields = 0;
      check(cg_nfields(file_.fn, zone.b, zone.z, s, &nfields), "counting the fields of " + where);
      const cgsize_t rmin[3] = {1, 1, 1};
      for (int f = 1; f <= nfields; ++f) {
        DataType_t type = DataTypeNull;
        char field_name[33] = {};
        check(cg_field_info(file_.fn, zone.b, zone.z, s, f, &type, field_name),
              "reading field " + std::to_string(f) + " of " + where);
        if (type != Integer && type != LongInteger && type != RealSingle && type != RealDouble) {
          note(where + ", field " + quoted(field_name), std::string("of type ") + cg_DataTypeName(type) + ": skipped");
          continue;
        }
        MeshField field;
        field.name = unique_name(*block, sol_name, field_name);
        std::vector<double> values = allocate<double>(count, where);
        check(cg_field_read(file_.fn, zone.b, zone.z, s, field_name, RealDouble, rmin, rmax, values.data()),
              "reading field " + quoted(field_name) + " of " + where);
        if (cell && !zone.structured) {
          field.values.resize(cell_index.size());
          for (size_t c = 0; c < cell_index.size(); ++c) field.values[c] = values[size_t(cell_index[c])];
        } else {
          field.values = std::move(values);
        }
        (cell ? block->cell_fields : block->point_fields).push_back(std::move(field));
      }
    }
  }

  // The field's name, or "Solution/Field" when a field of the block (point or
  // cell) already has it.
  static std::string unique_name(const MeshBlock& block, const std::string& solution, const std::string& field) {
    auto taken = [&](const std::string& n) {
      for (const auto* list : {&block.point_fields, &block.cell_fields})
        for (const auto& f : *list)
          if (f.name == n) return true;
      return false;
    };
    if (!taken(field)) return field;
    std::string name = solution + "/" + field;
    for (int k = 2; taken(name); ++k) name = solution + "/" + field + " (" + std::to_string(k) + ")";
    return name;
  }

  std::string cgns_path_;
  std::string name_;
  OpenFile file_;
  MeshFile out_;
};

// libcgns 3.4 (Debian's) asserts on some damaged files, and crashes in
// cg_close after others failed to read (tests/fuzz/fuzz_cgns found both). So
// the whole read runs once in a forked child first; the child never closes
// the file, and sends back "" (it read the file) or the InputError's
// message. When the child dies or says nothing, or refused the file, this
// process never runs libcgns on it. Called with the libcgns mutex held.
// Returns the problem, or "" for a file the child read (the real read follows).
std::string crashes_libcgns(const std::string& cgns_path, const std::string& name);
MeshFile read_unchecked(const std::string& cgns_path, const std::string& name);

// Serialises libcgns, collects its warnings, and reads.
MeshFile read_locked(const std::string& cgns_path, const std::string& name) {
  std::lock_guard<std::mutex> lock(cgns_mutex());
  if (const std::string problem = crashes_libcgns(cgns_path, name); !problem.empty())
    throw InputError(name + ": " + problem);
  return read_unchecked(cgns_path, name);
}

std::string crashes_libcgns(const std::string& cgns_path, const std::string& name) {
  int fds[2];
  if (::pipe(fds) != 0) return "";  // no child: read as before
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return "";
  }
  if (pid == 0) {
    // The child: quiet; "R" when libcgns got through, "E" + the message of a
    // clean refusal.
    ::close(fds[0]);
    g_probe_child = true;
    const int devnull = ::open("/dev/null", O_WRONLY);
    if (devnull >= 0) {
      ::dup2(devnull, 2);
      ::dup2(devnull, 1);
    }
    std::string reply = "R";
    try {
      read_unchecked(cgns_path, name);
    } catch (const InputError& e) {
      reply = std::string("E") + e.what();
    } catch (...) {
      reply = "Einternal error in the reader";
    }
    size_t done = 0;
    while (done < reply.size()) {
      const ssize_t n = ::write(fds[1], reply.data() + done, reply.size() - done);
      if (n <= 0) break;
      done += size_t(n);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string reply;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    reply.append(buf, size_t(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (reply == "R") return "";
  if (!reply.empty() && reply[0] == 'E') {
    // The child's message names the file already.
    std::string m = reply.substr(1);
    const std::string prefix = name + ": ";
    return m.compare(0, prefix.size(), prefix) == 0 ? m.substr(prefix.size()) : m;
  }
  if (WIFSIGNALED(status))
    return std::string("damaged file: libcgns crashed reading it (") + strsignal(WTERMSIG(status)) +
           "); nothing of it was used";
  return "damaged file: libcgns failed reading it; nothing of it was used";
}

MeshFile read_unchecked(const std::string& cgns_path, const std::string& name) {
  // Index 1 is the first core (non-rind) point: the arrays read below leave
  // rind planes out. (The default of libcgns 3.4; set in case it changes.)
  cg_configure(CG_CONFIG_RIND_INDEX, CG_CONFIG_RIND_CORE);
  std::vector<std::string> library_warnings;
  struct Handler {
    explicit Handler(std::vector<std::string>* w) {
      g_library_warnings = w;
      cg_configure(CG_CONFIG_ERROR, reinterpret_cast<void*>(&collect_library_message));
    }
    ~Handler() {
      cg_configure(CG_CONFIG_ERROR, nullptr);
      g_library_warnings = nullptr;
    }
  } handler(&library_warnings);
  MeshFile file = CgnsReader(cgns_path, name).read();
  for (const auto& w : library_warnings) file.warnings.push_back(name + ": libcgns: " + w);
  return file;
}

// A private temporary file, removed when it goes out of scope.
class TempFile {
 public:
  TempFile(const std::string& bytes, const std::string& name) {
    std::error_code ec;
    std::string dir = std::filesystem::temp_directory_path(ec).string();
    if (ec || dir.empty()) dir = "/tmp";
    std::string pattern = dir + "/gridlight-cgns-XXXXXX";
    const int fd = ::mkstemp(&pattern[0]);
    if (fd < 0) throw InputError(name + ": cannot make a temporary file (" + std::strerror(errno) + ")");
    size_t done = 0;
    int err = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        err = n < 0 ? errno : EIO;
        break;
      }
      done += size_t(n);
    }
    if (::close(fd) != 0 && err == 0) err = errno;
    if (err != 0) {
      ::unlink(pattern.c_str());
      throw InputError(name + ": cannot write a temporary file (" + std::strerror(err) + ")");
    }
    path_ = pattern;
  }
  ~TempFile() {
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

MeshFile read_cgns_file(const std::string& path) {
  FileHandle handle(path, path);
  return read_locked(handle.cgns_path(), path);
}

MeshFile read_cgns_bytes(const std::string& bytes, const std::string& name) {
  TempFile temp(bytes, name);
  FileHandle handle(temp.path(), name);
  return read_locked(handle.cgns_path(), name);
}

}  // namespace gridlight
