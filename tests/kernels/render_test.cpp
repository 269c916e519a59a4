// The renderer's kernels against the host reference renderer
// (tests/reference), plus the SPEC 5-7 invariants.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "gridlight/renderer.h"
#include "io/demo_dataset.h"
#include "io/plot3d_reader.h"
#include "io/scalars.h"
#include "reference/reference_renderer.h"
#include "kernel_test_util.h"
#include "test_util.h"

using namespace gridlight;
using nlohmann::json;

namespace {

using test::box_block;
using test::device;

// A box grid of ni x nj x nk nodes spanning [x0,x1]x[y0,y1]x[z0,z1], scalar f(x,y,z).
SceneData make_data(std::vector<StructuredBlock> blocks,
                    double (*field)(double, double, double) = [](double x, double y, double z) {
                      return 0.5 + 0.3 * std::sin(x) * std::cos(0.7 * y) + 0.1 * z;
                    }) {
  std::vector<std::vector<double>> scalar;
  for (auto& b : blocks) {
    std::vector<double> s;
    for (size_t n = 0; n < b.x.size(); ++n) s.push_back(field(b.x[n], b.y[n], b.z[n]));
    scalar.push_back(s);
  }
  return test::structured_data(std::move(blocks), scalar);
}

json base_scene(int w, int h) {
  return json{{"data", {{"grid", "unused.xyz"}}},
              {"image", {{"width", w}, {"height", h}}},
              {"transfer_function",
               {{"color", json::array({json::array({0, 0.1, 0.2, 1}), json::array({0.5, 1, 1, 0.3}),
                                       json::array({1, 1, 0.2, 0})})},
                {"opacity", json::array({json::array({0, 0.05}), json::array({0.4, 0.3}), json::array({1, 0.8})})}}}};
}

// The built-in demo dataset, velocity magnitude.
SceneData demo_data() {
  DemoDataset demo = make_demo_dataset();
  std::vector<std::vector<double>> scalar;
  for (size_t b = 0; b < demo.grid.blocks.size(); ++b)
    scalar.push_back(derive_scalar(demo.solution, b, "velocity_magnitude"));
  return test::structured_data(demo.grid.blocks, scalar);
}

Image render_kernel(const Scene& s, const SceneData& d) { return render_scene(device(), s, d).image; }

void expect_matches_reference(const json& j, const SceneData& d, double rmse_max = 1e-5, double abs_max = 1e-3) {
  Scene s = parse_scene(j, "");
  reference::ReferenceStats rs;
  const test::VersusReference v = test::versus_reference(s, d, &rs);
  const Image &k = v.kernel, &r = v.reference;
  EXPECT_GT(test::mean_alpha(r), 0.01) << "the test scene must show something";
  EXPECT_LE(v.rmse, rmse_max);
  EXPECT_LE(v.max_abs, abs_max);
  EXPECT_EQ(rs.odd_samples, 0u) << "every ray crosses closed surfaces an even number of times";
  // N and Z agree too.
  for (size_t p = 0; p < r.n.size(); ++p) {
    ASSERT_EQ(k.n[p], r.n[p]) << "crossing count at pixel " << p;
  }
}

}  // namespace

TEST(RenderKernel, SmallWarpedBlockOrthographicMatchesReference) {
  SceneData d = make_data({box_block(7, 6, 5, -1, 1, -1, 1, -0.8, 0.8, 0.07)});
  json j = base_scene(48, 40);
  j["camera"] = {{"position", {3, 2, 6}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}}, {"parallel_scale", 1.6}};
  expect_matches_reference(j, d);
}

TEST(RenderKernel, SmallWarpedBlockPerspectiveMatchesReference) {
  SceneData d = make_data({box_block(7, 6, 5, -1, 1, -1, 1, -0.8, 0.8, 0.07)});
  json j = base_scene(40, 48);
  j["camera"] = {{"projection", "perspective"}, {"position", {2, 1.5, 4}}, {"focal_point", {0, 0, 0}},
                 {"view_up", {0, 1, 0}}, {"view_angle", 40}};
  expect_matches_reference(j, d);
}

TEST(RenderKernel, SamplesPerPixel4And16MatchReference) {
  SceneData d = make_data({box_block(6, 6, 6, -1, 1, -1, 1, -1, 1, 0.05)});
  for (int spp : {4, 16}) {
    json j = base_scene(24, 24);
    j["image"]["samples_per_pixel"] = spp;
    j["camera"] = {{"position", {1, 3, 5}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}}, {"parallel_scale", 1.7}};
    expect_matches_reference(j, d);
  }
}

