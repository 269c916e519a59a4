// Surface meshes (OBJ, STL, PLY through assimp): the first byte picks the
// extension the file is read under, the rest is the file.
#include "gridlight/error.h"
#include "io/geometry_reader.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* names[3] = {"fuzz.obj", "fuzz.stl", "fuzz.ply"};
  try {
    gridlight::read_geometry_bytes(gridlight::fuzz::bytes(data + 1, size - 1), names[data[0] % 3], {});
  } catch (const gridlight::InputError&) {
  }
  return 0;
}
