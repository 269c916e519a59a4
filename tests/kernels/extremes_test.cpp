// Numerical extremes (issue: speed against accuracy, item 5): each renders
// without NaN, crash or lost crossings, and matches the host reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "gridlight/renderer.h"
#include "reference/reference_renderer.h"
#include "kernel_test_util.h"
#include "test_util.h"

using namespace gridlight;
using nlohmann::json;

namespace {

using test::device;

using Field = double (*)(double, double, double);
double smooth(double x, double y, double z) { return 0.5 + 0.3 * std::sin(2 * x) * std::cos(1.5 * y) + 0.1 * z; }

SceneData block_data(int ni, int nj, int nk, double* (*pos)(int, int, int, int, int, int, int, double*),
                     Field f = smooth) {
  SceneData d;
  StructuredBlock b;
  b.ni = ni;
  b.nj = nj;
  b.nk = nk;
  std::vector<double> s;
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        double p[3];
        pos(i, j, k, ni, nj, nk, 0, p);
        b.x.push_back(p[0]);
        b.y.push_back(p[1]);
        b.z.push_back(p[2]);
        s.push_back(f(p[0], p[1], p[2]));
      }
  d.blocks.push_back({std::move(b), s, "(test grid)"});
  d.path = "(test grid)";
  return d;
}

double* unit_box(int i, int j, int k, int ni, int nj, int nk, int, double* p) {
  p[0] = -1 + 2.0 * i / (ni - 1);
  p[1] = -1 + 2.0 * j / (nj - 1);
  p[2] = -1 + 2.0 * k / (nk - 1);
  return p;
}

json scene_json(int w, int h) {
  return json{{"data", {{"grid", "unused"}}},
              {"image", {{"width", w}, {"height", h}}},
              {"camera", {{"position", {1.5, 2.0, 4.0}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}},
                          {"parallel_scale", 1.8}}},
              {"transfer_function",
               {{"color", json::array({json::array({0, 0.1, 0.3, 1}), json::array({1, 1, 0.8, 0.1})})},
                {"opacity", json::array({json::array({0, 0.1}), json::array({1, 0.6})})}}}};
}

bool all_finite(const Image& img) {
  for (float v : img.rgba)
    if (!std::isfinite(v)) return false;
  return true;
}

struct Cmp {
  double rmse = 0, max_abs = 0;
  bool n_equal = true;
};

Cmp compare_reference(const Scene& s, const SceneData& d, Image* kernel_image = nullptr,
                      reference::ReferenceStats* rs = nullptr) {
  const test::VersusReference v = test::versus_reference(s, d, rs);
  const Image &k = v.kernel, &r = v.reference;
  Cmp c;
  c.rmse = v.rmse;
  c.max_abs = v.max_abs;
  for (size_t p = 0; p < k.n.size(); ++p) c.n_equal = c.n_equal && k.n[p] == r.n[p];
  EXPECT_TRUE(all_finite(k));
  if (kernel_image) *kernel_image = k;
  return c;
}

void expect_reference(const json& j, const SceneData& d) {
  for (const char* model : {"preintegrated", "averaged", "exact"}) {
    SCOPED_TRACE(model);
    json jj = j;
    jj["render"]["optical_model"] = model;
    reference::ReferenceStats rs;
    Cmp c = compare_reference(parse_scene(jj, ""), d, nullptr, &rs);
    EXPECT_LE(c.rmse, 1e-5);
    EXPECT_LE(c.max_abs, 1e-3);
    EXPECT_TRUE(c.n_equal) << "crossing counts differ from the reference";
    EXPECT_EQ(rs.odd_samples, 0u);
  }
}

}  // namespace

TEST(Extremes, OpacityOneAtATransferFunctionPointMatchesReference) {
  SceneData d = block_data(6, 6, 6, unit_box);
  json j = scene_json(32, 32);
  j["transfer_function"]["opacity"] = json::array({json::array({0, 0.2}), json::array({0.5, 1.0}), json::array({1, 1.0})});
  j["render"]["termination"] = 1;
  expect_reference(j, d);
}