TEST(RenderKernel, TwoOverlappingBlocksMatchReference) {
  SceneData d = make_data({box_block(6, 5, 5, -1, 0.5, -1, 1, -1, 1, 0.03), box_block(5, 6, 4, -0.3, 1.2, -0.6, 1.3, -0.7, 0.9)});
  json j = base_scene(48, 48);
  j["camera"] = {{"position", {1, 2, 5}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}}, {"parallel_scale", 1.8}};
  expect_matches_reference(j, d);
}

TEST(RenderKernel, DemoDatasetMatchesReference) {
  SceneData d = demo_data();
  json j = demo_scene_json("unused", "unused");
  j["image"]["width"] = 64;
  j["image"]["height"] = 48;
  expect_matches_reference(j, d);
}

// The averaged model reads a transfer function of up to GL_TF_SELECT_KNOTS (8)
// merged knots by compares and selects, a longer one through its uniform
// index, and one whose knots lie closer than the finest index allows by a
// linear search (kernels/composite.h): each against the reference, the
// select path at its limit and one knot past it.
TEST(RenderKernel, AveragedTransferFunctionsOfFewAndManyKnotsMatchReference) {
  SceneData d = demo_data();
  // Opacity points at u = 0 and at each of `inner` (colour points at 0 and
  // 1): merged knots 0, the inner points, then 1.
  auto with_opacity = [](const std::vector<double>& inner) {
    json j = demo_scene_json("unused", "unused");
    j["image"]["width"] = 64;
    j["image"]["height"] = 48;
    j["render"]["optical_model"] = "averaged";
    j["transfer_function"]["color"] = json::array({json::array({0, 0.1, 0.2, 1}), json::array({1, 1, 0.8, 0.1})});
    json op = json::array({json::array({0, 0.02})});
    for (size_t k = 0; k < inner.size(); ++k)
      op.push_back(json::array({inner[k], 0.05 + 0.5 * double(k % 3) / 2.0}));
    op.push_back(json::array({1, 0.3}));
    j["transfer_function"]["opacity"] = op;
    return j;
  };
  const std::vector<double> six = {0.1, 0.25, 0.4, 0.55, 0.7, 0.85};  // 8 knots: the select path's limit
  const std::vector<double> seven = {0.1, 0.2, 0.35, 0.5, 0.6, 0.75, 0.9};  // 9: the uniform index
  const std::vector<double> close = {0.3, 0.30001, 0.6, 0.60001, 0.8, 0.80001, 0.9};  // 9, too close for it
  for (const auto& inner : {std::vector<double>{0.5}, six, seven, close}) {
    SCOPED_TRACE("merged knots: " + std::to_string(inner.size() + 2) + ", first inner " + std::to_string(inner[0]) +
                 ", second " + std::to_string(inner.size() > 1 ? inner[1] : -1.0));
    expect_matches_reference(with_opacity(inner), d);
  }
}

TEST(RenderKernel, AnchorScenesAt64MatchReferenceWithEqualCrossingCounts) {
  if (!test::shared_available()) GTEST_SKIP() << "../shared not present";
  for (const char* name : {"bluntfin_anchor.json", "post_anchor.json"}) {
    SCOPED_TRACE(name);
    Scene s = load_scene(test::shared_path(std::string("scenes/") + name), {"image.width=64", "image.height=64"});
    SceneData d = load_scene_data(s);
    const test::VersusReference v = test::versus_reference(s, d);
    test::expect_reference_tolerance(v);
    EXPECT_GT(test::mean_alpha(v.reference), 0.05);
    for (size_t p = 0; p < v.reference.n.size(); ++p)
      ASSERT_EQ(v.kernel.n[p], v.reference.n[p]) << "crossings at pixel " << p;
  }
}

// SPEC 6's Z channel: the t where a pixel's first contribution starts (an
// inside segment or a wall), the minimum over its samples, infinite where
// none. Against the reference on the anchors for every optical model, with
// a wall that ends some rays, and from a perspective camera inside a grid,
// whose first segments are clipped at t = 0 (the walk's other branch).
// Tolerance: float t, 1e-5 of the depth range plus the farthest depth.
namespace {
void expect_z_like_reference(const test::VersusReference& v) {
  float lo = INFINITY, hi = -INFINITY;
  size_t finite = 0;
  for (float z : v.reference.z)
    if (std::isfinite(z)) lo = std::min(lo, z), hi = std::max(hi, z), ++finite;
  ASSERT_GT(finite, v.reference.z.size() / 10);
  const double tol = 1e-5 * std::max(1.0, double(hi) - double(lo) + std::fabs(double(hi)));
  for (size_t p = 0; p < v.reference.z.size(); ++p) {
    const float zk = v.kernel.z[p], zr = v.reference.z[p];
    if (std::isinf(zr)) {
      ASSERT_TRUE(std::isinf(zk)) << "pixel " << p << ": Z " << zk << ", the reference has none";
    } else {
      ASSERT_NEAR(zk, zr, tol) << "pixel " << p;
    }
  }
}
}  // namespace

