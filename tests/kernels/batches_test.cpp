// Rendering in batches (issue 12, docs/DESIGN.md "Batches"): the batch plan
// tiles every block once, within its limits; and a grid rendered in batches
// (blocks, and slabs of a block's cell layers, each batch's sorted
// per-sample lists merged in SPEC 6's order) gives the in-core image bit for
// bit: RGBA, Z and N, every optical model, orthographic and perspective with
// the camera inside, 4 samples per pixel, double, walls and geometry, ties
// between blocks, and a transfer-function change re-composited from the
// merged lists.
#include <gtest/gtest.h>

#include <cstring>
#include <set>

#include "gridlight/renderer.h"
#include "host/batches.h"
#include "host/structured_faces.h"
#include "host/unstructured_faces.h"
#include "io/scene.h"
#include "kernel_test_util.h"
#include "test_util.h"

using namespace gridlight;
using nlohmann::json;

namespace {

using test::box_block;
using test::device;
using test::other_tf;
using test::same_bits;

// Two blocks sharing the plane x = 0 (their tied crossings there sort by
// SPEC 6's order, across batches), the first with a blanked node, and a
// tilted square of geometry through both.
SceneData two_blocks_and_a_square() {
  std::vector<StructuredBlock> blocks = {box_block(5, 7, 9, -1, 0, -1, 1, -0.8, 0.8, 0.05),
                                         box_block(4, 7, 9, 0, 0.8, -1, 1, -0.8, 0.8, 0.05)};
  blocks[0].iblank.assign(blocks[0].x.size(), 1);
  blocks[0].iblank[size_t(2 + 5 * (3 + 7 * 4))] = 0;
  std::vector<std::vector<double>> scalar(2);
  for (int b = 0; b < 2; ++b)
    for (size_t n = 0; n < blocks[b].x.size(); ++n)
      scalar[b].push_back(0.3 + 0.2 * std::sin(2 * blocks[b].y[n]) + 0.1 * blocks[b].z[n] + (b == 1 ? 0.45 : 0.0));
  SceneData d = test::structured_data(blocks, scalar);
  SurfaceMesh m;
  m.x = {-0.9, 0.7, 0.7, -0.9};
  m.y = {-0.6, -0.6, 0.5, 0.5};
  m.z = {-0.3, -0.3, 0.2, 0.2};
  m.triangles = {0, 1, 2, 0, 2, 3};
  m.color = {0.3, 0.8, 0.4};
  m.origin = "(test square)";
  d.geometry.push_back(m);
  return d;
}

json scene_json(int w, int h) {
  return json{{"data", {{"grid", "unused.xyz"}}},
              {"image", {{"width", w}, {"height", h}}},
              {"camera",
               {{"position", {-5, 1.2, 2.0}}, {"focal_point", {0, 0, 0}}, {"view_up", {0, 1, 0}},
                {"parallel_scale", 1.2}}},
              {"walls", json::array({{{"block", 1}, {"surface", "imax"}, {"color", {0.2, 0.6, 0.9}}},
                                     {{"block", 0}, {"surface", "kmin"}, {"i", {0, 3}}, {"color", {0.9, 0.5, 0.2}}}})},
              {"render", {{"termination", 1}}},
              {"transfer_function",
               {{"range", {0.0, 1.0}},
                {"color", json::array({json::array({0, 0.1, 0.2, 1}), json::array({0.5, 1, 1, 0.3}),
                                       json::array({1, 1, 0.2, 0})})},
                {"opacity", json::array({json::array({0, 0.05}), json::array({0.4, 0.3}), json::array({1, 0.8})})}}}};
}

// The scene in core and in batches of at most `slots` face slots: the same
// image, and the same after a transfer-function change re-composited.
void expect_batched_equals_in_core(const Scene& scene, const SceneData& data, uint64_t slots, bool recomposite) {
  SCOPED_TRACE("batch_slots " + std::to_string(slots));
  Renderer whole(device(), scene, data);
  const RenderResult in_core = whole.render();
  ASSERT_EQ(in_core.stats.batches, 1u);
  RenderOptions o;
  o.batch_slots = slots;
  Renderer batched(device(), scene, data, o);
  const RenderResult b = batched.render();
  EXPECT_GT(b.stats.batches, 1u);
  EXPECT_LE(b.stats.batch_slots, slots);
  EXPECT_TRUE(same_bits(b.image, in_core.image));
  EXPECT_EQ(b.stats.faces_total, in_core.stats.faces_total);
  EXPECT_EQ(b.stats.faces_in_image, in_core.stats.faces_in_image);
  EXPECT_EQ(b.stats.intersections, in_core.stats.intersections);
  EXPECT_DOUBLE_EQ(b.stats.depth_complexity, in_core.stats.depth_complexity);
  EXPECT_NE(b.stats.to_text().find("batches of at most"), std::string::npos);
  // Frames after the first store each batch's lists in one pass, sized from
  // the frame before (render_tiles.cl, GL_TWO_PHASE 4): again, and after a
  // zoom that makes the lists outgrow that size.
  const RenderResult second = batched.render();
  EXPECT_TRUE(same_bits(second.image, in_core.image)) << "second frame";
  EXPECT_EQ(second.stats.tiles_rerendered, 0u) << "the same view outgrew its lists' store";
  if (!scene.camera.perspective) {
    CameraSpec zoomed = scene.camera;
    zoomed.parallel_scale_auto = false;
    zoomed.parallel_scale = batched.camera().parallel_scale * 0.6;
    batched.set_view(zoomed, scene.image);
    whole.set_view(zoomed, scene.image);
    const RenderResult z1 = batched.render(), z2 = batched.render();
    const RenderResult w = whole.render();
    EXPECT_TRUE(same_bits(z1.image, w.image)) << "zoomed in";
    EXPECT_TRUE(same_bits(z2.image, w.image)) << "zoomed in, second frame";
    // 1 / 0.6^2 the crossings: past the store's headroom, so redone (and counted)
    EXPECT_GT(z1.stats.tiles_rerendered, 0u) << "the zoom did not outgrow the store: " << second.stats.intersections << " then " << z1.stats.intersections << " crossings in " << z1.stats.batches;
    EXPECT_EQ(z2.stats.tiles_rerendered, 0u);
  }
  if (!recomposite) return;
  batched.set_transfer_function(other_tf());
  whole.set_transfer_function(other_tf());
  const RenderResult re = batched.recomposite();
  EXPECT_TRUE(re.stats.recomposited);
  EXPECT_TRUE(same_bits(re.image, whole.render().image)) << "re-composited from the merged lists";
}

}  // namespace