TEST(Extremes, ZeroWidthRangeAndEqualScalarsWarnAndMatchReference) {
  SceneData d = block_data(5, 5, 5, unit_box);
  json j = scene_json(24, 24);
  j["transfer_function"]["range"] = {0.5, 0.5};
  expect_reference(j, d);
  SceneData flat = block_data(5, 5, 5, unit_box, [](double, double, double) { return 2.0; });
  json jf = scene_json(24, 24);
  RenderResult r = render_scene(device(), parse_scene(jf, ""), flat);
  ASSERT_FALSE(r.stats.warnings.empty());
  EXPECT_NE(r.stats.warnings[0].find("u = 0 everywhere"), std::string::npos);
  expect_reference(jf, flat);
}

TEST(Extremes, NonFiniteScalarsAreTransparent) {
  SceneData d = block_data(7, 7, 7, unit_box);
  for (size_t n = 0; n < d.blocks[0].scalar.size(); n += 11)
    d.blocks[0].scalar[n] = (n % 2) ? std::nan("") : std::numeric_limits<double>::infinity();
  json j = scene_json(32, 32);
  RenderResult r = render_scene(device(), parse_scene(j, ""), d);
  EXPECT_TRUE(all_finite(r.image));
  bool warned = false;
  for (auto& w : r.stats.warnings) warned = warned || w.find("non-finite") != std::string::npos;
  EXPECT_TRUE(warned);
  expect_reference(j, d);
}

TEST(Extremes, ZeroLengthAndZeroAreaFacesMatchReference) {
  // Every second k-plane duplicated (zero-thickness cells) and a collapsed
  // row of nodes (zero-area faces).
  SceneData d = block_data(6, 6, 8, [](int i, int j, int k, int ni, int nj, int, int, double* p) {
    p[0] = -1 + 2.0 * i / (ni - 1);
    p[1] = j == 1 ? -1 + 2.0 * 2 / (nj - 1) : -1 + 2.0 * j / (nj - 1);
    p[2] = -1 + 0.5 * (k / 2);
    return p;
  });
  expect_reference(scene_json(40, 40), d);
}

TEST(Extremes, CollapsedHexahedraOnASingularLineMatchReference) {
  // A polar O-grid whose j = 0 nodes all sit on the axis: its faces there
  // degenerate to triangles and lines.
  SceneData d = block_data(17, 6, 5, [](int i, int j, int k, int ni, int nj, int nk, int, double* p) {
    const double th = 2 * M_PI * i / (ni - 1), r = 1.0 * j / (nj - 1);
    p[0] = r * std::cos(th);
    p[1] = r * std::sin(th);
    p[2] = -1 + 2.0 * k / (nk - 1);
    return p;
  });
  json j = scene_json(40, 40);
  j["camera"]["position"] = {0.3, 0.2, 5};  // looking down the singular line
  expect_reference(j, d);
}

TEST(Extremes, GridTranslatedBy1e5RendersLikeTheOriginal) {
  auto warped = [](int i, int j, int k, int ni, int nj, int nk, int, double* p) {
    unit_box(i, j, k, ni, nj, nk, 0, p);
    p[0] += 0.05 * std::sin(3 * p[1]);
    return p;
  };
  SceneData a = block_data(9, 8, 7, warped);
  SceneData b = a;
  StructuredBlock& moved = std::get<StructuredBlock>(b.blocks[0].geometry);
  for (double& x : moved.x) x += 1e5;
  for (double& y : moved.y) y += 1e5;
  for (double& z : moved.z) z += 1e5;
  for (const char* precision : {"double", "float"}) {
    SCOPED_TRACE(precision);
    json ja = scene_json(48, 48), jb = ja;
    ja["render"]["precision"] = precision;
    jb["render"]["precision"] = precision;
    jb["camera"]["position"] = {1.5 + 1e5, 2.0 + 1e5, 4.0 + 1e5};
    jb["camera"]["focal_point"] = {1e5, 1e5, 1e5};
    Image ia = render_scene(device(), parse_scene(ja, ""), a).image;
    Image ib = render_scene(device(), parse_scene(jb, ""), b).image;
    double m = 0;
    for (size_t i = 0; i < ia.rgba.size(); ++i) m = std::max(m, std::fabs(double(ia.rgba[i]) - ib.rgba[i]));
    EXPECT_LE(m, 1e-5) << "no cracks, no missing or doubled faces";
    for (size_t p = 0; p < ia.n.size(); ++p) ASSERT_EQ(ia.n[p], ib.n[p]) << "crossings at pixel " << p;
  }
}