TEST(RenderKernel, ZIsWhereTheFirstContributionStartsLikeTheReference) {
  for (const char* model : {"averaged", "preintegrated"}) {
    SCOPED_TRACE(std::string("inside the grid, ") + model);
    SceneData d = make_data({box_block(8, 8, 8, -2, 2, -2, 2, -2, 2, 0.05)});
    json j = base_scene(32, 32);
    j["camera"] = {{"projection", "perspective"}, {"position", {0.1, 0.2, 0.3}}, {"focal_point", {0.1, 0.2, -1}},
                   {"view_up", {0, 1, 0}}, {"view_angle", 60}};
    j["render"]["optical_model"] = model;
    expect_z_like_reference(test::versus_reference(parse_scene(j, ""), d));
  }
  if (!test::shared_available()) GTEST_SKIP() << "../shared not present";
  struct Case {
    const char* scene;
    std::vector<std::string> extra;
  };
  const std::vector<Case> cases = {
      {"bluntfin_anchor.json", {}},
      {"bluntfin_anchor.json", {"render.optical_model=preintegrated"}},
      {"bluntfin_anchor.json", {"render.optical_model=exact"}},
      {"post_anchor.json", {"render.optical_model=preintegrated", "render.termination=0.9"}},
      {"bluntfin_anchor.json", {R"(walls=[{"block":0,"surface":"jmin","color":[0.9,0.6,0.3]}])"}},
      {"bluntfin_anchor.json",
       {"camera.projection=perspective", "camera.view_angle=35", "render.optical_model=preintegrated"}},
  };
  for (const Case& c : cases) {
    std::vector<std::string> o = {"image.width=64", "image.height=64"};
    o.insert(o.end(), c.extra.begin(), c.extra.end());
    std::string trace = c.scene;
    for (const std::string& e : c.extra) trace += " " + e;
    SCOPED_TRACE(trace);
    Scene s = load_scene(test::shared_path(std::string("scenes/") + c.scene), o);
    SceneData d = load_scene_data(s);
    expect_z_like_reference(test::versus_reference(s, d));
  }
}

TEST(RenderKernel, RaysThroughNodesAndEdgesCrossEvenlyWithoutSeamsAndMatchTheSlabFormula) {
  // Nodes on integers; samples land exactly on nodes and edges.
  SceneData d = make_data({box_block(9, 9, 4, 0, 8, 0, 8, 0, 3)}, [](double, double, double) { return 0.5; });
  for (int spp : {1, 4}) {
    json j = base_scene(16, 16);
    j["image"]["samples_per_pixel"] = spp;
    j["camera"] = {{"position", {4.5, 4.5, 10}}, {"focal_point", {4.5, 4.5, 0}}, {"view_up", {0, 1, 0}},
                   {"parallel_scale", 8}};
    j["render"]["termination"] = 1;
    Scene s = parse_scene(j, "");
    Image k = render_kernel(s, d);
    // Pixel (i, j) centre sits at world x = i - 3, y = 12 - j (spp 1); the grid covers [0, 8]^2.
    float ref_alpha = -1;
    for (int jj = 0; jj < 16; ++jj)
      for (int ii = 0; ii < 16; ++ii) {
        const size_t p = size_t(jj) * 16 + size_t(ii);
        const double n = k.n[p];
        if (spp == 1) {
          EXPECT_EQ(std::fmod(n, 2.0), 0.0) << "odd crossing count at " << ii << "," << jj;
        }
        const double x = ii - 3, y = 12 - jj;
        if (x > 0.5 && x < 7.5 && y > 0.5 && y < 7.5) {
          if (ref_alpha < 0) ref_alpha = k.rgba[4 * p + 3];
          EXPECT_NEAR(k.rgba[4 * p + 3], ref_alpha, 1e-6) << "seam at " << ii << "," << jj;
        }
      }
    EXPECT_GT(ref_alpha, 0.0f);
    // All scalars equal: u = 0, a(0) = 0.05; a slab 3 thick gives alpha = 1 - exp(-rho * 3).
    const double rho = -std::log(1 - 0.05) / (std::sqrt(8.0 * 8 + 8 * 8 + 9) / 100);
    EXPECT_NEAR(ref_alpha, 1 - std::exp(-rho * 3), 1e-5);
  }
}

