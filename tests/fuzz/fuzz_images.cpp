// The EXR and PNG readers the tests and tools use: the first byte picks the
// reader, the rest is the file.
#include "gridlight/error.h"
#include "gridlight/image.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string file = gridlight::fuzz::bytes(data + 1, size - 1);
  try {
    if (data[0] & 1) {
      gridlight::decode_exr(file, "fuzz.exr");
    } else {
      int w = 0, h = 0;
      gridlight::decode_png_rgb(file, "fuzz.png", &w, &h);
    }
  } catch (const gridlight::InputError&) {
  }
  return 0;
}
