// Two-phase mode: re-compositing kept intersection lists for a new transfer
// function is bit-identical to a full render with that transfer function.
#include <gtest/gtest.h>

#include <cstring>

#include "host/renderer.h"
#include "io/demo_dataset.h"
#include "kernel_test_util.h"
#include "test_util.h"

using namespace gridlight;

namespace {

using test::runtime;

bool same_bits(const Image& a, const Image& b) {
  return a.rgba.size() == b.rgba.size() &&
         std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)) == 0 &&
         std::memcmp(a.z.data(), b.z.data(), a.z.size() * sizeof(float)) == 0 &&
         std::memcmp(a.n.data(), b.n.data(), a.n.size() * sizeof(float)) == 0;
}

Scene demo_scene(int w, int h, int spp, const std::string& precision) {
  nlohmann::json j = demo_scene_json(kBuiltinDemo, "");
  j["data"].erase("solution");
  j["image"]["width"] = w;
  j["image"]["height"] = h;
  j["image"]["samples_per_pixel"] = spp;
  j["render"]["precision"] = precision;
  return parse_scene(j, "");
}

TransferFunctionSpec other_tf() {
  return parse_transfer_function(
      nlohmann::json::parse(R"({"range": [0.2, 1.8], "color": [[0, 1, 0, 0], [1, 0, 0, 1]],
                                "opacity": [[0, 0.02], [0.5, 0.4], [1, 0.05]], "unit_distance": 0.3})"),
      "transfer_function", "");
}

}  // namespace

TEST(TwoPhase, RecompositeIsBitIdenticalToFullRender) {
  for (const char* precision : {"float", "double"})
    for (int spp : {1, 4}) {
      SCOPED_TRACE(std::string(precision) + " spp " + std::to_string(spp));
      Scene s = demo_scene(96, 72, spp, precision);
      SceneData d = load_scene_data(s);
      Renderer two(runtime(), s, d);
      RenderResult first = two.render_keep_lists();
      EXPECT_NE(first.stats.two_phase_note.find("kept"), std::string::npos) << first.stats.two_phase_note;
      // Same transfer function: the kept-list image equals the sampling image.
      RenderResult again = two.recomposite(s.transfer_function, s.render.optical_model, s.render.termination);
      EXPECT_TRUE(same_bits(first.image, again.image));
      // New transfer function, model and termination versus a fresh full render.
      for (const char* model : {"averaged", "exact"}) {
        RenderResult re = two.recomposite(other_tf(), model, 1.0);
        Scene s2 = s;
        s2.transfer_function = other_tf();
        s2.render.optical_model = model;
        s2.render.termination = 1.0;
        RenderResult full = render_scene(runtime(), s2, d);
        EXPECT_TRUE(same_bits(re.image, full.image)) << model;
        EXPECT_FALSE(same_bits(re.image, first.image)) << "the new transfer function must change the image";
      }
    }
}

TEST(TwoPhase, ListsThatDoNotFitFallBackToFullRenders) {
  setenv("GRIDLIGHT_DEVICE_MEMORY_MB", "3", 1);
  Scene s = demo_scene(256, 192, 1, "float");
  SceneData d = load_scene_data(s);
  bool threw = false;
  try {
    ClRuntime small;
    Renderer r(small, s, d);
    RenderResult first = r.render_keep_lists();
    EXPECT_NE(first.stats.two_phase_note.find("budget"), std::string::npos) << first.stats.two_phase_note;
    RenderResult re = r.recomposite(other_tf(), "averaged", 1.0);
    Scene s2 = s;
    s2.transfer_function = other_tf();
    s2.render.termination = 1.0;
    RenderResult full = render_scene(runtime(), s2, d);
    EXPECT_TRUE(same_bits(re.image, full.image));
  } catch (const DeviceError& e) {
    threw = true;
    ADD_FAILURE() << "a 3 MiB cap should still render the demo: " << e.what();
  }
  unsetenv("GRIDLIGHT_DEVICE_MEMORY_MB");
  EXPECT_FALSE(threw);
}