TEST(RenderKernel, BitIdenticalAcrossTileSizesAndWorkerCounts) {
  SceneData d = make_data({box_block(10, 8, 7, -1, 1, -1, 1, -1, 1, 0.06)});
  json j = base_scene(70, 50);
  j["image"]["samples_per_pixel"] = 4;
  j["camera"] = {{"position", {2, 3, 5}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}}, {"parallel_scale", 1.6}};
  // Every model in double too: 32x32 tiles are 1024 work-items, each with its
  // private compositing chunks on PoCL's thread stack (a 7 KiB chunk once
  // overflowed it in double precision).
  for (const auto& [model, precision] : std::vector<std::pair<std::string, std::string>>{
           {"preintegrated", "float"}, {"preintegrated", "double"}, {"averaged", "double"}, {"exact", "double"}}) {
    SCOPED_TRACE(model + " " + precision);
    j["render"]["optical_model"] = model;
    j["render"]["precision"] = precision;
    Image first;
    bool have = false;
    for (int tile : {8, 16, 32})
      for (uint32_t workers : {1u, 2u, 3u}) {
        RenderOptions opts;
        opts.workers = workers;
        j["render"]["tile"] = tile;
        Image img = render_scene(device(), parse_scene(j, ""), d, opts).image;
        if (!have) {
          first = img;
          have = true;
          continue;
        }
        ASSERT_EQ(img.rgba.size(), first.rgba.size());
        EXPECT_EQ(std::memcmp(img.rgba.data(), first.rgba.data(), img.rgba.size() * sizeof(float)), 0)
            << "tile " << tile << ", workers " << workers;
      }
    EXPECT_GT(test::mean_alpha(first), 0.01);
  }
}

TEST(RenderKernel, IblankVoidIsEmptyAndMatchesReference) {
  StructuredBlock b = box_block(9, 9, 5, -2, 2, -2, 2, -1, 1);
  b.iblank.assign(b.x.size(), 1);
  for (int k = 0; k < 5; ++k)
    for (int jj = 3; jj <= 5; ++jj)
      for (int ii = 3; ii <= 5; ++ii) b.iblank[size_t(b.node_index(ii, jj, k))] = 0;
  SceneData d = make_data({b});
  json j = base_scene(32, 32);
  j["camera"] = {{"position", {0, 0, 5}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}}, {"parallel_scale", 2.2}};
  Scene s = parse_scene(j, "");
  Image k = render_kernel(s, d);
  // The void spans nodes 3..5 -> cells 2..5 are void: x in (-1, 1) around the axis is empty.
  const size_t centre = size_t(16) * 32 + 16;
  EXPECT_EQ(k.rgba[4 * centre + 3], 0.0f) << "looking down the void";
  EXPECT_GT(k.rgba[4 * (size_t(16) * 32 + 3) + 3], 0.0f) << "live cells beside it";
  Image r = reference::render_reference(s, d);
  EXPECT_LE(test::image_max_abs(k, r), 1e-3);
}

TEST(RenderKernel, WallsAreOpaqueAndMatchReference) {
  SceneData d = make_data({box_block(6, 6, 4, -1, 1, -1, 1, -1, 1, 0.04)});
  json j = base_scene(32, 32);
  j["camera"] = {{"position", {0.5, 0.7, 5}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}}, {"parallel_scale", 1.3}};
  j["walls"] = json::array({{{"block", 0}, {"surface", "kmin"}, {"color", {0.9, 0.5, 0.2}}}});
  j["render"]["termination"] = 1;  // no early stop in front of the wall
  Scene s = parse_scene(j, "");
  const test::VersusReference v = test::versus_reference(s, d);
  const Image& k = v.kernel;
  EXPECT_EQ(k.rgba[4 * (size_t(16) * 32 + 16) + 3], 1.0f);
  test::expect_reference_tolerance(v);
}

TEST(RenderKernel, PerspectiveCameraInsideTheGridSeesEveryPixelAndMatchesReference) {
  SceneData d = make_data({box_block(8, 8, 8, -2, 2, -2, 2, -2, 2, 0.05)});
  json j = base_scene(32, 32);
  j["camera"] = {{"projection", "perspective"}, {"position", {0.1, 0.2, 0.3}}, {"focal_point", {0.1, 0.2, -1}},
                 {"view_up", {0, 1, 0}}, {"view_angle", 60}};
  Scene s = parse_scene(j, "");
  const test::VersusReference v = test::versus_reference(s, d);
  const Image& k = v.kernel;
  for (size_t p = 0; p < k.rgba.size() / 4; ++p) ASSERT_GT(k.rgba[4 * p + 3], 0.0f) << "pixel " << p << " sees nothing";
  test::expect_reference_tolerance(v);
}

