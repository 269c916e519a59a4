// Plot3D grid files (every layout detected automatically).
#include "gridlight/error.h"
#include "io/plot3d_reader.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    gridlight::read_plot3d_grid_bytes(gridlight::fuzz::bytes(data, size), "fuzz.xyz");
  } catch (const gridlight::InputError&) {
  }
  return 0;
}
