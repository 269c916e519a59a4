// The preintegrated optical model (docs/SPEC_NOTES.md): against the host
// reference, against the exact model, split invariance along the ray, and no
// lattice where rays graze internal faces (issue 10).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "gridlight/renderer.h"
#include "io/scene.h"
#include "kernel_test_util.h"
#include "reference/reference_renderer.h"
#include "test_util.h"

using namespace gridlight;
using json = nlohmann::json;

namespace {

using test::device;

Scene anchor(const std::string& name, int size, std::vector<std::string> sets) {
  sets.push_back("image.width=" + std::to_string(size));
  sets.push_back("image.height=" + std::to_string(size));
  return load_scene(test::shared_path("scenes/" + name), sets);
}

Image render_with(Scene s, const SceneData& d, const std::string& model, int spp = 1) {
  s.render.optical_model = model;
  s.image.samples_per_pixel = spp;
  return render_scene(device(), s, d).image;
}

// A transfer function with opacity and colour both far from linear over the
// range, so the averaged model's answer depends on where segments are split.
json nonlinear_tf(double unit_distance) {
  return {{"range", {0, 1}},
          {"unit_distance", unit_distance},
          {"color", json::array({json::array({0, 0.1, 0.2, 1}), json::array({0.35, 0.2, 1, 0.4}),
                                 json::array({0.6, 1, 0.9, 0.1}), json::array({1, 1, 0.1, 0.1})})},
          {"opacity", json::array({json::array({0, 0.02}), json::array({0.3, 0.5}), json::array({0.55, 0.03}),
                                   json::array({0.8, 0.35}), json::array({1, 0.05})})}};
}

Scene ortho_scene(int w, int h, json tf, std::array<double, 3> position, std::array<double, 3> focal,
                  double parallel_scale) {
  json j = {{"data", {{"grid", "unused"}}},
            {"image", {{"width", w}, {"height", h}}},
            {"camera", {{"position", position}, {"focal_point", focal}, {"view_up", {0, 1, 0}},
                        {"parallel_scale", parallel_scale}}},
            {"render", {{"termination", 1}}},
            {"transfer_function", tf}};
  return parse_scene(j, "");
}

// A slab [-1, 1]^2 x [0, 1] with n cells along z and s = z.
SceneData slab(int n) {
  StructuredBlock b;
  b.ni = 5;
  b.nj = 5;
  b.nk = n + 1;
  std::vector<double> s;
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) {
        b.x.push_back(-1 + 0.5 * i);
        b.y.push_back(-1 + 0.5 * j);
        b.z.push_back(double(k) / n);
        s.push_back(double(k) / n);
      }
  return test::structured_data({b}, {s});
}

}  // namespace

// Against the host reference on the anchors: ExactModel.MatchesReferenceOnAnchorsAt64
// (tests/kernels/accuracy_test.cpp) runs both models.

TEST(PreintegratedModel, SteepTransferFunctionMatchesReference) {
  if (!test::shared_available()) GTEST_SKIP() << "../shared not present";
  Scene s = anchor("bluntfin_anchor.json", 48,
                   {"render.optical_model=preintegrated", "render.termination=1",
                    "transfer_function.opacity=[[0,0],[0.4,0.05],[0.4,0.6],[0.8,1.0],[1,1.0]]"});
  SceneData d = load_scene_data(s);
  const test::VersusReference v = test::versus_reference(s, d);
  EXPECT_GT(test::mean_alpha(v.reference), 0.05);
  test::expect_reference_tolerance(v);
}

TEST(PreintegratedModel, WithinOneThousandthOfTheExactModelOnTheAnchors) {
  if (!test::shared_available()) GTEST_SKIP() << "../shared not present";
  for (const char* name : {"bluntfin_anchor.json", "post_anchor.json"}) {
    SCOPED_TRACE(name);
    Scene s = anchor(name, 128, {});
    SceneData d = load_scene_data(s);
    Scene sd = s;
    sd.render.precision = "double";
    const Image exact = render_with(sd, d, "exact");
    const Image pre = render_with(s, d, "preintegrated");
    const Image avg = render_with(s, d, "averaged");
    std::printf("%s: max |preintegrated - exact| %.3g, max |averaged - exact| %.3g\n", name,
                test::image_max_abs(pre, exact), test::image_max_abs(avg, exact));
    EXPECT_LE(test::image_max_abs(pre, exact), 1e-3);
    EXPECT_GT(test::mean_alpha(exact), 0.05);
  }
}