TEST(RenderKernel, EverythingCulledGivesBackground) {
  SceneData d = make_data({box_block(5, 5, 5, -1, 1, -1, 1, -1, 1)});
  json j = base_scene(16, 16);
  j["camera"] = {{"position", {50, 0, 5}}, {"focal_point", {50, 0, 0}}, {"view_up", {0, 1, 0}}, {"parallel_scale", 1}};
  RenderResult r = render_scene(device(), parse_scene(j, ""), d);
  EXPECT_EQ(r.stats.faces_in_image, 0u);
  EXPECT_EQ(r.stats.faces_culled, r.stats.faces_total);
  for (float v : r.image.rgba) ASSERT_EQ(v, 0.0f);
}

TEST(RenderKernel, OversizedTilesAreRefusedNotCrashed) {
  SceneData d = make_data({box_block(5, 5, 5, -1, 1, -1, 1, -1, 1)});
  json j = base_scene(64, 64);
  j["render"]["tile"] = 64;
  try {
    render_scene(device(), parse_scene(j, ""), d);
    ADD_FAILURE() << "a 64x64 tile must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("render.tile"), std::string::npos) << e.what();
  }
}

TEST(RenderKernel, BlocksOutsideTheViewAreSkippedBeforeFaceWork) {
  SceneData both = make_data({box_block(6, 6, 6, -1, 1, -1, 1, -1, 1, 0.03), box_block(5, 5, 5, 40, 42, 40, 42, -1, 1)});
  SceneData first = make_data({box_block(6, 6, 6, -1, 1, -1, 1, -1, 1, 0.03)});
  json j = base_scene(32, 32);
  j["camera"] = {{"position", {0.5, 0.5, 5}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}}, {"parallel_scale", 1.4}};
  // The same range and unit distance for both datasets (their "auto" values
  // differ: the far block widens the bounding box).
  j["transfer_function"]["range"] = {0.0, 1.0};
  j["transfer_function"]["unit_distance"] = 0.05;
  RenderResult r = render_scene(device(), parse_scene(j, ""), both);
  bool skipped = false;
  for (auto& s : r.stats.skipped) skipped = skipped || s.find("block 1: outside the view") != std::string::npos;
  EXPECT_TRUE(skipped);
  EXPECT_EQ(r.stats.faces_in_image + r.stats.faces_culled, r.stats.faces_total);
  RenderResult one = render_scene(device(), parse_scene(j, ""), first);
  // Positions are relative to the visible blocks' centre, so the far block
  // costs no float precision either.
  EXPECT_EQ(std::memcmp(r.image.rgba.data(), one.image.rgba.data(), r.image.rgba.size() * sizeof(float)), 0);
  EXPECT_GT(test::mean_alpha(one.image), 0.05);
}

TEST(RenderKernel, WallsOnEverySurfaceWithIndexRangesMatchTheReference) {
  SceneData d = make_data({box_block(7, 6, 5, -1, 1, -1, 1, -1, 1, 0.04)});
  for (const char* surface : {"imin", "imax", "jmin", "jmax", "kmin", "kmax"}) {
    SCOPED_TRACE(surface);
    json j = base_scene(32, 32);
    j["camera"] = {{"position", {2.5, 2.0, 4.0}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}},
                   {"parallel_scale", 1.6}};
    j["walls"] = json::array({{{"block", 0}, {"surface", surface}, {"i", {1, 4}}, {"k", {0, 3}},
                               {"color", {0.9, 0.5, 0.2}}},
                              {{"block", 0}, {"surface", surface}, {"j", {2, 5}}, {"color", {0.2, 0.6, 0.9}}}});
    j["render"]["termination"] = 1;
    Scene s = parse_scene(j, "");
    const test::VersusReference v = test::versus_reference(s, d);
    test::expect_reference_tolerance(v);
    bool opaque = false;
    for (size_t p = 3; p < v.kernel.rgba.size(); p += 4) opaque = opaque || v.kernel.rgba[p] == 1.0f;
    EXPECT_TRUE(opaque) << "some pixel must see a wall";
  }
}

