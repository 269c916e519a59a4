// The Renderer's life cycle (include/gridlight/renderer.h): a view change on
// a live renderer, a transfer-function change, cancelling, two renderers on
// two threads, and the typed two-phase statistics. Every image is compared
// bit for bit with a fresh renderer's.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "gridlight/renderer.h"
#include "host/shared_types.h"
#include "kernel_test_util.h"
#include "test_util.h"

using namespace gridlight;

namespace {

using test::device;
using test::other_tf;
using test::same_bits;

Scene demo(int w, int h, std::vector<std::string> sets = {}) {
  sets.push_back("image.width=" + std::to_string(w));
  sets.push_back("image.height=" + std::to_string(h));
  return builtin_demo_scene(sets);
}


}  // namespace

TEST(Renderer, ViewChangeOnALiveRendererMatchesAFreshRendererForThatView) {
  const Scene s = demo(80, 60);
  const SceneData d = load_scene_data(s);
  Renderer live(device(), s, d);
  const Image first = live.render().image;
  CameraSpec cam = s.camera;
  for (int step = 0; step < 3; ++step) {
    SCOPED_TRACE("step " + std::to_string(step));
    cam = orbit_camera(cam, live.live_box(), 25.0);
    ImageSpec image = s.image;
    image.width = 80 + 16 * step;  // the image size may change with the view
    live.set_view(cam, image);
    const RenderResult moved = live.render();
    Scene fresh_scene = s;
    fresh_scene.camera = cam;
    fresh_scene.image = image;
    EXPECT_TRUE(same_bits(moved.image, render_scene(device(), fresh_scene, d).image));
    EXPECT_FALSE(same_bits(moved.image, first)) << "the view must change the image";
  }
  // Back to the first view: the first image again.
  live.set_view(s.camera, s.image);
  EXPECT_TRUE(same_bits(live.render().image, first));
}

TEST(Renderer, ProjectionAndSamplesChangeOnALiveRendererMatchAFreshRenderer) {
  const Scene s = demo(64, 48);
  const SceneData d = load_scene_data(s);
  Renderer live(device(), s, d);
  live.render();
  Scene other = s;
  other.camera.perspective = true;
  other.camera.view_angle = 40;
  other.image.samples_per_pixel = 4;
  live.set_view(other.camera, other.image);
  EXPECT_TRUE(same_bits(live.render().image, render_scene(device(), other, d).image));
}

TEST(Renderer, TransferFunctionChangeThenRenderMatchesAFreshRenderer) {
  const Scene s = demo(64, 48);
  const SceneData d = load_scene_data(s);
  Renderer live(device(), s, d);
  live.render();
  live.set_transfer_function(other_tf());
  live.set_compositing("exact", 1.0);
  Scene other = s;
  other.transfer_function = other_tf();
  other.render.optical_model = "exact";
  other.render.termination = 1.0;
  EXPECT_TRUE(same_bits(live.render().image, render_scene(device(), other, d).image));
}

TEST(Renderer, ViewChangeDropsKeptListsAndRecompositeRendersTheNewView) {
  const Scene s = demo(64, 48);
  const SceneData d = load_scene_data(s);
  Renderer live(device(), s, d);
  ASSERT_TRUE(live.render_keep_lists().stats.lists_kept);
  const CameraSpec cam = orbit_camera(s.camera, live.live_box(), 30.0);
  live.set_view(cam, s.image);
  const RenderResult r = live.recomposite();
  EXPECT_FALSE(r.stats.recomposited) << "lists of the old view must not be re-composited";
  EXPECT_TRUE(r.stats.lists_kept) << "recomposite without lists samples the new view, keeping lists";
  Scene fresh = s;
  fresh.camera = cam;
  EXPECT_TRUE(same_bits(r.image, render_scene(device(), fresh, d).image));
  EXPECT_TRUE(live.recomposite().stats.recomposited);
}

TEST(Renderer, ProgressCallbackCancelsAndTheRendererStaysUsable) {
  const Scene s = demo(400, 300);  // more than 256 tiles: progress comes in batches
  const SceneData d = load_scene_data(s);
  Renderer live(device(), s, d);
  std::vector<double> seen;
  // Cancelled at the first tile batch's report (after set-up's 0.05 and 0.1):
  // later batches are sized by time, so their count depends on the machine.
  EXPECT_THROW(live.render([&](double f) {
    seen.push_back(f);
    return f <= 0.1;
  }),
               Cancelled);
  ASSERT_FALSE(seen.empty());
  EXPECT_LT(seen.back(), 1.0) << "cancelled before the end";
  std::vector<double> all;
  const RenderResult r = live.render([&](double f) {
    all.push_back(f);
    return true;
  });
  ASSERT_GE(all.size(), 3u);
  EXPECT_EQ(all.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(all.begin(), all.end())) << "progress never goes back";
  EXPECT_TRUE(same_bits(r.image, render_scene(device(), s, d).image)) << "a cancelled frame leaves no trace";
}

