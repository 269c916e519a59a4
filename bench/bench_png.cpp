// PNG encoding of a rendered frame, as gridlight serve sends it: the median
// of 21 encodes (float RGBA to 8-bit RGB over the background, then libpng),
// the PNG's size and its ratio to the raw 8-bit RGB.
//   bench_png SCENE [WIDTH HEIGHT]    prints one JSON object
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/bench_machine.h"
#include "gridlight/dataset.h"
#include "gridlight/image.h"
#include "gridlight/renderer.h"

using namespace gridlight;

int main(int argc, char** argv) {
  if (argc != 2 && argc != 4) {
    std::fprintf(stderr, "usage: bench_png SCENE [WIDTH HEIGHT]\n");
    return 2;
  }
  std::vector<std::string> sets;
  if (argc == 4) sets = {std::string("image.width=") + argv[2], std::string("image.height=") + argv[3]};
  const Scene scene = load_scene(argv[1], sets);
  const SceneData data = load_scene_data(scene);
  Device device;
  const RenderResult r = render_scene(device, scene, data);
  std::vector<double> ms;
  size_t bytes = 0;
  for (int k = 0; k < 21; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    bytes = encode_png(r.image, scene.image.background).size();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  const size_t raw = size_t(r.image.width) * size_t(r.image.height) * 3;
  std::printf("{\"machine\": \"%s\", \"image\": \"%dx%d\", \"encode_ms_median\": %.3f, \"encode_ms_min\": %.3f, "
              "\"png_bytes\": %zu, \"raw_bytes\": %zu, \"ratio\": %.2f, \"saved_percent\": %.1f}\n",
              bench::machine().c_str(), r.image.width, r.image.height, ms[ms.size() / 2], ms[0], bytes, raw,
              double(raw) / double(bytes), 100.0 * (1.0 - double(bytes) / double(raw)));
  return 0;
}
