#include "io/demo_dataset.h"

#include <cmath>
#include <filesystem>

#include "gridlight/demo.h"
#include "gridlight/error.h"
#include "gridlight/output.h"
#include "io/plot3d_reader.h"

namespace gridlight {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGamma = 1.4;

// Potential flow past a unit cylinder (free stream along x, speed 1), with a
// mild swirl in z so that the field varies in all three directions. The
// thermodynamic state follows from Bernoulli's relation, clamped positive.
void flow_at(double x, double y, double z, double q[5]) {
  const double r2 = std::max(x * x + y * y, 1e-6);
  const double c2 = (x * x - y * y) / r2, s2 = 2 * x * y / r2;  // cos 2theta, sin 2theta
  const double u = 1 - c2 / r2, v = -s2 / r2, w = 0.15 * std::sin(kPi * z) * std::exp(-0.2 * r2);
  const double speed2 = u * u + v * v + w * w;
  const double mach_inf = 0.4;
  const double p_inf = 1.0 / (kGamma * mach_inf * mach_inf);
  const double p = std::max(p_inf + 0.5 * (1 - speed2), 0.2 * p_inf);
  const double rho = std::pow(p / p_inf, 1 / kGamma);
  q[0] = rho;
  q[1] = rho * u;
  q[2] = rho * v;
  q[3] = rho * w;
  q[4] = p / (kGamma - 1) + 0.5 * rho * speed2;
}

void add_block(DemoDataset& d, StructuredBlock&& b) {
  BlockVariables vars;
  vars.freestream = {0.4, 0.0, 1.0e6, 0.0};
  vars.vars.assign(5, std::vector<double>(size_t(b.node_count())));
  for (int64_t n = 0; n < b.node_count(); ++n) {
    double q[5];
    flow_at(b.x[size_t(n)], b.y[size_t(n)], b.z[size_t(n)], q);
    for (int v = 0; v < 5; ++v) vars.vars[size_t(v)][size_t(n)] = q[v];
  }
  d.grid.blocks.push_back(std::move(b));
  d.solution.blocks.push_back(std::move(vars));
}

}  // namespace

DemoDataset make_demo_dataset() {
  DemoDataset d;
  d.grid.path = "(built-in demo)";

  // Block 0: O-grid, i around the cylinder (seam at theta = 0 duplicated),
  // j outward from r = 1 to r = 3 with clustering at the wall, k along z.
  StructuredBlock o;
  o.ni = 49;
  o.nj = 17;
  o.nk = 9;
  for (int k = 0; k < o.nk; ++k)
    for (int j = 0; j < o.nj; ++j)
      for (int i = 0; i < o.ni; ++i) {
        const double theta = 2 * kPi * i / (o.ni - 1);
        const double s = double(j) / (o.nj - 1);
        const double r = 1 + 2 * s * s * (1 + 0.08 * std::sin(3 * theta) * s);
        const double z = -1 + 2.0 * k / (o.nk - 1);
        o.x.push_back(r * std::cos(theta));
        o.y.push_back(r * std::sin(theta));
        o.z.push_back(z + 0.05 * s * std::sin(2 * theta));
      }
  add_block(d, std::move(o));

  // Block 1: background box with a hole where the O-grid sits.
  StructuredBlock bg;
  bg.ni = 41;
  bg.nj = 25;
  bg.nk = 9;
  for (int k = 0; k < bg.nk; ++k)
    for (int j = 0; j < bg.nj; ++j)
      for (int i = 0; i < bg.ni; ++i) {
        const double x = -6 + 16.0 * i / (bg.ni - 1), y = -5 + 10.0 * j / (bg.nj - 1);
        bg.x.push_back(x);
        bg.y.push_back(y);
        bg.z.push_back(-1 + 2.0 * k / (bg.nk - 1));
        bg.iblank.push_back(x * x + y * y < 2.4 * 2.4 ? 0 : 1);
      }
  add_block(d, std::move(bg));
  return d;
}

nlohmann::json demo_scene_json(const std::string& grid_file, const std::string& q_file) {
  using nlohmann::json;
  return json{
      {"data", {{"grid", grid_file}, {"solution", q_file}, {"format", "auto"}, {"scalar", "velocity_magnitude"}}},
      {"transfer_function",
       {{"range", "auto"},
        {"color", json::array({json::array({0.0, 0.1, 0.3, 1.0}), json::array({0.35, 0.3, 0.8, 0.9}),
                               json::array({0.5, 0.85, 0.85, 0.85}), json::array({0.7, 1.0, 0.8, 0.2}),
                               json::array({1.0, 0.9, 0.1, 0.1})})},
        {"opacity", json::array({json::array({0.0, 0.3}), json::array({0.3, 0.05}), json::array({0.5, 0.012}),
                                 json::array({0.7, 0.05}), json::array({1.0, 0.6})})},
        {"unit_distance", "auto"}}},
      {"camera",
       {{"projection", "orthographic"},
        {"position", json::array({9.0, -14.0, 16.0})},
        {"focal_point", json::array({2.0, 0.0, 0.0})},
        {"view_up", json::array({0.0, 0.0, 1.0})},
        {"parallel_scale", 6.5}}},
      {"image", {{"width", 512}, {"height", 384}, {"background", json::array({0.02, 0.02, 0.05})}}},
      {"render", {{"optical_model", "preintegrated"}, {"termination", 0.999}, {"tile", 16}, {"precision", "float"}}}};
}

std::vector<std::string> write_demo_files(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create directory: " + ec.message());
  DemoDataset d = make_demo_dataset();
  const std::string xyz = dir + "/demo.xyz", q = dir + "/demo.q", scene = dir + "/demo.json";
  write_plot3d_grid(xyz, d.grid);
  write_plot3d_q(q, d.grid, d.solution);
  write_text_file(scene, demo_scene_json("demo.xyz", "demo.q").dump(2) + "\n");
  return {xyz, q, scene};
}

}  // namespace gridlight
