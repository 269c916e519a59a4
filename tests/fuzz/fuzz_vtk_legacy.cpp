// VTK legacy (.vtk) mesh files.
#include "gridlight/error.h"
#include "io/vtk_legacy_reader.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    gridlight::read_vtk_legacy_bytes(gridlight::fuzz::bytes(data, size), "fuzz.vtk");
  } catch (const gridlight::InputError&) {
  }
  return 0;
}
