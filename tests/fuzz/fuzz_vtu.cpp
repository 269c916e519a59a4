// VTK XML unstructured grids (.vtu: ASCII, binary and appended data, zlib).
#include "gridlight/error.h"
#include "io/vtu_reader.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    gridlight::read_vtu_bytes(gridlight::fuzz::bytes(data, size), "fuzz.vtu");
  } catch (const gridlight::InputError&) {
  }
  return 0;
}
