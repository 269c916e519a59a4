#include "gridlight/describe.h"

#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>

#include "gridlight/scene.h"
#include "host/grid_setup.h"
#include "host/structured_faces.h"
#include "host/unstructured_faces.h"
#include "io/readers.h"
#include "io/demo_dataset.h"
#include "io/plot3d_reader.h"
#include "io/scalars.h"

namespace gridlight {

namespace {

// Face counts per block from the device's grid setup, or why not.
void count_faces(const std::vector<const FaceSource*>& sources, const std::string& origin,
                 const DeviceOptions* device_options, DatasetDescription* d) {
  lay_out_blocks(sources, origin);  // the same limits a render has
  if (!device_options) {
    d->faces_unavailable = "not counted";
    return;
  }
  try {
    Device device(*device_options);
    ClQueue q(device.runtime());
    const DeviceGrid dg = setup_grid(q, sources, {}, origin);
    for (size_t b = 0; b < d->blocks.size(); ++b) {
      d->blocks[b].faces_internal = dg.block_counts[b].internal;
      d->blocks[b].faces_external = dg.block_counts[b].external;
    }
    d->faces_known = true;
  } catch (const DeviceError& e) {
    d->faces_unavailable = std::string("unavailable (") + e.what() + ")";
  }
}

void grow_box(std::array<double, 6>& box, const std::vector<double>& x, const std::vector<double>& y,
              const std::vector<double>& z) {
  for (size_t n = 0; n < x.size(); ++n) {
    const double p[3] = {x[n], y[n], z[n]};
    for (size_t a = 0; a < 3; ++a) {
      box[a] = std::min(box[a], p[a]);
      box[a + 3] = std::max(box[a + 3], p[a]);
    }
  }
}

// A VTK or CGNS file: its blocks, cells per type, faces, arrays and notes.
DatasetDescription describe_mesh(MeshFile&& file, const std::string& path, const std::string& reader,
                                 const DeviceOptions* device_options) {
  DatasetDescription d;
  d.grid = path;
  d.grid_layout = file.layout.empty() ? reader : file.layout;
  d.skipped = std::move(file.notes);
  d.warnings = std::move(file.warnings);
  const double inf = std::numeric_limits<double>::infinity();
  d.box = {inf, inf, inf, -inf, -inf, -inf};
  std::vector<std::unique_ptr<FaceSource>> owned;
  std::vector<const FaceSource*> sources;
  for (size_t b = 0; b < file.blocks.size(); ++b) {
    const MeshBlock& mb = file.blocks[b];
    BlockDescription bd;
    bd.name = mb.name;
    if (const StructuredBlock* s = std::get_if<StructuredBlock>(&mb.geometry)) {
      bd.ni = s->ni;
      bd.nj = s->nj;
      bd.nk = s->nk;
      bd.nodes = uint64_t(s->node_count());
      bd.cells = uint64_t(s->ni - 1) * uint64_t(s->nj - 1) * uint64_t(s->nk - 1);
      bd.has_iblank = !s->iblank.empty();
      for (int32_t v : s->iblank) bd.iblank_counts[v]++;
      grow_box(d.box, s->x, s->y, s->z);
      owned.push_back(std::make_unique<StructuredSource>(*s, path, b));
    } else {
      const UnstructuredBlock& u = std::get<UnstructuredBlock>(mb.geometry);
      bd.structured = false;
      bd.nodes = uint64_t(u.node_count());
      bd.cells = uint64_t(u.cell_count());
      for (const auto& [type, n] : cell_type_counts(u)) bd.cell_types.push_back({vtk_cell_type_name(type), uint64_t(n)});
      grow_box(d.box, u.x, u.y, u.z);
      owned.push_back(std::make_unique<UnstructuredSource>(u, path, b));
    }
    sources.push_back(owned.back().get());
    d.blocks.push_back(bd);
  }
  count_faces(sources, path, device_options, &d);
  // Every array, over all blocks: values (a vector: its magnitude).
  auto add_field = [&](const MeshField& f, const char* at) {
    for (ScalarRange& r : d.scalars)
      if (r.name == f.name && r.at == at) {
        r.components = std::max(r.components, f.components);
        return &r;
      }
    d.scalars.push_back({f.name, inf, -inf, at, f.components});
    return &d.scalars.back();
  };
  for (const MeshBlock& mb : file.blocks)
    for (int which = 0; which < 2; ++which)
      for (const MeshField& f : which == 0 ? mb.point_fields : mb.cell_fields) {
        ScalarRange* r = add_field(f, which == 0 ? "point" : "cell");
        const size_t nc = size_t(std::max(1, f.components));
        for (size_t t = 0; t + nc <= f.values.size(); t += nc) {
          double v = f.values[t];
          if (nc > 1) {
            double s2 = 0;
            for (size_t c = 0; c < nc; ++c) s2 += f.values[t + c] * f.values[t + c];
            v = std::sqrt(s2);
          }
          if (!std::isfinite(v)) continue;
          r->min = std::min(r->min, v);
          r->max = std::max(r->max, v);
        }
      }
  if (!file.blocks.empty()) {
    std::string chosen;
    bool averaged = false;
    try {
      mesh_scalar(file, 0, "", "data.scalar", &chosen, &averaged);
      d.default_scalar = chosen + (averaged ? " (a cell array, averaged onto nodes)" : "");
    } catch (const InputError& e) {
      d.default_scalar = std::string("none: ") + e.what();
    }
  }
  return d;
}

DatasetDescription describe(const std::string& grid_path, const std::string& solution_path,
                            const std::string& format, const DeviceOptions* device_options) {
  {
    DataSource entry;
    entry.grid = grid_path;
    entry.solution = solution_path;
    entry.format = format;
    MeshFile mesh;
    std::string reader;
    if (grid_path != kBuiltinDemo && read_mesh_entry(entry, "format", disk_files(), &mesh, &reader))
      return describe_mesh(std::move(mesh), grid_path, reader, device_options);
  }
  DatasetDescription d;
  const Plot3DFormatHint hint = Plot3DFormatHint::parse(format);
  StructuredGrid grid;
  Solution solution;
  bool has_solution = false;
  if (grid_path == kBuiltinDemo) {
    DemoDataset demo = make_demo_dataset();
    grid = std::move(demo.grid);
    solution = std::move(demo.solution);
    has_solution = true;
    d.grid = "built-in demo";
  } else {
    Plot3DReadResult r = read_plot3d_grid(grid_path, hint);
    d.warnings = std::move(r.warnings);
    grid = std::move(r.grid);
    d.grid = grid_path;
    d.grid_layout = r.layout.describe();
    if (!solution_path.empty()) {
      SolutionReadResult q = read_plot3d_solution(solution_path, grid, hint);
      d.warnings.insert(d.warnings.end(), q.warnings.begin(), q.warnings.end());
      solution = std::move(q.solution);
      has_solution = true;
      d.solution = solution_path;
      d.solution_layout = q.layout.describe();
    }
  }
  std::vector<std::unique_ptr<StructuredSource>> owned;
  std::vector<const FaceSource*> sources;
  for (size_t b = 0; b < grid.blocks.size(); ++b) {
    owned.push_back(std::make_unique<StructuredSource>(grid.blocks[b], grid_path, b));
    sources.push_back(owned.back().get());
  }
  const double inf = std::numeric_limits<double>::infinity();
  d.box = {inf, inf, inf, -inf, -inf, -inf};
  for (size_t b = 0; b < grid.blocks.size(); ++b) {
    const StructuredBlock& blk = grid.blocks[b];
    BlockDescription bd;
    bd.ni = blk.ni;
    bd.nj = blk.nj;
    bd.nk = blk.nk;
    bd.nodes = uint64_t(blk.node_count());
    bd.cells = uint64_t(blk.ni - 1) * uint64_t(blk.nj - 1) * uint64_t(blk.nk - 1);
    bd.has_iblank = !blk.iblank.empty();
    for (int32_t v : blk.iblank) bd.iblank_counts[v]++;
    for (size_t n = 0; n < blk.x.size(); ++n) {
      const double p[3] = {blk.x[n], blk.y[n], blk.z[n]};
      for (size_t a = 0; a < 3; ++a) {
        d.box[a] = std::min(d.box[a], p[a]);
        d.box[a + 3] = std::max(d.box[a + 3], p[a]);
      }
    }
    d.blocks.push_back(bd);
  }
  count_faces(sources, grid_path, device_options, &d);  // by the device's grid-setup kernel
  if (has_solution) {
    for (const std::string& name : scalar_names(solution)) {
      ScalarRange r{name, inf, -inf, "", 1};
      for (size_t b = 0; b < grid.blocks.size(); ++b) {
        const std::vector<double> s = derive_scalar(solution, b, name);
        for (size_t n = 0; n < s.size(); ++n) {
          if (!grid.blocks[b].live(int64_t(n))) continue;
          r.min = std::min(r.min, s[n]);
          r.max = std::max(r.max, s[n]);
        }
      }
      d.scalars.push_back(r);
    }
  }
  return d;
}

}  // namespace

DatasetDescription describe_data(const std::string& grid_path, const std::string& solution_path,
                                 const std::string& format, const DeviceOptions& device_options) {
  return describe(grid_path, solution_path, format, &device_options);
}

DatasetDescription describe_data(const std::string& grid_path, const std::string& solution_path,
                                 const std::string& format) {
  return describe(grid_path, solution_path, format, nullptr);
}

std::string DatasetDescription::to_text() const {
  std::ostringstream o;
  o << "grid: " << grid;
  if (!grid_layout.empty()) o << " (" << grid_layout << ")";
  o << "\n";
  if (!solution.empty()) o << "solution: " << solution << " (" << solution_layout << ")\n";
  o << "blocks: " << blocks.size() << "\n";
  uint64_t nodes = 0, cells = 0, internal = 0, external = 0;
  for (size_t b = 0; b < blocks.size(); ++b) {
    const BlockDescription& bd = blocks[b];
    nodes += bd.nodes;
    cells += bd.cells;
    internal += bd.faces_internal;
    external += bd.faces_external;
    o << "block " << b;
    if (!bd.name.empty()) o << " '" << bd.name << "'";
    o << ": ";
    if (bd.structured) {
      o << bd.ni << "x" << bd.nj << "x" << bd.nk << ", " << bd.nodes << " nodes, " << bd.cells << " cells";
    } else {
      o << "unstructured, " << bd.nodes << " nodes, " << bd.cells << " cells (";
      for (size_t t = 0; t < bd.cell_types.size(); ++t)
        o << (t ? ", " : "") << bd.cell_types[t].second << " " << bd.cell_types[t].first;
      o << ")";
    }
    if (faces_known)
      o << ", " << bd.faces_internal + bd.faces_external << " faces (" << bd.faces_internal << " internal, "
        << bd.faces_external << " external)";
    o << "\n";
    if (!bd.structured) {
      // no iblank in unstructured blocks: a node is live when a cell uses it
    } else if (!bd.has_iblank) {
      o << "  iblank: none (every node live)\n";
    } else {
      o << "  iblank:";
      for (auto& [v, n] : bd.iblank_counts)
        o << " " << v << (v == 0 ? " (blanked)" : v < 0 ? " (fringe, live)" : "") << " on " << n << " nodes;";
      o << (bd.iblank_counts.count(0) ? "" : " none blanked") << "\n";
    }
  }
  o << "total: " << nodes << " nodes, " << cells << " cells, ";
  if (!faces_known)
    o << "faces " << faces_unavailable << "\n";
  else
    o << internal + external << " faces (" << internal << " internal, " << external << " external)\n";
  o << std::setprecision(6) << "bounding box: x [" << box[0] << ", " << box[3] << "], y [" << box[1] << ", " << box[4]
    << "], z [" << box[2] << ", " << box[5] << "]\n";
  for (const ScalarRange& r : scalars) {
    if (r.at.empty()) {
      o << "scalar " << r.name << ": min " << r.min << ", max " << r.max << " (live nodes)\n";
      continue;
    }
    o << r.at << " array " << r.name;
    if (r.components > 1) o << " (" << r.components << " components; magnitude)";
    if (r.min <= r.max) o << ": min " << r.min << ", max " << r.max << "\n";
    else o << ": no finite value\n";
  }
  if (!default_scalar.empty()) o << "default scalar: " << default_scalar << "\n";
  for (const std::string& s : skipped) o << "skipped: " << s << "\n";
  return o.str();
}

}  // namespace gridlight
