// The registered readers: the built-in demo, VTK legacy, VTK XML
// UnstructuredGrid, CGNS and Plot3D. VTK XML files of other types are
// recognised by their signature and refused with a message that says what
// they are.
#include "io/readers.h"

#include <algorithm>
#include <sstream>

#include "gridlight/error.h"
#include "io/cgns_reader.h"
#include "io/demo_dataset.h"
#include "io/files.h"
#include "io/mesh.h"
#include "io/plot3d_reader.h"
#include "io/scalars.h"
#include "io/vtk_legacy_reader.h"
#include "io/vtu_reader.h"

namespace gridlight {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> split_tokens(const std::string& format) {
  std::vector<std::string> out;
  std::string token;
  std::istringstream in(format);
  while (std::getline(in, token, ',')) {
    const size_t a = token.find_first_not_of(" \t");
    if (a == std::string::npos) continue;
    const size_t b = token.find_last_not_of(" \t");
    out.push_back(token.substr(a, b - a + 1));
  }
  return out;
}

// Blocks of a Plot3D grid with the scalar the entry selects from its solution.
ReadResult blocks_with_scalar(StructuredGrid&& grid, const Solution& solution, const DataSource& entry,
                              const std::string& key, const std::string& origin) {
  ReadResult r;
  r.scalar_name = !entry.scalar.empty() ? entry.scalar : (solution.is_function_file ? std::string("f0") : "density");
  r.scalar_names = scalar_names(solution);
  for (size_t b = 0; b < grid.blocks.size(); ++b) {
    DataBlock block;
    try {
      block.scalar = derive_scalar(solution, b, r.scalar_name, entry.gamma);
    } catch (const InputError& err) {
      throw InputError(key + ".scalar: " + err.what());
    }
    block.geometry = std::move(grid.blocks[b]);
    block.origin = origin;
    r.blocks.push_back(std::move(block));
  }
  return r;
}

ReadResult read_demo(const DataSource& entry, const std::string& key, const std::string&, const FileBytes&) {
  DemoDataset demo = make_demo_dataset();
  return blocks_with_scalar(std::move(demo.grid), demo.solution, entry, key, "the built-in demo");
}

ReadResult read_plot3d(const DataSource& entry, const std::string& key, const std::string& format,
                       const FileBytes& files) {
  const Plot3DFormatHint hint = Plot3DFormatHint::parse(format);
  Plot3DReadResult g = read_plot3d_grid_bytes(files(entry.grid, std::string::npos), entry.grid, hint);
  if (entry.solution.empty())
    throw InputError(key + ".solution: a Plot3D grid needs a Q or function file to give its scalar");
  SolutionReadResult q =
      read_plot3d_solution_bytes(files(entry.solution, std::string::npos), entry.solution, g.grid, hint);
  ReadResult r = blocks_with_scalar(std::move(g.grid), q.solution, entry, key, entry.grid);
  r.warnings = std::move(g.warnings);
  r.warnings.insert(r.warnings.end(), q.warnings.begin(), q.warnings.end());
  return r;
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }
bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
bool is_xml(const std::string& head) { return starts_with(head, "<?xml") || starts_with(head, "<VTKFile"); }

// The blocks of a VTK file with the scalar the entry selects (SPEC 2 and 3:
// by default the active point scalars, else the first point array, else the
// first cell array), the readers' notes and a line when a cell array was
// averaged onto nodes.
ReadResult mesh_blocks(MeshFile&& file, const DataSource& entry, const std::string& key) {
  ReadResult r;
  std::vector<std::pair<std::string, int>> listed;  // (name, point 0 / cell 1), as describe_data lists them
  for (const MeshBlock& mb : file.blocks)
    for (int which = 0; which < 2; ++which)
      for (const MeshField& f : which == 0 ? mb.point_fields : mb.cell_fields)
        if (std::find(listed.begin(), listed.end(), std::make_pair(f.name, which)) == listed.end()) {
          listed.emplace_back(f.name, which);
          r.scalar_names.push_back(f.name);
        }
  bool averaged = false;
  for (size_t b = 0; b < file.blocks.size(); ++b) {
    DataBlock block;
    std::string chosen;
    bool avg = false;
    try {
      block.scalar = mesh_scalar(file, b, b == 0 ? entry.scalar : r.scalar_name, key + ".scalar", &chosen, &avg);
    } catch (const InputError& err) {
      throw InputError(std::string(err.what()) + " (in " + entry.grid + ")");
    }
    if (b == 0) r.scalar_name = chosen;
    averaged = averaged || avg;
    block.geometry = std::move(file.blocks[b].geometry);
    block.origin = entry.grid;
    r.blocks.push_back(std::move(block));
  }
  r.warnings = std::move(file.notes);
  r.warnings.insert(r.warnings.end(), file.warnings.begin(), file.warnings.end());
  if (averaged) r.warnings.push_back(entry.grid + ": cell array '" + r.scalar_name + "' averaged onto nodes");
  return r;
}

// VTK files carry their layout and their fields: no solution, no layout tokens.
void check_vtk_entry(const DataSource& entry, const std::string& key, const std::string& format,
                     const std::string& reader) {
  if (!entry.solution.empty())
    throw InputError(key + ".solution: " + (reader == "cgns" ? "CGNS" : "VTK") + " files carry their own fields");
  for (const std::string& t : split_tokens(format))
    if (lower(t) != "auto")
      throw InputError(key + ".format: '" + t + "' is not a token of the " + reader +
                       " reader (VTK files describe their own layout)");
}

ReadResult read_vtk(const DataSource& entry, const std::string& key, const std::string& format,
                    const FileBytes& files) {
  check_vtk_entry(entry, key, format, "vtk");
  return mesh_blocks(read_vtk_legacy_bytes(files(entry.grid, std::string::npos), entry.grid), entry, key);
}

ReadResult read_vtu(const DataSource& entry, const std::string& key, const std::string& format,
                    const FileBytes& files) {
  check_vtk_entry(entry, key, format, "vtu");
  return mesh_blocks(read_vtu_bytes(files(entry.grid, std::string::npos), entry.grid), entry, key);
}

ReadResult read_cgns(const DataSource& entry, const std::string& key, const std::string& format,
                     const FileBytes& files) {
  check_vtk_entry(entry, key, format, "cgns");
  return mesh_blocks(read_cgns_bytes(files(entry.grid, std::string::npos), entry.grid), entry, key);
}

bool is_cgns(const std::string& head) {
  return starts_with(head, "\x89HDF\r\n\x1a\n") || head.find("ADF Database") != std::string::npos;
}

// How much of a file the readers' claims look at: enough for an XML
// declaration and the VTKFile tag's type attribute.
constexpr size_t kHeadBytes = 256;

// Signatures of formats no reader of this version reads; checked before the
// last reader (Plot3D, which claims every file) is asked.
struct KnownFormat {
  const char* name;
  bool (*matches)(const std::string& head);
};
const KnownFormat kNotYetRead[] = {
    {"an XML file that is not a VTK UnstructuredGrid", is_xml},
};

}  // namespace