// Issue 10 (a): the same linear scalar through N and 2N cells along the ray.
// The residual is third order in the cell size: with this transfer function
// (five opacity points, each cell of 8 spanning a breakpoint) 8 against 16
// cells changes up to 1.5e-4, 16 against 32 1.5e-5, 32 against 64 1.5e-6
// (averaged: 1.0e-2, 2.1e-3, 6.5e-4).
TEST(PreintegratedModel, SplittingSegmentsAlongTheRayChangesNothingBeyond1e4) {
  const Scene s = ortho_scene(16, 16, nonlinear_tf(0.25), {0.05, 0.03, 5}, {0.05, 0.03, 0.5}, 0.8);
  for (int n : {16, 32}) {
    SCOPED_TRACE(n);
    const SceneData dn = slab(n), d2n = slab(2 * n);
    const double pre = test::image_max_abs(render_with(s, dn, "preintegrated"), render_with(s, d2n, "preintegrated"));
    const double avg = test::image_max_abs(render_with(s, dn, "averaged"), render_with(s, d2n, "averaged"));
    const double ex = test::image_max_abs(render_with(s, dn, "exact"), render_with(s, d2n, "exact"));
    std::printf("%d vs %d cells: max change preintegrated %.3g, averaged %.3g, exact %.3g\n", n, 2 * n, pre, avg, ex);
    EXPECT_LE(pre, 1e-4);
    EXPECT_GT(avg, 1e-4) << "the averaged model depends on where segments are split (recorded, not a goal)";
    EXPECT_GT(test::mean_alpha(render_with(s, dn, "preintegrated")), 0.3);
  }
}

// Issue 10 (b): a curvilinear grid seen nearly face-on, its i = const faces
// a few degrees off the rays: rays that graze one cross it once more, which
// splits a segment. The difference from a 16-spp exact render, row by row,
// must carry no energy at the cell spacing (16 pixels) under the
// preintegrated model; the averaged model draws the lattice.
TEST(PreintegratedModel, NoLatticeWhereRaysGrazeInternalFaces) {
  const int W = 128, H = 64, cells = 8;  // 16 pixels per cell across
  StructuredBlock b;
  b.ni = cells + 1;
  b.nj = 5;
  b.nk = 9;
  std::vector<double> s;
  for (int k = 0; k < b.nk; ++k)
    for (int j = 0; j < b.nj; ++j)
      for (int i = 0; i < b.ni; ++i) {
        const double z = double(k) / (b.nk - 1), y = -0.5 + double(j) / (b.nj - 1);
        const double x = -1 + 2.0 * i / cells + 0.04 * (z - 0.5) + 0.01 * y * y;  // tilted, slightly bent
        b.x.push_back(x);
        b.y.push_back(y);
        b.z.push_back(z);
        s.push_back(z + 0.15 * x);  // linear: any triangle interpolates it exactly
      }
  const SceneData d = test::structured_data({b}, {s});
  const Scene sc = ortho_scene(W, H, nonlinear_tf(0.3), {0, 0, 5}, {0, 0, 0.5}, 0.5);
  const Image ref = render_with(sc, d, "exact", 16);
  auto lattice = [&](const Image& im) {
    // Mean over rows of the amplitude at 1/16 cycles per pixel of the
    // difference's red+green+blue, columns 8 .. 119 (whole periods, away from
    // the grid's sides).
    double sum = 0;
    for (int y = 4; y < H - 4; ++y) {
      std::complex<double> a = 0;
      for (int x = 8; x < 120; ++x) {
        double dv = 0;
        for (int ch = 0; ch < 3; ++ch) dv += im.rgba[4 * (size_t(y) * W + x) + ch] - ref.rgba[4 * (size_t(y) * W + x) + ch];
        a += dv * std::polar(1.0, -2 * M_PI * x / 16.0);
      }
      sum += std::abs(a) / 112;
    }
    return sum / (H - 8);
  };
  const double pre = lattice(render_with(sc, d, "preintegrated")), avg = lattice(render_with(sc, d, "averaged"));
  const double ex1 = lattice(render_with(sc, d, "exact"));
  std::printf("amplitude at the cell spacing: preintegrated %.3g, averaged %.3g, exact 1 spp %.3g\n", pre, avg, ex1);
  EXPECT_GT(test::mean_alpha(ref), 0.2);
  EXPECT_LE(pre, 2e-5);
  EXPECT_GT(avg, 10 * pre) << "the averaged model draws the lattice (recorded, not a goal)";
}