TEST(RenderKernel, SeventyOverlappingBlocksUseTheManyBlockParityAndMatchTheReference) {
  // More than 64 blocks: the compositing walk's parity falls back from one
  // bit per block to recounting each block's crossings (composite.h
  // parity_cross). Blocks overlap, so rays are inside several at once.
  std::vector<StructuredBlock> blocks;
  for (int by = 0; by < 7; ++by)
    for (int bx = 0; bx < 10; ++bx) {
      const double x0 = -2.0 + 0.38 * bx, y0 = -1.5 + 0.41 * by, z0 = -0.3 + 0.07 * ((bx * 3 + by) % 5);
      blocks.push_back(box_block(3, 3, 3, x0, x0 + 0.6, y0, y0 + 0.65, z0, z0 + 0.7, 0.02));
    }
  ASSERT_GT(blocks.size(), 64u);
  SceneData d = make_data(blocks);
  json j = base_scene(64, 56);
  j["camera"] = {{"position", {1.2, 0.9, 5}}, {"focal_point", {-0.1, 0.0, 0.0}}, {"view_up", {0, 1, 0}},
                 {"parallel_scale", 1.9}};
  j["render"]["termination"] = 1;
  expect_matches_reference(j, d);
}

TEST(RenderKernel, SamplesOnTheSilhouetteFollowTheTopLeftRuleLikeTheReference) {
  // Nodes on integers and every sample centre on a node or an edge, as
  // above, so that no rounding decides: the k-sheets' square footprint
  // [0, 8]^2 holds its top and left edges and not its bottom and right ones
  // (SPEC 5 top-left rule). Brute force: each of the 4 k-sheets is crossed
  // exactly when x in [0, 8) and y in (0, 8]; the i and j faces are edge-on.
  SceneData d = make_data({box_block(9, 9, 4, 0, 8, 0, 8, 0, 3)});
  json j = base_scene(16, 16);
  j["camera"] = {{"position", {4.5, 4.5, 10}}, {"focal_point", {4.5, 4.5, 0}}, {"view_up", {0, 1, 0}},
                 {"parallel_scale", 8}};
  j["render"]["termination"] = 1;
  Scene s = parse_scene(j, "");
  reference::ReferenceStats rs;
  const test::VersusReference v = test::versus_reference(s, d, &rs);
  test::expect_reference_tolerance(v);
  EXPECT_EQ(rs.odd_samples, 0u);
  int covered = 0;
  for (int jj = 0; jj < 16; ++jj)
    for (int ii = 0; ii < 16; ++ii) {
      const size_t p = size_t(jj) * 16 + size_t(ii);
      const int x = ii - 3, y = 12 - jj;  // the pixel centre in world units
      const bool inside = x >= 0 && x < 8 && y > 0 && y <= 8;
      covered += inside;
      EXPECT_EQ(v.kernel.n[p], inside ? 4.0f : 0.0f) << "crossings at pixel " << ii << "," << jj << " (x " << x
                                                      << ", y " << y << ")";
      EXPECT_EQ(v.kernel.n[p], v.reference.n[p]) << "crossings against the reference at " << ii << "," << jj;
      EXPECT_EQ(v.kernel.rgba[4 * p + 3] > 0, inside) << "alpha at pixel " << ii << "," << jj;
    }
  EXPECT_EQ(covered, 64);
}