TEST(Extremes, CellsAMillionthOfTheBoxThick) {
  SceneData d = block_data(6, 6, 5, [](int i, int j, int k, int ni, int nj, int, int, double* p) {
    p[0] = -1 + 2.0 * i / (ni - 1);
    p[1] = -1 + 2.0 * j / (nj - 1);
    const double zs[5] = {-1, -2e-6, 0, 2e-6, 1};
    p[2] = zs[k];
    return p;
  });
  expect_reference(scene_json(40, 40), d);
}

TEST(Extremes, DepthComplexityAbove1000LosesNothing) {
  // 4 x 4 x 2000 nodes seen down the long axis: each ray crosses 2000 k-faces.
  SceneData d = block_data(4, 4, 2000, [](int i, int j, int k, int, int, int, int, double* p) {
    p[0] = i;
    p[1] = j;
    p[2] = k * 0.01;
    return p;
  });
  // Filling the image, the view sort's box density foresees lists of 2000
  // and they start that long; small in the image (a sixteenth of its tile),
  // the estimate falls short and the tile renders again with longer lists.
  for (const double scale : {1.6, 6.0}) {
    SCOPED_TRACE("parallel_scale " + std::to_string(scale));
    json j = scene_json(12, 12);
    j["camera"] = {{"position", {1.5, 1.5, 50}}, {"focal_point", {1.5, 1.5, 0}}, {"view_up", {0, 1, 0}},
                   {"parallel_scale", scale}};
    j["render"]["termination"] = 1;
    j["transfer_function"]["opacity"] = json::array({json::array({0, 0.001}), json::array({1, 0.002})});
    RenderResult r = render_scene(device(), parse_scene(j, ""), d);
    EXPECT_GE(r.stats.list_capacity, 2000u);
    if (scale < 2) {
      EXPECT_EQ(r.stats.tiles_rerendered, 0u) << "the lists were sized from the view sort";
    } else {
      EXPECT_GT(r.stats.tiles_rerendered, 0u) << "lists must have outgrown their first capacity";
    }
    // The centre pixel's ray lies inside the grid's x-y extent: 2000 crossings.
    EXPECT_EQ(r.image.n[size_t(6) * 12 + 6], 2000.0f);
    Image ref = reference::render_reference(parse_scene(j, ""), d);
    double m = 0;
    for (size_t i = 0; i < ref.rgba.size(); ++i) m = std::max(m, std::fabs(double(ref.rgba[i]) - r.image.rgba[i]));
    EXPECT_LE(m, 1e-3);
    for (size_t p = 0; p < ref.n.size(); ++p) ASSERT_EQ(ref.n[p], r.image.n[p]);
  }
}

TEST(Extremes, OneByOneAnd8192By8192Images) {
  SceneData d = block_data(5, 5, 5, unit_box);
  json j = scene_json(1, 1);
  j["camera"]["parallel_scale"] = 0.5;
  Image one = render_scene(device(), parse_scene(j, ""), d).image;
  Image ref = reference::render_reference(parse_scene(j, ""), d);
  ASSERT_EQ(one.rgba.size(), 4u);
  EXPECT_GT(one.rgba[3], 0.0f);
  EXPECT_NEAR(one.rgba[3], ref.rgba[3], 1e-5);

  json big = scene_json(8192, 8192);
  big["render"]["tile"] = 32;
  big["camera"]["parallel_scale"] = 40;  // the grid covers a few hundred pixels
  RenderResult r = render_scene(device(), parse_scene(big, ""), d);
  ASSERT_EQ(r.image.rgba.size(), size_t(8192) * 8192 * 4);
  double sum = 0;
  for (size_t p = 3; p < r.image.rgba.size(); p += 4) sum += r.image.rgba[p];
  EXPECT_GT(sum, 100.0);
  EXPECT_TRUE(all_finite(r.image));
}
