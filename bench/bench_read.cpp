// Plot3D read throughput (issue 12, bench/run_scaling.sh): reads a grid and
// its solution with io's readers, once to fill the page cache and then
// REPEAT times, and prints the median seconds and GB/s as JSON.
//   bench_read GRID SOLUTION [REPEAT] [FORMAT]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <vector>

#include "io/plot3d_reader.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_read GRID SOLUTION [REPEAT] [FORMAT]\n");
    return 2;
  }
  const std::string grid_path = argv[1], sol_path = argv[2];
  const int repeat = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
  const gridlight::Plot3DFormatHint hint = gridlight::Plot3DFormatHint::parse(argc > 4 ? argv[4] : "auto");
  auto file_size = [](const std::string& p) {
    struct stat st {};
    return stat(p.c_str(), &st) == 0 ? double(st.st_size) : 0.0;
  };
  const double bytes = file_size(grid_path) + file_size(sol_path);
  std::vector<double> grid_s, sol_s;
  for (int r = 0; r <= repeat; ++r) {  // r = 0 fills the page cache
    const auto t0 = std::chrono::steady_clock::now();
    const gridlight::Plot3DReadResult g = gridlight::read_plot3d_grid(grid_path, hint);
    const auto t1 = std::chrono::steady_clock::now();
    const gridlight::SolutionReadResult s = gridlight::read_plot3d_solution(sol_path, g.grid, hint);
    const auto t2 = std::chrono::steady_clock::now();
    if (r == 0) continue;
    grid_s.push_back(std::chrono::duration<double>(t1 - t0).count());
    sol_s.push_back(std::chrono::duration<double>(t2 - t1).count());
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double gs = median(grid_s), ss = median(sol_s);
  std::printf("{\"bytes\": %.0f, \"grid_s\": %.4f, \"solution_s\": %.4f, \"gb_per_s\": %.3f}\n", bytes, gs, ss,
              bytes / (gs + ss) / 1e9);
  return 0;
}