TEST(Batches, PlanTilesEveryBlockOnceWithinItsLimits) {
  std::vector<StructuredBlock> blocks = {box_block(5, 4, 9, 0, 1, 0, 1, 0, 1, 0), box_block(3, 3, 3, 0, 1, 0, 1, 0, 1, 0),
                                         box_block(6, 5, 12, 0, 1, 0, 1, 0, 1, 0)};
  std::vector<std::unique_ptr<StructuredSource>> owned;
  std::vector<const FaceSource*> sources;
  for (size_t b = 0; b < blocks.size(); ++b) {
    owned.push_back(std::make_unique<StructuredSource>(blocks[b], "(test)", b));
    sources.push_back(owned.back().get());
  }
  for (uint64_t limit : {100u, 250u, 400u, 1000u, 100000u}) {
    SCOPED_TRACE("max_slots " + std::to_string(limit));
    BatchLimits lim;
    lim.max_slots = limit;
    const std::vector<Batch> plan = plan_batches(sources, {0, 1, 2}, lim);
    std::vector<std::set<uint64_t>> seen(3);
    std::vector<uint32_t> next_layer(3, 0);
    for (const Batch& b : plan) {
      EXPECT_LE(b.slots, limit);
      uint64_t slots = 0, nodes = 0;
      std::set<size_t> in_batch;
      for (const BatchPart& p : b.parts) {
        EXPECT_TRUE(in_batch.insert(p.source).second) << "a block's parts in one batch are one part";
        EXPECT_EQ(p.batch_face_first, slots);
        EXPECT_EQ(p.batch_node_first, nodes);
        EXPECT_EQ(p.l0, next_layer[p.source]) << "parts in layer order, none skipped";
        next_layer[p.source] = p.l1;
        for (const SlotRun& r : sources[p.source]->part_runs(p.l0, p.l1))
          for (uint64_t s = r.first; s < r.first + r.count; ++s) EXPECT_TRUE(seen[p.source].insert(s).second);
        slots += p.slots;
        nodes += p.node_count;
      }
      EXPECT_EQ(b.slots, slots);
      EXPECT_EQ(b.nodes, nodes);
    }
    for (size_t s = 0; s < 3; ++s) {
      EXPECT_EQ(next_layer[s], sources[s]->layers());
      EXPECT_EQ(seen[s].size(), sources[s]->face_slots()) << "every face slot of block " << s << " exactly once";
    }
    if (limit == 100000u) {
      EXPECT_EQ(plan.size(), 1u);
    }
  }
  BatchLimits tiny;
  tiny.max_slots = 20;  // block 0's one layer has 5*3 + 4*4 + 4*3*2 slots
  try {
    plan_batches(sources, {0}, tiny);
    ADD_FAILURE() << "a layer larger than a batch must be refused";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("block 0"), std::string::npos) << e.what();
  }
}

