#pragma once
// Plot3D readers (SPEC 2): grid (xyz), Q (solution) and function files, every
// variant detected automatically; a format string can pin any part of it.
#include <string>
#include <vector>

#include "io/grid.h"

namespace gridlight {

// The layout of one Plot3D file. Each field is either fixed by the user's
// format string or found by detection.
struct Plot3DLayout {
  bool ascii = false;
  bool fortran_records = false;  // binary only: record markers
  int record_marker = 4;         // Fortran records: 4-byte markers, or 8 (gfortran -frecord-marker=8, old Cray)
  bool subrecords = false;       // Fortran records split into subrecords (gfortran's records over 2 GiB)
  bool big_endian = false;       // binary only
  bool multi_block = false;      // block count first
  bool double_precision = false; // 64-bit reals (binary only)
  bool iblank = false;           // grid files only
  std::string describe() const;  // e.g. "binary, Fortran records, big-endian, multi-block, float64, iblank"
};

// A format string is "auto" or comma-separated tokens, each pinning one
// property, the rest detected: ascii|binary, fortran|raw, big|little,
// multi|single, float32|float64, iblank|no-iblank, marker4|marker8 (the
// Fortran record markers' size), and for solution files q|function. Unknown tokens are an InputError naming the token.
struct Plot3DFormatHint {
  // -1 unknown (detect), 0 false, 1 true
  int ascii = -1, fortran_records = -1, big_endian = -1, multi_block = -1,
      double_precision = -1, iblank = -1, function_file = -1;
  int record_marker = -1;  // -1 detect, else 4 or 8
  static Plot3DFormatHint parse(const std::string& format);
};

struct Plot3DReadResult {
  StructuredGrid grid;
  Plot3DLayout layout;
  std::vector<std::string> warnings;  // one line each
};

struct SolutionReadResult {
  Solution solution;
  Plot3DLayout layout;
  std::vector<std::string> warnings;
};

// Read a grid file. Throws InputError with one line:
//   "<path>: block <b>: <problem> (at byte <offset>): expected <x>, found <y>"
// for a 2D grid, truncated file, impossible/overflowing sizes, NaN/Inf
// coordinates, trailing bytes >= one value per node, or bytes that fit no layout.
Plot3DReadResult read_plot3d_grid(const std::string& path, const Plot3DFormatHint& hint = {});

// Read a Q file (or, when hint.function_file is 1 or the file name ends in .f
// or .fun, a function file) whose blocks must match `grid` in count and
// dimensions.
SolutionReadResult read_plot3d_solution(const std::string& path, const StructuredGrid& grid,
                                        const Plot3DFormatHint& hint = {});

// The same from a file's bytes already in memory (fuzzers, uploads): `name`
// stands for the path, in messages, in the grid's path and (for solutions)
// in the .f / .fun rule. The path versions read the file and call these.
Plot3DReadResult read_plot3d_grid_bytes(const std::string& bytes, const std::string& name,
                                        const Plot3DFormatHint& hint = {});
SolutionReadResult read_plot3d_solution_bytes(const std::string& bytes, const std::string& name,
                                              const StructuredGrid& grid, const Plot3DFormatHint& hint = {});

// Write a grid / Q file (binary, Fortran records, little-endian, multi-block,
// float64, iblank when the grid has one); used by `gridlight demo --write`.
void write_plot3d_grid(const std::string& path, const StructuredGrid& grid);
void write_plot3d_q(const std::string& path, const StructuredGrid& grid, const Solution& q);

}  // namespace gridlight
