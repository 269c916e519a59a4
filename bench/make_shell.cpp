// Writes the synthetic grid of bench/run_scaling.sh: a thick spherical shell
// of n x n x n nodes (radius 1 to 2, 270 degrees of longitude, latitude -60
// to 60 degrees) as a Plot3D multi-block grid (raw, little-endian, float32),
// a function file with one scalar, and a scene that views the whole shell.
//
//   bench_make_shell N DIR     writes DIR/shellN.xyz, DIR/shellN.f, DIR/shellN.json
//
// Written in slabs of k, so a 464^3 grid (10^8 nodes, 1.2 GB) needs no more
// memory than one slab.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

void put(std::FILE* f, const void* p, size_t bytes, const std::string& path) {
  if (std::fwrite(p, 1, bytes, f) != bytes) {
    std::fprintf(stderr, "bench_make_shell: %s: write failed\n", path.c_str());
    std::exit(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: bench_make_shell N DIR\n");
    return 2;
  }
  const long n = std::atol(argv[1]);
  if (n < 2 || n > 2000) {
    std::fprintf(stderr, "bench_make_shell: N must be 2..2000\n");
    return 2;
  }
  const std::string base = std::string(argv[2]) + "/shell" + std::to_string(n);
  const std::string gpath = base + ".xyz", fpath = base + ".f", spath = base + ".json";
  std::FILE* g = std::fopen(gpath.c_str(), "wb");
  std::FILE* f = std::fopen(fpath.c_str(), "wb");
  if (!g || !f) {
    std::fprintf(stderr, "bench_make_shell: cannot write %s\n", base.c_str());
    return 1;
  }
  const int32_t one = 1, dims[3] = {int32_t(n), int32_t(n), int32_t(n)}, fdims[4] = {int32_t(n), int32_t(n), int32_t(n), 1};
  put(g, &one, 4, gpath);
  put(g, dims, 12, gpath);
  put(f, &one, 4, fpath);
  put(f, fdims, 16, fpath);
  const double pi = 3.14159265358979323846;
  auto coord = [&](long i, long j, long k, int c) {
    const double r = 1.0 + double(i) / double(n - 1);
    const double lon = 1.5 * pi * double(j) / double(n - 1);
    const double lat = (-60.0 + 120.0 * double(k) / double(n - 1)) * pi / 180.0;
    return c == 0 ? r * std::cos(lat) * std::cos(lon) : c == 1 ? r * std::cos(lat) * std::sin(lon) : r * std::sin(lat);
  };
  std::vector<float> slab(size_t(n) * size_t(n));
  // x for every node, then y, then z (i fastest), one k slab at a time.
  for (int c = 0; c < 3; ++c)
    for (long k = 0; k < n; ++k) {
      for (long j = 0; j < n; ++j)
        for (long i = 0; i < n; ++i) slab[size_t(j) * size_t(n) + size_t(i)] = float(coord(i, j, k, c));
      put(g, slab.data(), slab.size() * 4, gpath);
    }
  for (long k = 0; k < n; ++k) {
    for (long j = 0; j < n; ++j)
      for (long i = 0; i < n; ++i) {
        const double x = coord(i, j, k, 0), y = coord(i, j, k, 1), z = coord(i, j, k, 2);
        slab[size_t(j) * size_t(n) + size_t(i)] = float(std::sin(3 * x) * std::cos(2 * y) + 0.5 * z * z);
      }
    put(f, slab.data(), slab.size() * 4, fpath);
  }
  if (std::fclose(g) || std::fclose(f)) {
    std::fprintf(stderr, "bench_make_shell: closing %s failed\n", base.c_str());
    return 1;
  }
  std::FILE* s = std::fopen(spath.c_str(), "w");
  if (!s) {
    std::fprintf(stderr, "bench_make_shell: cannot write %s\n", spath.c_str());
    return 1;
  }
  const std::string name = "shell" + std::to_string(n);
  std::fprintf(s,
               "{\n"
               "  \"data\": { \"grid\": \"%s.xyz\", \"solution\": \"%s.f\", \"format\": \"raw,little,multi,float32,no-iblank,function\", \"scalar\": \"f0\" },\n"
               "  \"transfer_function\": { \"range\": \"auto\",\n"
               "    \"color\": [[0.0, 0.1, 0.2, 1.0], [0.5, 1.0, 1.0, 1.0], [1.0, 1.0, 0.3, 0.0]],\n"
               "    \"opacity\": [[0.0, 0.0], [0.4, 0.02], [1.0, 0.2]], \"unit_distance\": \"auto\" },\n"
               "  \"camera\": { \"projection\": \"orthographic\", \"position\": [4, -5, 3], \"focal_point\": [0, 0, 0],\n"
               "              \"view_up\": [0, 0, 1], \"parallel_scale\": 2.3 },\n"
               "  \"image\": { \"width\": 512, \"height\": 512, \"background\": [0, 0, 0], \"samples_per_pixel\": 1 },\n"
               "  \"render\": { \"optical_model\": \"averaged\", \"termination\": 0.999, \"tile\": 16, \"precision\": \"float\" }\n"
               "}\n",
               name.c_str(), name.c_str());
  std::fclose(s);
  return 0;
}
