// A Plot3D grid and a function file: [4-byte little-endian grid length][grid][function file].
#include "gridlight/error.h"
#include "io/plot3d_reader.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string grid, f;
  if (!gridlight::fuzz::split_pair(data, size, &grid, &f)) return 0;
  try {
    const gridlight::Plot3DReadResult g = gridlight::read_plot3d_grid_bytes(grid, "fuzz.xyz");
    gridlight::read_plot3d_solution_bytes(f, "fuzz.f", g.grid);
  } catch (const gridlight::InputError&) {
  }
  return 0;
}