TEST(Renderer, TwoRenderersOnTwoThreadsGiveTheirSequentialImages) {
  // One device, two renderers, two threads at once: each renderer has its own
  // command queue, and both build kernels through the shared, locked cache.
  // A fresh device, so that the kernel builds really happen concurrently.
  Device shared;
  const Scene a = demo(96, 72);
  Scene b = demo(72, 96, {"render.optical_model=exact", "image.samples_per_pixel=4"});
  b.camera = orbit_camera(b.camera, {-6, -5, -1, 10, 5, 1}, 40.0);
  const SceneData da = load_scene_data(a), db = load_scene_data(b);
  Image ia, ib;
  std::string error;
  std::atomic<int> ready{0};
  auto run = [&](const Scene& s, const SceneData& d, Image* out) {
    try {
      ++ready;
      while (ready < 2) std::this_thread::yield();
      Renderer r(shared, s, d);
      for (int k = 0; k < 3; ++k) *out = r.render().image;
    } catch (const std::exception& e) {
      error = e.what();
    }
  };
  std::thread ta(run, std::cref(a), std::cref(da), &ia), tb(run, std::cref(b), std::cref(db), &ib);
  ta.join();
  tb.join();
  ASSERT_EQ(error, "");
  EXPECT_TRUE(same_bits(ia, render_scene(device(), a, da).image)) << "thread A";
  EXPECT_TRUE(same_bits(ib, render_scene(device(), b, db).image)) << "thread B";
  EXPECT_FALSE(same_bits(ia, ib));
}

TEST(Renderer, StatisticsSayWhetherListsWereKept) {
  const Scene s = demo(64, 48);
  const SceneData d = load_scene_data(s);
  Renderer live(device(), s, d);
  const RenderResult plain = live.render();
  EXPECT_FALSE(plain.stats.two_phase);
  EXPECT_FALSE(plain.stats.lists_kept);
  EXPECT_EQ(plain.stats.two_phase_note(), "");
  const RenderResult kept = live.render_keep_lists();
  EXPECT_TRUE(kept.stats.two_phase);
  EXPECT_TRUE(kept.stats.lists_kept);
  EXPECT_EQ(kept.stats.list_bytes, kept.stats.intersections * sizeof(float) * 4);
  EXPECT_LE(kept.stats.list_bytes, kept.stats.budget_bytes);
  EXPECT_NE(kept.stats.to_json().find("\"lists_kept\": true"), std::string::npos) << kept.stats.to_json();
  EXPECT_TRUE(live.recomposite().stats.recomposited);
}

TEST(Renderer, MoreWallsThanAHitCanIndexAreRefusedNotWrapped) {
  // A hit keeps the wall index in 12 bits (kernels/shared/hit.h): wall 4096
  // would silently take wall 0's colour.
  Scene s = demo(16, 16);
  WallSpec w;
  w.block = 0;
  w.surface = "kmin";
  s.walls.assign(GL_MAX_WALLS + 1, w);
  const SceneData d = load_scene_data(s);
  try {
    Renderer r(device(), s, d);
    ADD_FAILURE() << "4097 walls must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("walls: 4097 walls, more than the 4096"), std::string::npos) << e.what();
  }
  s.walls.resize(GL_MAX_WALLS);
  EXPECT_NO_THROW(Renderer(device(), s, d));
}

TEST(Renderer, AFailedViewChangeLeavesNoHalfMadeViewAndTheNextOneWorks) {
  const Scene s = demo(64, 48);
  const SceneData d = load_scene_data(s);
  DeviceOptions small;
  small.memory_cap_mib = 2;  // a 40000-pixel row band does not fit
  Device dev(small);
  Renderer live(dev, s, d);
  const Image first = live.render().image;
  // A camera the scene cannot have: refused before anything changes.
  CameraSpec bad = s.camera;
  bad.view_up = {bad.position[0] - bad.focal_point[0], bad.position[1] - bad.focal_point[1],
                 bad.position[2] - bad.focal_point[2]};
  EXPECT_THROW(live.set_view(bad, s.image), InputError);
  EXPECT_TRUE(same_bits(live.render().image, first)) << "the old view is intact";
  // An image too large for the device even in bands of one tile row
  // (16 x 40000 pixels need 15 MiB) fails half-way: no frame until a good view.
  ImageSpec big = s.image;
  big.width = 40000;
  big.height = 64;
  EXPECT_THROW(live.set_view(s.camera, big), DeviceError);
  EXPECT_THROW(live.render(), InputError);
  EXPECT_THROW(live.recomposite(), InputError);
  live.set_view(s.camera, s.image);
  EXPECT_TRUE(same_bits(live.render().image, first));
}