namespace {

// Integer 2-vectors of the screen lattice below.
struct Step {
  long x, y;
};

// Where sample (2X, 2Y) (doubled screen coordinates, integers) lies against
// the parallelogram base + [0, na] a + [0, nb] b (doubled base): 2 strictly
// inside, 1 on its boundary, 0 outside. Exact integer arithmetic. *on_line:
// strictly inside and on one of its lattice lines (an interior edge).
int parallelogram_side(long X2, long Y2, Step base2, Step a, long na, Step b, long nb, bool* on_line) {
  const long D = a.x * b.y - a.y * b.x;  // non-zero
  const long rx = X2 - base2.x, ry = Y2 - base2.y;
  // 2 D alpha and 2 D beta for R = 2 (alpha a + beta b).
  long al = rx * b.y - ry * b.x, be = a.x * ry - a.y * rx;
  long d2 = 2 * D;
  if (d2 < 0) al = -al, be = -be, d2 = -d2;
  if (al < 0 || be < 0 || al > d2 * na || be > d2 * nb) return 0;
  if (al == 0 || be == 0 || al == d2 * na || be == d2 * nb) return 1;
  *on_line = *on_line || al % d2 == 0 || be % d2 == 0;
  return 2;
}

// A block of n^3 nodes whose node (i, j, k) sits, in exact arithmetic, at
// screen position o + i ui + j uj + k uk (pixels, y up; o on a sample
// centre, the steps integers), seen orthographically down -z with ps world
// units per pixel and the view centred at (cx, cy).
struct Lattice {
  int width, height, n;
  Step o2;  // doubled o
  Step ui, uj, uk;
  double ps, cx, cy;
  double jitter;  // pixels
};

struct LatticeCounts {
  int checked = 0, on_edges = 0, bad = 0;
};

LatticeCounts check_lattice(const Lattice& c) {
  const int W = c.width, H = c.height, n = c.n;
  StructuredBlock b;
  b.ni = b.nj = b.nk = n;
  for (int k = 0; k < n; ++k)
    for (int jn = 0; jn < n; ++jn)
      for (int i = 0; i < n; ++i) {
        const double X = (c.o2.x + 2 * (i * c.ui.x + jn * c.uj.x + k * c.uk.x)) / 2.0;
        const double Y = (c.o2.y + 2 * (i * c.ui.y + jn * c.uj.y + k * c.uk.y)) / 2.0;
        // A few millionths of a pixel off the lattice, different per node.
        const double ex = c.jitter * ((i * 7 + jn * 3 + k * 5) % 7 - 3);
        const double ey = c.jitter * ((i * 2 + jn * 5 + k) % 5 - 2);
        b.x.push_back(c.cx + (X + ex - W / 2.0) * c.ps);
        b.y.push_back(c.cy + (Y + ey - H / 2.0) * c.ps);
        b.z.push_back(-0.4 * k + 0.05 * ((i + jn) % 3));
      }
  SceneData d = make_data({b});
  json j = base_scene(W, H);
  j["camera"] = {{"position", {c.cx, c.cy, 20}}, {"focal_point", {c.cx, c.cy, 0}}, {"view_up", {0, 1, 0}},
                 {"parallel_scale", H * c.ps / 2}};
  j["render"]["termination"] = 1;
  Image k = render_kernel(parse_scene(j, ""), d);
  LatticeCounts r;
  if (k.n.size() != size_t(W) * H) {
    ADD_FAILURE() << "image size";
    return r;
  }
  // Sheets of faces with one index constant: a base and two spanning steps.
  struct Sheet {
    Step base2, a, b;
  };
  std::vector<Sheet> sheets;
  for (int m = 0; m < n; ++m) {
    sheets.push_back({{c.o2.x + 2 * m * c.ui.x, c.o2.y + 2 * m * c.ui.y}, c.uj, c.uk});
    sheets.push_back({{c.o2.x + 2 * m * c.uj.x, c.o2.y + 2 * m * c.uj.y}, c.ui, c.uk});
    sheets.push_back({{c.o2.x + 2 * m * c.uk.x, c.o2.y + 2 * m * c.uk.y}, c.ui, c.uj});
  }
  for (int sy = 0; sy < H; ++sy)
    for (int sx = 0; sx < W; ++sx) {
      const long X2 = 2 * sx + 1, Y2 = 2 * (H - sy) - 1;
      int want = 0;
      bool boundary = false, on_line = false;
      for (const Sheet& sh : sheets) {
        const int side = parallelogram_side(X2, Y2, sh.base2, sh.a, n - 1, sh.b, n - 1, &on_line);
        want += side == 2;
        boundary = boundary || side == 1;
      }
      if (boundary) continue;  // rounding may put it on either side of an outline
      ++r.checked;
      r.on_edges += on_line;
      const float got = k.n[size_t(sy) * W + size_t(sx)];
      if (got != float(want) && r.bad++ < 10)
        ADD_FAILURE() << "sample " << sx << "," << sy << (on_line ? " (on an interior edge)" : "") << ": " << got
                      << " crossings, want " << want;
    }
  return r;
}

}  // namespace

TEST(RenderKernel, SharedEdgesThroughSampleCentresWithRoundedNodesAreCrossedExactlyOnce) {
  // SPEC 5 watertightness where rounding decides. The nodes of a sheared
  // block sit, in exact arithmetic, on a lattice of sample centres, so long
  // edges of every direction run through sample centres; each node is then
  // moved off the lattice by a few millionths of a pixel, so those samples
  // lie within rounding of the edge. Only an edge evaluated the same way
  // (lower global index first) in both triangles that share it gives each
  // such sample to exactly one of them. Brute force: every sheet of faces
  // (i, j or k constant) projects one-to-one onto a parallelogram, so a
  // sample strictly inside m of those parallelograms (and on the outline of
  // none) has exactly m crossings.
  const Lattice cases[] = {
      {128, 128, 5, {57, 9}, {20, 10}, {-6, 15}, {4, 6}, 0.0371, 0.123, -0.0456, 2e-6},
      {128, 128, 5, {57, 9}, {20, 10}, {-6, 15}, {4, 6}, 0.0419, 0.123, -0.0456, 2e-6},
      {128, 128, 5, {57, 9}, {20, 10}, {-6, 15}, {4, 6}, 0.0137, 0.123, -0.0456, 2e-6},
      {128, 128, 4, {57, 9}, {28, 14}, {-9, 21}, {6, 9}, 0.0419, 0.123, -0.0456, 2e-6},
  };
  for (const Lattice& c : cases) {
    SCOPED_TRACE("n " + std::to_string(c.n) + ", " + std::to_string(c.ps) + " units per pixel");
    const LatticeCounts r = check_lattice(c);
    EXPECT_EQ(r.bad, 0) << "samples with a wrong crossing count";
    EXPECT_GT(r.on_edges, 200) << "the lattice must put many checked samples on interior edges";
    EXPECT_GT(r.checked, 10000);
  }
}

