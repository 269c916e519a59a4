// The exact optical model and double precision against the host reference,
// quadrature convergence, and float versus double on the shipped datasets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "gridlight/renderer.h"
#include "reference/reference_renderer.h"
#include "kernel_test_util.h"
#include "test_util.h"

using namespace gridlight;

namespace {

using test::device;

double max_abs(const Image& a, const Image& b) { return test::image_max_abs(a, b); }
double rmse(const Image& a, const Image& b) { return test::image_rmse(a, b); }
using test::mean_alpha;

Scene anchor(const std::string& name, int size, std::vector<std::string> sets) {
  sets.push_back("image.width=" + std::to_string(size));
  sets.push_back("image.height=" + std::to_string(size));
  return load_scene(test::shared_path("scenes/" + name), sets);
}

}  // namespace

// The exact and the preintegrated model (tests/kernels/preintegrated_test.cpp
// has the rest of the latter's tests).
TEST(ExactModel, MatchesReferenceOnAnchorsAt64) {
  if (!test::shared_available()) GTEST_SKIP() << "../shared not present";
  for (const char* model : {"exact", "preintegrated"})
  for (const char* name : {"bluntfin_anchor.json", "post_anchor.json"})
    for (const char* precision : {"float", "double"}) {
      SCOPED_TRACE(std::string(model) + " " + name + " " + precision);
      Scene s = anchor(name, 64, {std::string("render.optical_model=") + model, std::string("render.precision=") + precision});
      SceneData d = load_scene_data(s);
      const test::VersusReference v = test::versus_reference(s, d);
      const Image &k = v.kernel, &r = v.reference;
      EXPECT_GT(mean_alpha(r), 0.05);
      test::expect_reference_tolerance(v);
      // The models differ enough for the comparison to mean something.
      Scene sa = s;
      sa.render.optical_model = "averaged";
      Image a = render_scene(device(), sa, d).image;
      std::printf("%s %s %s: model vs reference rmse %.3g max %.3g; averaged vs the model's reference rmse %.3g max %.3g\n",
                  model, name, precision, rmse(k, r), max_abs(k, r), rmse(a, r), max_abs(a, r));
      EXPECT_GT(max_abs(a, r), 4 * max_abs(k, r));
    }
}

TEST(ExactModel, SteepTransferFunctionMatchesReference) {
  if (!test::shared_available()) GTEST_SKIP() << "../shared not present";
  // Opacity up to 1.0 and a step: pieces split at the points and the cap.
  Scene s = anchor("bluntfin_anchor.json", 48,
                   {"render.optical_model=exact", "render.precision=double", "render.termination=1",
                    "transfer_function.opacity=[[0,0],[0.4,0.05],[0.4,0.6],[0.8,1.0],[1,1.0]]"});
  SceneData d = load_scene_data(s);
  const test::VersusReference v = test::versus_reference(s, d);
  EXPECT_GT(mean_alpha(v.reference), 0.05);
  test::expect_reference_tolerance(v);
}

TEST(ExactModel, DoublingTheQuadratureChangesNoChannelBeyond1e4) {
  if (!test::shared_available()) GTEST_SKIP() << "../shared not present";
  for (const char* name : {"bluntfin_anchor.json", "post_anchor.json"}) {
    SCOPED_TRACE(name);
    Scene s = anchor(name, 96, {"render.optical_model=exact", "render.precision=double"});
    SceneData d = load_scene_data(s);
    RenderOptions o4, o8;
    o4.exact_quadrature = 4;
    o8.exact_quadrature = 8;
    Image q4 = render_scene(device(), s, d, o4).image;
    Image q8 = render_scene(device(), s, d, o8).image;
    EXPECT_LE(max_abs(q4, q8), 1e-4);
    EXPECT_GT(mean_alpha(q8), 0.05);
  }
}

TEST(Precision, FloatAndDoubleDifferByAtMost1e3OnTheAnchors) {
  if (!test::shared_available()) GTEST_SKIP() << "../shared not present";
  for (const char* name : {"bluntfin_anchor.json", "post_anchor.json"})
    for (const char* model : {"preintegrated", "averaged", "exact"}) {
      SCOPED_TRACE(std::string(name) + " " + model);
      Scene sf = anchor(name, 128, {std::string("render.optical_model=") + model});
      Scene sd = anchor(name, 128, {std::string("render.optical_model=") + model, "render.precision=double"});
      SceneData d = load_scene_data(sf);
      Image f = render_scene(device(), sf, d).image;
      Image g = render_scene(device(), sd, d).image;
      EXPECT_LE(max_abs(f, g), 1e-3) << "SPEC 7: float and double differ by at most 1e-3 per channel";
      EXPECT_GT(mean_alpha(g), 0.05);
    }
}
