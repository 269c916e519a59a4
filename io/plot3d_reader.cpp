// Plot3D grid, Q and function files (SPEC 2): building the grid or solution
// from the plan detection chose (see io/plot3d_detail.h for the steps and
// io/plot3d_detect.cpp for how a layout is chosen).
#include "io/plot3d_reader.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include "gridlight/error.h"
#include "io/files.h"
#include "io/huge_pages.h"
#include "io/plot3d_detail.h"

namespace gridlight {
namespace {

using namespace plot3d_detail;

}  // namespace

namespace {

Plot3DReadResult read_grid(std::string_view bytes, const std::string& name, const Plot3DFormatHint& hint) {
  Tokens tokens;
  Detection det = detect(name, bytes, hint, {Kind::Grid}, "grid", &tokens);
  const Plan& p = det.plan;
  const Source& src = det.src;

  Plot3DReadResult result;
  result.layout = p.cand.layout;
  result.warnings = std::move(det.warnings);
  result.grid.path = name;
  result.grid.blocks.resize(p.blocks.size());
  const int64_t rr = src.real_units(), ri = src.int_units();
  static const char* const kCoord[] = {"x", "y", "z"};
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    const BlockPlan& bp = p.blocks[b];
    StructuredBlock& blk = result.grid.blocks[b];
    blk.ni = int32_t(bp.n[0]);
    blk.nj = int32_t(bp.n[1]);
    blk.nk = int32_t(bp.n[2]);
    std::vector<double>* coords[] = {&blk.x, &blk.y, &blk.z};
    for (int d = 0; d < 3; ++d) {
      std::vector<double>& v = *coords[d];
      resize_on_huge_pages(v, size_t(bp.nodes));
      const int64_t base = bp.data_pos + d * bp.nodes * rr;
      if (src.reals(base, bp.nodes, v.data())) continue;
      for (int64_t n = 0; n < bp.nodes; ++n) {  // one is not finite: find the first
        const double value = src.real(base + n * rr);
        if (!std::isfinite(value))
          throw InputError(name + ": block " + std::to_string(b) + ": " + node_text(bp, n) + ": " + kCoord[d] +
                           " is " + (std::isnan(value) ? "NaN" : "infinite") + at_byte(src, base + n * rr) +
                           "; coordinates must be finite");
        v[size_t(n)] = value;
      }
    }
    if (bp.iblank_pos >= 0) {
      blk.iblank.resize(size_t(bp.nodes));
      for (int64_t n = 0; n < bp.nodes; ++n) {
        int64_t v = 0;
        src.integer(bp.iblank_pos + n * ri, &v);  // checked while planning
        blk.iblank[size_t(n)] = int32_t(v);
      }
    }
    if (bp.n[0] == 1 || bp.n[1] == 1 || bp.n[2] == 1)
      result.warnings.push_back(name + ": block " + std::to_string(b) + " is " + dims_text(bp.n, 3) +
                                ": one node thick, it has no cells and adds nothing to the volume");
  }
  return result;
}

SolutionReadResult read_solution(std::string_view bytes, const std::string& name, const StructuredGrid& grid,
                                 const Plot3DFormatHint& hint) {
  const std::string lowered = lower(name);
  const bool by_name = ends_with(lowered, ".f") || ends_with(lowered, ".fun");
  const bool function_only = hint.function_file == 1 || (hint.function_file < 0 && by_name);
  std::vector<Kind> kinds;
  if (!function_only) {
    kinds.push_back(Kind::Q);
    kinds.push_back(Kind::Overflow);
  }
  if (hint.function_file != 0) kinds.push_back(Kind::Function);
  Tokens tokens;
  Detection det = detect(name, bytes, hint, kinds, "solution", &tokens);
  const Plan& p = det.plan;
  const Source& src = det.src;

  const std::string grid_name = grid.path.empty() ? std::string("the grid") : "grid " + grid.path;
  if (p.blocks.size() != grid.blocks.size())
    throw InputError(name + ": holds " + std::to_string(p.blocks.size()) + " block" +
                     (p.blocks.size() == 1 ? "" : "s") + ", " + grid_name + " has " +
                     std::to_string(grid.blocks.size()));
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    const BlockPlan& bp = p.blocks[b];
    const StructuredBlock& g = grid.blocks[b];
    if (bp.n[0] != g.ni || bp.n[1] != g.nj || bp.n[2] != g.nk)
      throw InputError(name + ": block " + std::to_string(b) + ": solution is " + dims_text(bp.n, 3) + ", " +
                       grid_name + " block " + std::to_string(b) + " is " + std::to_string(g.ni) + "x" +
                       std::to_string(g.nj) + "x" + std::to_string(g.nk) + at_byte(src, bp.dims_pos) +
                       ": the files do not match");
  }

  SolutionReadResult result;
  result.layout = p.cand.layout;
  result.warnings = std::move(det.warnings);
  result.solution.is_function_file = p.cand.kind == Kind::Function;
  result.solution.blocks.resize(p.blocks.size());
  const int64_t rr = src.real_units();
  int64_t non_finite = 0;
  std::string first_non_finite;
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    const BlockPlan& bp = p.blocks[b];
    BlockVariables& bv = result.solution.blocks[b];
    if (bp.fs_pos >= 0)
      for (int f = 0; f < 4; ++f) bv.freestream[size_t(f)] = src.real(bp.fs_pos + f * rr);
    bv.vars.resize(size_t(bp.nvar));
    for (int64_t v = 0; v < bp.nvar; ++v) {
      std::vector<double>& out = bv.vars[size_t(v)];
      resize_on_huge_pages(out, size_t(bp.nodes));
      const int64_t base = bp.data_pos + v * bp.nodes * rr;
      if (src.reals(base, bp.nodes, out.data())) continue;
      for (int64_t n = 0; n < bp.nodes; ++n) {  // some are not finite: count them, name the first
        const double value = src.real(base + n * rr);
        if (!std::isfinite(value) && non_finite++ == 0)
          first_non_finite = "block " + std::to_string(b) + ", variable " + std::to_string(v) + ", " +
                             node_text(bp, n) + at_byte(src, base + n * rr);
        out[size_t(n)] = value;
      }
    }
  }
  if (non_finite > 0)
    result.warnings.push_back(name + ": " + std::to_string(non_finite) + " values are NaN or infinite (first: " +
                              first_non_finite + ")");
  return result;
}

}  // namespace

Plot3DReadResult read_plot3d_grid_bytes(const std::string& bytes, const std::string& name,
                                        const Plot3DFormatHint& hint) {
  return read_grid(bytes, name, hint);
}

SolutionReadResult read_plot3d_solution_bytes(const std::string& bytes, const std::string& name,
                                              const StructuredGrid& grid, const Plot3DFormatHint& hint) {
  return read_solution(bytes, name, grid, hint);
}

// Files are mapped, not copied: large grids are read in one sequential pass.
Plot3DReadResult read_plot3d_grid(const std::string& path, const Plot3DFormatHint& hint) {
  const MappedFile file(path);
  return read_grid(file.bytes(), path, hint);
}

SolutionReadResult read_plot3d_solution(const std::string& path, const StructuredGrid& grid,
                                        const Plot3DFormatHint& hint) {
  const MappedFile file(path);
  return read_solution(file.bytes(), path, grid, hint);
}

}  // namespace gridlight
