// CGNS files (ADF or HDF5, through libcgns and a private temporary file).
#include "gridlight/error.h"
#include "io/cgns_reader.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    gridlight::read_cgns_bytes(gridlight::fuzz::bytes(data, size), "fuzz.cgns");
  } catch (const gridlight::InputError&) {
  }
  return 0;
}
