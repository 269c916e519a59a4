// Accuracy against speed: every combination of optical model, samples per
// pixel, tile, precision and termination on the anchor scenes at 256x256,
// timed (median of N frames after a warm-up) and compared with a converged
// reference (exact model, double precision, 64 samples per pixel,
// termination 1). Prints a Markdown table, the Pareto front of time against
// RMSE, and the machine and device.
//   bench_accuracy [--repeat N] [--size S] [--out FILE.md]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "bench_machine.h"
#include "gridlight/renderer.h"

using namespace gridlight;

namespace {

struct Row {
  std::string scene, model, precision;
  int spp = 1, tile = 16;
  double termination = 1, ms = 0, rmse = 0, max_abs = 0, psnr = 0;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5, size = 256;
  std::string out_path, shared = GRIDLIGHT_SHARED_DIR;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else if (a == "--size" && i + 1 < argc) size = std::atoi(argv[++i]);
    else if (a == "--out" && i + 1 < argc) out_path = argv[++i];
    else {
      std::cerr << "usage: bench_accuracy [--repeat N] [--size S] [--out FILE.md]\n";
      return 2;
    }
  }
  Device rt;
  std::vector<Row> rows;
  std::ostringstream md;
  for (const char* name : {"bluntfin_anchor", "post_anchor"}) {
    Scene base = load_scene(shared + "/scenes/" + name + ".json");
    base.image.width = base.image.height = size;
    SceneData data = load_scene_data(base);
    Scene ref_scene = base;
    ref_scene.render.optical_model = "exact";
    ref_scene.render.precision = "double";
    ref_scene.image.samples_per_pixel = 64;
    ref_scene.render.termination = 1;
    std::fprintf(stderr, "%s: reference (exact, double, 64 spp, termination 1)...\n", name);
    const Image ref = render_scene(rt, ref_scene, data).image;
    for (const char* model : {"averaged", "preintegrated", "exact"})
      for (int spp : {1, 4, 16})
        for (const char* precision : {"float", "double"})
          for (double term : {0.99, 0.999, 1.0}) {
            Image img;
            bool have_img = false;
            for (int tile : {8, 16, 32}) {
              Scene s = base;
              s.render.optical_model = model;
              s.image.samples_per_pixel = spp;
              s.render.precision = precision;
              s.render.termination = term;
              s.render.tile = tile;
              Renderer r(rt, s, data);
              RenderResult warm = r.render();
              std::vector<double> t;
              for (int k = 0; k < repeat; ++k) t.push_back(r.render().stats.t_total);
              if (!have_img) {
                img = warm.image;
                have_img = true;
              } else if (std::memcmp(img.rgba.data(), warm.image.rgba.data(), img.rgba.size() * 4) != 0) {
                std::fprintf(stderr, "error: tile %d changed the image (SPEC 7)\n", tile);
                return 1;
              }
              Row row;
              row.scene = name;
              row.model = model;
              row.precision = precision;
              row.spp = spp;
              row.tile = tile;
              row.termination = term;
              row.ms = median(t);
              double sum = 0, mx = 0;
              for (size_t i = 0; i < ref.rgba.size(); ++i) {
                const double e = double(img.rgba[i]) - double(ref.rgba[i]);
                sum += e * e;
                mx = std::max(mx, std::fabs(e));
              }
              const double mse = sum / double(ref.rgba.size());
              row.rmse = std::sqrt(mse);
              row.max_abs = mx;
              row.psnr = mse > 0 ? 10 * std::log10(1.0 / mse) : INFINITY;
              rows.push_back(row);
              std::fprintf(stderr, "%s %s spp %d %s term %.3f tile %d: %.1f ms, rmse %.3g\n", name, model, spp,
                           precision, term, tile, row.ms, row.rmse);
            }
          }
  }
  md << "# Accuracy against speed\n\n";
  md << "- machine: " << bench::machine() << "\n";
  md << "- device: " << rt.info().name << " (" << rt.info().platform << ", driver " << rt.info().driver << ", "
     << rt.info().compute_units << " compute units)\n";
  md << "- images " << size << "x" << size << "; time: median of " << repeat
     << " whole frames (transform, view sort, task order, render; grid set up once) after a warm-up\n";
  md << "- error against a converged reference: exact model, double precision, 64 samples per pixel, termination 1;"
        " RMSE and max abs over all RGBA channels, PSNR with peak 1\n";
  md << "- command: `bench/run_accuracy.sh` (builds, runs `build/bench/bench_accuracy --out bench/results/...`)\n\n";
  md << "| scene | model | spp | precision | termination | tile | ms | RMSE | max abs | PSNR dB |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const Row& r : rows) {
    std::snprintf(buf, sizeof buf, "| %s | %s | %d | %s | %g | %d | %.1f | %.3g | %.3g | %.1f |\n", r.scene.c_str(),
                  r.model.c_str(), r.spp, r.precision.c_str(), r.termination, r.tile, r.ms, r.rmse, r.max_abs, r.psnr);
    md << buf;
  }
  // Pareto front per scene: no other configuration is both faster and more accurate.
  for (const char* name : {"bluntfin_anchor", "post_anchor"}) {
    md << "\n## Pareto front, " << name << " (time against RMSE)\n\n";
    md << "| model | spp | precision | termination | tile | ms | RMSE | PSNR dB |\n|---|---|---|---|---|---|---|---|\n";
    std::vector<Row> front;
    for (const Row& a : rows) {
      if (a.scene != name) continue;
      bool dominated = false;
      for (const Row& b : rows)
        if (b.scene == name && b.ms <= a.ms && b.rmse <= a.rmse && (b.ms < a.ms || b.rmse < a.rmse)) dominated = true;
      if (!dominated) front.push_back(a);
    }
    std::sort(front.begin(), front.end(), [](const Row& x, const Row& y) { return x.ms < y.ms; });
    for (const Row& r : front) {
      std::snprintf(buf, sizeof buf, "| %s | %d | %s | %g | %d | %.1f | %.3g | %.1f |\n", r.model.c_str(), r.spp,
                    r.precision.c_str(), r.termination, r.tile, r.ms, r.rmse, r.psnr);
      md << buf;
    }
  }
  std::cout << md.str();
  if (!out_path.empty()) {
    std::ofstream out(out_path);
    out << md.str();
  }
  return 0;
}