TEST(RenderKernel, TiedCrossingsOfAbuttingBlocksComeInSpec6OrderLikeTheReference) {
  // Blocks 0 and 1 share the plane x = 0 node for node, so a ray crosses
  // block 0's imax face and block 1's imin face at the same t, bit for bit.
  // Their scalars differ there (block 1's are shifted), so the order of the
  // tied crossings decides which scalar ends the segment before them: SPEC 6
  // puts walls first, then the lower face index (block 0's).
  std::vector<StructuredBlock> blocks = {box_block(5, 6, 5, -1, 0, -1, 1, -0.8, 0.8, 0.05),
                                         box_block(4, 6, 5, 0, 0.8, -1, 1, -0.8, 0.8, 0.05)};
  std::vector<std::vector<double>> scalar(2);
  for (int b = 0; b < 2; ++b)
    for (size_t n = 0; n < blocks[b].x.size(); ++n)
      scalar[b].push_back(0.3 + 0.2 * std::sin(2 * blocks[b].y[n]) + 0.1 * blocks[b].z[n] + (b == 1 ? 0.45 : 0.0));
  SceneData d = test::structured_data(blocks, scalar);
  for (int walls = 0; walls < 3; ++walls) {
    SCOPED_TRACE(walls == 0 ? "no walls" : walls == 1 ? "wall on block 0 imax" : "wall on block 1 imin");
    json j = base_scene(48, 40);
    j["camera"] = {{"position", {-5, 1.2, 2.0}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}},
                   {"parallel_scale", 1.2}};
    j["transfer_function"]["range"] = {0.0, 1.0};
    j["render"]["termination"] = 1;
    if (walls == 1) j["walls"] = json::array({{{"block", 0}, {"surface", "imax"}, {"color", {0.9, 0.5, 0.2}}}});
    if (walls == 2) j["walls"] = json::array({{{"block", 1}, {"surface", "imin"}, {"color", {0.2, 0.6, 0.9}}}});
    expect_matches_reference(j, d);
  }
}

TEST(RenderKernel, RayStopsWhenOneMinusTReachesTheTerminationExactly) {
  // SPEC 6: stop when 1 - T >= termination. Seen down its k axis, each ray
  // through this block has several inside segments. With a tiny termination
  // it stops after the first, and (one sample per pixel, float) the pixel's
  // alpha is exactly that 1 - T. With the termination set to exactly that
  // value the ray must still stop there; one float step above it, it must go
  // on and collect more.
  SceneData d = make_data({box_block(5, 5, 6, -1, 1, -1, 1, -1, 1, 0.04)});
  for (const char* model : {"preintegrated", "averaged", "exact"}) {
    SCOPED_TRACE(model);
    json j = base_scene(16, 16);
    j["camera"] = {{"position", {0.2, 0.1, 5}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}},
                   {"parallel_scale", 1.3}};
    j["render"]["optical_model"] = model;
    j["render"]["termination"] = 1e-6;
    const Image first = render_kernel(parse_scene(j, ""), d);
    for (const size_t p : {size_t(8 * 16 + 8), size_t(5 * 16 + 9), size_t(10 * 16 + 6)}) {
      SCOPED_TRACE("pixel " + std::to_string(p));
      const float a1 = first.rgba[4 * p + 3];
      ASSERT_GT(a1, 1e-6f) << "the first segment must be visible";
      j["render"]["termination"] = double(a1);
      const Image at = render_kernel(parse_scene(j, ""), d);
      EXPECT_EQ(at.rgba[4 * p + 3], a1) << "1 - T equal to the termination stops the ray";
      j["render"]["termination"] = double(std::nextafter(a1, 2.0f));
      const Image above = render_kernel(parse_scene(j, ""), d);
      EXPECT_GT(above.rgba[4 * p + 3], a1) << "just below the termination the ray goes on";
    }
  }
}