namespace {

// Issue 11: an OpenCL call that fails mid-frame. The device's test hook
// fails the Nth enqueue (transfer or launch); for every N a renderer's
// set-up and frames meet, including two-phase and re-compositing, the
// failure surfaces as a DeviceError naming the call and the hook, nothing
// hangs, and the same device then renders the frame bit for bit as before
// (what the failed renderer held is released with it).
TEST(Renderer, AnEnqueueThatFailsAtAnyPointIsACleanDeviceErrorAndTheDeviceStaysUsable) {
  Device dev;
  ClRuntime& rt = dev.runtime();
  const Scene scene = demo(48, 36);
  const SceneData data = load_scene_data(scene);
  auto frames = [&](RenderResult* last) {
    Renderer r(dev, scene, data);
    r.render();
    r.render_keep_lists();
    r.set_transfer_function(other_tf());
    *last = r.recomposite();
  };
  RenderResult baseline;
  rt.set_fail_enqueue_at(0);
  frames(&baseline);
  const uint64_t total = rt.enqueues();
  ASSERT_GT(total, 20u);
  int failures = 0;
  for (uint64_t n = 1; n <= total; n += n < 60 ? 1 : 5) {
    rt.set_fail_enqueue_at(n);
    RenderResult r;
    try {
      frames(&r);
      ADD_FAILURE() << "enqueue " << n << " of " << total << " was to fail";
    } catch (const DeviceError& e) {
      ++failures;
      EXPECT_NE(std::string(e.what()).find("[failure injected at enqueue " + std::to_string(n)), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("clEnqueue"), std::string::npos) << e.what();
    }
    rt.set_fail_enqueue_at(0);
    RenderResult again;
    frames(&again);
    ASSERT_TRUE(same_bits(again.image, baseline.image)) << "after a failure at enqueue " << n;
  }
  EXPECT_GT(failures, 40);
}

}  // namespace

namespace {

// Issue 11: too little device memory for the whole image. Under a memory
// cap the renderer renders the image in bands of tile rows and says so in
// the statistics; every band's tiles are rendered exactly as in one pass,
// so the image is the uncapped one bit for bit (RGBA, Z and N), also in
// perspective, with 4 samples per pixel, and through render_keep_lists
// and recomposite (which render anew: banded lists are not kept).
TEST(Renderer, UnderADeviceMemoryCapTheImageIsRenderedInBandsBitForBit) {
  DeviceOptions capped_options;
  capped_options.memory_cap_mib = 4;
  Device capped(capped_options);
  for (const std::vector<std::string>& sets :
       {std::vector<std::string>{}, std::vector<std::string>{"camera.projection=perspective"},
        std::vector<std::string>{"image.samples_per_pixel=4", "render.tile=8"}}) {
    const Scene scene = demo(384, 288, sets);  // 2.5 MiB of image: over a quarter of the 4 MiB cap
    const SceneData data = load_scene_data(scene);
    const RenderResult whole = Renderer(device(), scene, data).render();
    ASSERT_EQ(whole.stats.bands, 1u);
    Renderer banded(capped, scene, data);
    const RenderResult r = banded.render();
    EXPECT_GT(r.stats.bands, 1u);
    EXPECT_EQ(r.stats.band_rows % uint32_t(scene.render.tile), 0u);
    EXPECT_TRUE(same_bits(r.image, whole.image)) << "bands " << r.stats.bands << ", rows " << r.stats.band_rows;
    EXPECT_NE(r.stats.to_text().find("bands of"), std::string::npos);
    const RenderResult kept = banded.render_keep_lists();
    EXPECT_FALSE(kept.stats.lists_kept);
    EXPECT_TRUE(same_bits(kept.image, whole.image));
    banded.set_transfer_function(other_tf());
    Renderer fresh(device(), scene, data);
    fresh.set_transfer_function(other_tf());
    EXPECT_TRUE(same_bits(banded.recomposite().image, fresh.render().image));
  }
}

}  // namespace

// The view sort culls a small face that covers none of its box's samples
// (kernels/view_sort.cl, face_may_cover). The cull must never drop a face
// the renderer would cross: images with and without it are bit-identical,
// on a grid small on screen (many faces of a sample or less), orthographic
// and perspective, 1 and 4 samples per pixel, float and double.
TEST(Renderer, TheViewSortsExactCullChangesNoBit) {
  DeviceOptions no_cull;
  no_cull.build_options = "-DGL_EXACT_CULL_SAMPLES=0";
  Device uncut(no_cull);
  for (const std::vector<std::string>& sets :
       {std::vector<std::string>{}, std::vector<std::string>{"camera.projection=perspective"},
        std::vector<std::string>{"image.samples_per_pixel=4", "render.precision=double"}}) {
    const Scene scene = demo(40, 30, sets);
    const SceneData data = load_scene_data(scene);
    const RenderResult culled = Renderer(device(), scene, data).render();
    const RenderResult whole = Renderer(uncut, scene, data).render();
    EXPECT_GT(culled.stats.faces_culled, whole.stats.faces_culled) << "the cull must have culled faces";
    EXPECT_LT(culled.stats.face_references, whole.stats.face_references);
    EXPECT_TRUE(same_bits(culled.image, whole.image));
  }
}