// Slabs' faces equal the whole block's, slot for slot, kinds included (cut
// planes stay internal; a blanked node's faces stay as they are).
TEST(Batches, SlabsOfABlockHoldItsFacesWithTheirKinds) {
  SceneData d = two_blocks_and_a_square();
  const StructuredBlock& b = std::get<StructuredBlock>(d.blocks[0].geometry);
  StructuredSource src(b, "(test)", 0);
  ClQueue& q = test::queue();
  DeviceBuffer<GlFace> whole(q, size_t(src.face_slots()), "whole");
  src.build_faces(q, whole, {100, 0, 0});
  const std::vector<GlFace> w = whole.download(q, "whole");
  for (const std::pair<uint32_t, uint32_t>& slab : {std::pair<uint32_t, uint32_t>{0, 3}, {3, 4}, {4, 8}, {2, 8}}) {
    SCOPED_TRACE("layers " + std::to_string(slab.first) + ".." + std::to_string(slab.second));
    const uint64_t slots = src.part_slots(slab.first, slab.second);
    const auto nodes = src.part_nodes(slab.first, slab.second);
    DeviceBuffer<GlFace> part(q, size_t(slots), "part");
    src.build_part(q, part, {7, 0, 0}, slab.first, slab.second);
    const std::vector<GlFace> p = part.download(q, "part");
    uint64_t at = 0;
    for (const SlotRun& r : src.part_runs(slab.first, slab.second))
      for (uint64_t s = r.first; s < r.first + r.count; ++s, ++at) {
        const GlFace& a = w[size_t(s)];
        const GlFace& c = p[size_t(at)];
        ASSERT_EQ(GL_META_KIND_WORD(c.meta), GL_META_KIND_WORD(a.meta)) << "slot " << s;
        for (int v = 0; v < 4; ++v) ASSERT_EQ(uint64_t(c.v[v]) - 7 + nodes.first, uint64_t(a.v[v]) - 100) << "slot " << s;
      }
    EXPECT_EQ(at, slots);
  }
}

TEST(Batches, BatchedRendersAreBitIdenticalToInCore) {
  const SceneData d = two_blocks_and_a_square();
  for (const char* model : {"preintegrated", "averaged", "exact"}) {
    SCOPED_TRACE(model);
    json j = scene_json(48, 40);
    j["render"]["optical_model"] = model;
    const Scene s = parse_scene(j, "");
    expect_batched_equals_in_core(s, d, 150, std::string(model) != "exact");
    expect_batched_equals_in_core(s, d, 700, false);
  }
  {
    SCOPED_TRACE("perspective, camera inside, 4 samples per pixel, double");
    json j = scene_json(40, 32);
    j["camera"] = {{"projection", "perspective"}, {"position", {-0.2, 0.1, 0.3}}, {"focal_point", {0.3, 0.0, -1}},
                   {"view_up", {0, 1, 0}}, {"view_angle", 70}};
    j["image"]["samples_per_pixel"] = 4;
    j["render"]["precision"] = "double";
    expect_batched_equals_in_core(parse_scene(j, ""), d, 200, true);
  }
  {
    SCOPED_TRACE("early termination");
    json j = scene_json(48, 40);
    j["render"]["termination"] = 0.6;
    expect_batched_equals_in_core(parse_scene(j, ""), d, 300, true);
  }
}

TEST(Batches, BatchedDemoAndUnstructuredMeshesAreBitIdenticalToInCore) {
  {
    SCOPED_TRACE("demo");
    const Scene s = builtin_demo_scene({"image.width=96", "image.height=72"});
    expect_batched_equals_in_core(s, load_scene_data(s), 9000, true);
  }
  if (!test::shared_available()) GTEST_SKIP() << "../shared/data not present";
  // Unstructured blocks go whole (one layer each), structured ones in slabs.
  const json lists[] = {
      json::array({{{"grid", test::shared_path("data/unstructured/PentaHexa.vtk")}},
                   {{"grid", test::shared_path("data/unstructured/hexa.vtk")}}}),
      json::array({{{"grid", test::shared_path("data/plot3d/multi-bin.xyz")},
                    {"solution", test::shared_path("data/plot3d/multi-bin.q")}}}),
      json::array({{{"grid", test::shared_path("data/cgns/multi.cgns")}}})};
  for (const json& list : lists) {
    SCOPED_TRACE(list.dump());
    const json j = {{"data", list}, {"image", {{"width", 48}, {"height", 40}}}};
    const Scene s = parse_scene(j, "");
    const SceneData data = load_scene_data(s);
    ASSERT_GT(data.blocks.size(), 1u);
    // Room for the largest unstructured block, and for a few structured layers.
    uint64_t slots = 0, largest = 0;
    for (const DataBlock& b : data.blocks) {
      const StructuredBlock* sb = std::get_if<StructuredBlock>(&b.geometry);
      const uint64_t n = sb ? uint64_t(sb->node_count()) * 3 : 0;
      slots += n;
      if (!sb) {
        UnstructuredSource u(std::get<UnstructuredBlock>(b.geometry), "(test)", 0);
        u.prepare(test::queue());
        largest = std::max<uint64_t>(largest, u.face_slots());
      }
    }
    expect_batched_equals_in_core(s, data, std::max<uint64_t>(largest, slots / 5), true);
  }
}
