// Two-phase mode: re-compositing kept intersection lists for a new transfer
// function is bit-identical to a full render with that transfer function.
#include <gtest/gtest.h>

#include <cstring>

#include "gridlight/renderer.h"
#include "kernel_test_util.h"
#include "test_util.h"

using namespace gridlight;

namespace {

using test::device;
using test::same_bits;

Scene demo_scene(int w, int h, int spp, const std::string& precision) {
  return builtin_demo_scene({"image.width=" + std::to_string(w), "image.height=" + std::to_string(h),
                             "image.samples_per_pixel=" + std::to_string(spp), "render.precision=" + precision});
}

TransferFunctionSpec other_tf() {
  return parse_transfer_function(
      nlohmann::json::parse(R"({"range": [0.2, 1.8], "color": [[0, 1, 0, 0], [1, 0, 0, 1]],
                                "opacity": [[0, 0.02], [0.5, 0.4], [1, 0.05]], "unit_distance": 0.3})"),
      "transfer_function", "");
}

}  // namespace

TEST(TwoPhase, RecompositeIsBitIdenticalToAFreshFullRender) {
  for (const char* precision : {"float", "double"})
    for (int spp : {1, 4}) {
      SCOPED_TRACE(std::string(precision) + " spp " + std::to_string(spp));
      Scene s = demo_scene(96, 72, spp, precision);
      SceneData d = load_scene_data(s);
      Renderer two(device(), s, d);
      RenderResult first = two.render_keep_lists();
      EXPECT_TRUE(first.stats.lists_kept) << first.stats.two_phase_note();
      // Same transfer function: the kept-list image equals the sampling image.
      RenderResult again = two.recomposite();
      EXPECT_TRUE(again.stats.recomposited);
      EXPECT_TRUE(same_bits(first.image, again.image));
      // New transfer function, model and termination versus a fresh full render.
      for (const char* model : {"preintegrated", "averaged", "exact"}) {
        two.set_transfer_function(other_tf());
        two.set_compositing(model, 1.0);
        RenderResult re = two.recomposite();
        EXPECT_TRUE(re.stats.recomposited) << "the lists stay kept across transfer-function changes";
        Scene s2 = s;
        s2.transfer_function = other_tf();
        s2.render.optical_model = model;
        s2.render.termination = 1.0;
        RenderResult full = render_scene(device(), s2, d);
        EXPECT_TRUE(same_bits(re.image, full.image)) << model;
        EXPECT_FALSE(same_bits(re.image, first.image)) << "the new transfer function must change the image";
      }
    }
}

TEST(TwoPhase, ListsThatDoNotFitFallBackToFullRenders) {
  Scene s = demo_scene(256, 192, 1, "float");
  SceneData d = load_scene_data(s);
  DeviceOptions small_options;
  // 5 MiB: the 256x192 image fits in one piece (under a quarter of the
  // cap; below that it would be rendered in bands, whose lists are never
  // kept), its 6 MiB of lists do not fit the 2.5 MiB budget.
  small_options.memory_cap_mib = 5;
  try {
    Device small(small_options);
    Renderer r(small, s, d);
    RenderResult first = r.render_keep_lists();
    EXPECT_FALSE(first.stats.lists_kept);
    EXPECT_GT(first.stats.list_bytes, first.stats.budget_bytes);
    EXPECT_NE(first.stats.two_phase_note().find("budget"), std::string::npos) << first.stats.two_phase_note();
    r.set_transfer_function(other_tf());
    r.set_compositing("averaged", 1.0);
    RenderResult re = r.recomposite();
    EXPECT_FALSE(re.stats.recomposited) << "no lists: rendered in full";
    Scene s2 = s;
    s2.transfer_function = other_tf();
    s2.render.termination = 1.0;
    s2.render.optical_model = "averaged";
    RenderResult full = render_scene(device(), s2, d);
    EXPECT_TRUE(same_bits(re.image, full.image));
  } catch (const DeviceError& e) {
    ADD_FAILURE() << "a 5 MiB cap should still render the demo: " << e.what();
  }
}