FileBytes disk_files() { return [](const std::string& path, size_t max_bytes) { return read_file_bytes(path, max_bytes); }; }

const std::vector<Reader>& readers() {
  static const std::vector<Reader> all = {
      {"builtin", "the built-in demo dataset (data.grid \"builtin:demo\")",
       [](const std::string& path, const std::string&) { return path == kBuiltinDemo; }, read_demo},
      {"vtk", "VTK legacy file (.vtk: ASCII or binary, UNSTRUCTURED_GRID or STRUCTURED_GRID)",
       [](const std::string&, const std::string& head) { return starts_with(head, "# vtk DataFile"); }, read_vtk},
      {"vtu", "VTK XML unstructured grid (.vtu: ascii, binary, appended, zlib)",
       [](const std::string& path, const std::string& head) {
         const bool grid = head.find("type=\"UnstructuredGrid\"") != std::string::npos ||
                           head.find("type='UnstructuredGrid'") != std::string::npos;
         return (is_xml(head) && grid) || ends_with(lower(path), ".vtu");
       },
       read_vtu},
      {"cgns", "CGNS file (.cgns, ADF or HDF5: structured and unstructured zones, FlowSolution fields)",
       [](const std::string& path, const std::string& head) { return is_cgns(head) || ends_with(lower(path), ".cgns"); },
       read_cgns},
      {"plot3d", "Plot3D grid with a Q or function file (every variant, detected)",
       [](const std::string&, const std::string&) { return true; }, read_plot3d},
  };
  return all;
}

const Reader& choose_reader(const DataSource& entry, const std::string& key, const FileBytes& files,
                            std::string* remaining) {
  const Reader* named = nullptr;
  remaining->clear();
  for (const std::string& t : split_tokens(entry.format)) {
    const Reader* r = nullptr;
    for (const Reader& cand : readers())
      if (lower(t) == cand.name) r = &cand;
    if (!r) {
      *remaining += (remaining->empty() ? "" : ",") + t;
      continue;
    }
    if (named && named != r)
      throw InputError(key + ".format: '" + entry.format + "' names two readers, " + named->name + " and " + r->name);
    named = r;
  }
  if (named) return *named;
  std::string head;
  if (entry.grid != kBuiltinDemo) head = files(entry.grid, kHeadBytes);
  for (const Reader& r : readers()) {
    if (&r == &readers().back() && entry.grid != kBuiltinDemo)
      for (const KnownFormat& k : kNotYetRead)
        if (k.matches(head))
          throw InputError(entry.grid + ": " + k.name + "; gridlight reads Plot3D, VTK legacy (.vtk), VTK XML "
                           "UnstructuredGrid (.vtu) and CGNS (.cgns) files");
    if (r.claims(entry.grid, head)) return r;
  }
  throw InputError(entry.grid + ": no reader recognises this file");  // unreachable: Plot3D claims all
}

bool read_mesh_entry(const DataSource& entry, const std::string& key, const FileBytes& files, MeshFile* file,
                     std::string* reader) {
  std::string format;
  const Reader& r = choose_reader(entry, key, files, &format);
  *reader = r.name;
  if (r.name == "vtk" || r.name == "vtu" || r.name == "cgns") check_vtk_entry(entry, key, format, r.name);
  const std::string bytes = r.name == "vtk" || r.name == "vtu" || r.name == "cgns" ? files(entry.grid, std::string::npos) : "";
  if (r.name == "vtk") *file = read_vtk_legacy_bytes(bytes, entry.grid);
  else if (r.name == "vtu") *file = read_vtu_bytes(bytes, entry.grid);
  else if (r.name == "cgns") *file = read_cgns_bytes(bytes, entry.grid);
  else return false;
  return true;
}

ReadResult read_data_entry(const DataSource& entry, const std::string& key, const FileBytes& files) {
  std::string format;
  const Reader& r = choose_reader(entry, key, files, &format);
  return r.read(entry, key, format, files);
}

}  // namespace gridlight
