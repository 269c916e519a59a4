// Scene JSON with `--set` overrides, then what `--write-scene` does with the
// result: scene text, then up to 8 overrides, separated by NUL bytes. A
// scene that parses must write back to text that parses to the same text.
#include <cstdio>
#include <cstdlib>

#include "gridlight/error.h"
#include "gridlight/scene.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> parts = gridlight::fuzz::split_nul(data, size, 9);
  const std::string text = parts[0];
  parts.erase(parts.begin());
  // Relative paths resolve in a folder that does not exist: nothing is read.
  const std::string base = "/nonexistent-gridlight-fuzz";
  gridlight::Scene s;
  try {
    s = gridlight::parse_scene_text(text, base, "fuzz.json", parts);
  } catch (const gridlight::InputError&) {
    return 0;
  }
  const std::string written = gridlight::scene_to_json_text(s);
  gridlight::Scene back;
  try {
    back = gridlight::parse_scene_text(written, base, "written.json");
  } catch (const gridlight::InputError& e) {
    std::fprintf(stderr, "the written scene does not parse: %s\n%s\n", e.what(), written.c_str());
    std::abort();
  }
  if (gridlight::scene_to_json_text(back) != written) {
    std::fprintf(stderr, "the written scene does not round-trip:\n%s\n", written.c_str());
    std::abort();
  }
  return 0;
}
