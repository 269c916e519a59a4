#include "io/scene.h"

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "gridlight/error.h"
#include "test_util.h"

namespace gridlight {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::read_file;
using test::shared_available;
using test::shared_path;
using test::temp_dir;
using test::write_file;

json minimal() { return json::parse(R"({"data": {"grid": "g.xyz"}})"); }

// The message of the InputError that parsing `doc` throws ("" when none).
std::string parse_error(const json& doc, const std::string& base = "/base") {
  try {
    parse_scene(doc, base);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Parses minimal() with `key_path=value` applied and returns the error message.
std::string error_with(const std::string& assignment, json doc = minimal()) {
  apply_override(doc, assignment);
  return parse_error(doc);
}

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

TEST(SceneDefaults, FilledWhenLeftOut) {
  Scene s = parse_scene(minimal(), "/base/dir");
  EXPECT_EQ(s.base_dir, "/base/dir");
  ASSERT_EQ(s.data.size(), 1u);
  EXPECT_FALSE(s.data_is_list);
  EXPECT_EQ(s.data[0].grid, "/base/dir/g.xyz");
  EXPECT_EQ(s.data[0].solution, "");
  EXPECT_EQ(s.data[0].format, "auto");
  EXPECT_EQ(s.data[0].scalar, "");
  EXPECT_EQ(s.data[0].gamma, 1.4);
  EXPECT_TRUE(s.walls.empty());
  EXPECT_TRUE(s.geometry.empty());

  const auto& tf = s.transfer_function;
  EXPECT_TRUE(tf.range_auto);
  ASSERT_EQ(tf.color.size(), 3u);
  EXPECT_EQ(tf.color[1], (std::array<double, 4>{0.5, 1, 1, 1}));
  ASSERT_EQ(tf.opacity.size(), 4u);
  EXPECT_EQ(tf.opacity[3], (std::array<double, 2>{1, 0.3}));
  EXPECT_TRUE(tf.unit_distance_auto);
  EXPECT_TRUE(tf.paraview_file.empty());

  const auto& c = s.camera;
  EXPECT_FALSE(c.perspective);
  EXPECT_FALSE(c.has_position);
  EXPECT_FALSE(c.has_focal_point);
  EXPECT_EQ(c.view_up, (std::array<double, 3>{0, 1, 0}));
  EXPECT_TRUE(c.parallel_scale_auto);
  EXPECT_EQ(c.view_angle, 30);

  EXPECT_EQ(s.image.width, 512);
  EXPECT_EQ(s.image.height, 512);
  EXPECT_EQ(s.image.background, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(s.image.samples_per_pixel, 1);

  EXPECT_EQ(s.render.optical_model, "preintegrated");
  EXPECT_EQ(s.render.termination, 0.999);
  EXPECT_EQ(s.render.tile, 16);
  EXPECT_EQ(s.render.precision, "float");
}

TEST(SceneDefaults, WallAndGeometryDefaults) {
  json doc = minimal();
  doc["walls"] = json::parse(R"([{"surface": "kmin"}])");
  doc["geometry"] = json::parse(R"([{"file": "body.obj"}])");
  Scene s = parse_scene(doc, "/b");
  ASSERT_EQ(s.walls.size(), 1u);
  EXPECT_EQ(s.walls[0].block, 0);
  EXPECT_EQ(s.walls[0].surface, "kmin");
  EXPECT_FALSE(s.walls[0].has_i || s.walls[0].has_j || s.walls[0].has_k);
  EXPECT_EQ(s.walls[0].color, (std::array<double, 3>{1, 1, 1}));
  ASSERT_EQ(s.geometry.size(), 1u);
  EXPECT_EQ(s.geometry[0].file, "/b/body.obj");
  EXPECT_EQ(s.geometry[0].color, (std::array<double, 3>{0.8, 0.8, 0.8}));
}

TEST(SceneAnchors, BothParseWithResolvedPaths) {
  if (!shared_available()) GTEST_SKIP() << "shared data not available";
  for (const char* name : {"bluntfin_anchor.json", "post_anchor.json"}) {
    SCOPED_TRACE(name);
    Scene s = load_scene(shared_path(std::string("scenes/") + name));
    ASSERT_EQ(s.data.size(), 1u);
    EXPECT_TRUE(fs::is_regular_file(s.data[0].grid)) << s.data[0].grid;
    EXPECT_TRUE(fs::is_regular_file(s.data[0].solution)) << s.data[0].solution;
    EXPECT_EQ(fs::path(s.data[0].grid).lexically_normal().string(), s.data[0].grid);
    EXPECT_TRUE(s.camera.has_position);
    EXPECT_TRUE(s.camera.has_focal_point);
    EXPECT_FALSE(s.camera.parallel_scale_auto);
    EXPECT_EQ(s.image.width, 512);
    // Round trip from the real file.
    json j = scene_to_json(s);
    EXPECT_EQ(scene_to_json(parse_scene(j, s.base_dir)), j);
    EXPECT_EQ(j["data"]["grid"], fs::path(s.data[0].grid).lexically_relative(s.base_dir).string());
  }
  Scene b = load_scene(shared_path("scenes/bluntfin_anchor.json"));
  EXPECT_EQ(b.data[0].scalar, "density");
  EXPECT_EQ(b.camera.parallel_scale, 13.404401452573955);
  EXPECT_EQ(fs::path(b.data[0].grid).filename(), "bluntfinxyz.bin");
  Scene p = load_scene(shared_path("scenes/post_anchor.json"));
  EXPECT_EQ(p.data[0].scalar, "velocity_magnitude");
  EXPECT_EQ(p.transfer_function.opacity[0], (std::array<double, 2>{0, 0.4}));
}

const char* kFullScene = R"({
  "data": [ { "grid": "../grids/a.xyz", "solution": "a.q", "format": "binary,big", "scalar": "mach", "gamma": 1.3 },
            { "grid": "/abs/mesh.vtu", "scalar": "p" } ],
  "walls": [ { "block": 0, "surface": "kmin", "color": [1, 0.5, 0.25] },
             { "block": 2, "surface": "imax", "i": [0, 3], "j": [1, 1], "k": [2, 9] } ],
  "geometry": [ { "file": "sub/body.obj", "color": [0.1, 0.2, 0.3], "scale": [2, 1, 0.5], "rotate": [0, 90, 10],
                  "translate": [1, -2, 3] } ],
  "transfer_function": { "range": [-0.5, 2.25], "color": [[0, 0.1, 0.2, 0.3], [0.5, 0.5, 0.5, 0.5], [0.5, 1, 0, 0], [1, 0.3, 0.2, 0.1]],
                         "opacity": [[0, 0.125], [1, 0.7]], "unit_distance": 0.0123456789012345 },
  "camera": { "projection": "perspective", "position": [1.1, 2.2, 3.3], "focal_point": [0.1, 0.2, 0.30000000000000004],
              "view_up": [0, 0, 1], "parallel_scale": 7.5, "view_angle": 42.5 },
  "image": { "width": 320, "height": 200, "background": [0.2, 0.4, 0.6], "samples_per_pixel": 16 },
  "render": { "optical_model": "exact", "termination": 1, "tile": 32, "precision": "double" }
})";

// Field-by-field equality of two scenes (Scene has no operator==).
void expect_same(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.base_dir, b.base_dir);
  EXPECT_EQ(a.data_is_list, b.data_is_list);
  ASSERT_EQ(a.data.size(), b.data.size());
  for (size_t i = 0; i < a.data.size(); ++i) {
    EXPECT_EQ(a.data[i].grid, b.data[i].grid);
    EXPECT_EQ(a.data[i].solution, b.data[i].solution);
    EXPECT_EQ(a.data[i].format, b.data[i].format);
    EXPECT_EQ(a.data[i].scalar, b.data[i].scalar);
    EXPECT_EQ(a.data[i].gamma, b.data[i].gamma);
  }
  ASSERT_EQ(a.walls.size(), b.walls.size());
  for (size_t i = 0; i < a.walls.size(); ++i) {
    const auto &x = a.walls[i], &y = b.walls[i];
    EXPECT_EQ(x.block, y.block);
    EXPECT_EQ(x.surface, y.surface);
    EXPECT_EQ(x.has_i, y.has_i);
    EXPECT_EQ(x.has_j, y.has_j);
    EXPECT_EQ(x.has_k, y.has_k);
    EXPECT_EQ(x.i, y.i);
    EXPECT_EQ(x.j, y.j);
    EXPECT_EQ(x.k, y.k);
    EXPECT_EQ(x.color, y.color);
  }
  ASSERT_EQ(a.geometry.size(), b.geometry.size());
  for (size_t i = 0; i < a.geometry.size(); ++i) {
    EXPECT_EQ(a.geometry[i].file, b.geometry[i].file);
    EXPECT_EQ(a.geometry[i].color, b.geometry[i].color);
    EXPECT_EQ(a.geometry[i].scale, b.geometry[i].scale);
    EXPECT_EQ(a.geometry[i].rotate, b.geometry[i].rotate);
    EXPECT_EQ(a.geometry[i].translate, b.geometry[i].translate);
  }
  const auto &t = a.transfer_function, &u = b.transfer_function;
  EXPECT_EQ(t.range_auto, u.range_auto);
  EXPECT_EQ(t.range, u.range);
  EXPECT_EQ(t.color, u.color);
  EXPECT_EQ(t.opacity, u.opacity);
  EXPECT_EQ(t.paraview_file, u.paraview_file);
  EXPECT_EQ(t.paraview_name, u.paraview_name);
  EXPECT_EQ(t.unit_distance_auto, u.unit_distance_auto);
  EXPECT_EQ(t.unit_distance, u.unit_distance);
  const auto &c = a.camera, &d = b.camera;
  EXPECT_EQ(c.perspective, d.perspective);
  EXPECT_EQ(c.has_position, d.has_position);
  EXPECT_EQ(c.has_focal_point, d.has_focal_point);
  EXPECT_EQ(c.position, d.position);
  EXPECT_EQ(c.focal_point, d.focal_point);
  EXPECT_EQ(c.view_up, d.view_up);
  EXPECT_EQ(c.parallel_scale_auto, d.parallel_scale_auto);
  EXPECT_EQ(c.parallel_scale, d.parallel_scale);
  EXPECT_EQ(c.view_angle, d.view_angle);
  EXPECT_EQ(a.image.width, b.image.width);
  EXPECT_EQ(a.image.height, b.image.height);
  EXPECT_EQ(a.image.background, b.image.background);
  EXPECT_EQ(a.image.samples_per_pixel, b.image.samples_per_pixel);
  EXPECT_EQ(a.render.optical_model, b.render.optical_model);
  EXPECT_EQ(a.render.termination, b.render.termination);
  EXPECT_EQ(a.render.tile, b.render.tile);
  EXPECT_EQ(a.render.precision, b.render.precision);
}

TEST(SceneRoundTrip, FullSceneIsExact) {
  for (const std::string base : {"/work/scenes", "rel/scenes", ""}) {
    SCOPED_TRACE("base_dir '" + base + "'");
    Scene s = parse_scene(json::parse(kFullScene), base);
    json j = scene_to_json(s);
    Scene s2 = parse_scene(j, s.base_dir);
    expect_same(s, s2);
    EXPECT_EQ(scene_to_json(s2), j);
    EXPECT_EQ(scene_to_json(s2).dump(), j.dump());
    // Relative paths stay relative, absolute ones absolute.
    EXPECT_EQ(j["data"][0]["grid"], "../grids/a.xyz");
    EXPECT_EQ(j["data"][1]["grid"], "/abs/mesh.vtu");
    EXPECT_EQ(j["geometry"][0]["file"], "sub/body.obj");
  }
  Scene s = parse_scene(json::parse(kFullScene), "/work/scenes");
  EXPECT_EQ(s.data[0].grid, "/work/grids/a.xyz");
  EXPECT_EQ(s.data[0].solution, "/work/scenes/a.q");
  EXPECT_EQ(s.walls[1].k, (std::array<int, 2>{2, 9}));
  EXPECT_TRUE(s.camera.perspective);
  EXPECT_EQ(s.camera.focal_point[2], 0.30000000000000004);
}

TEST(SceneRoundTrip, DefaultsAreWrittenAndKeepAuto) {
  Scene s = parse_scene(minimal(), "/b");
  json j = scene_to_json(s);
  EXPECT_EQ(j["transfer_function"]["range"], "auto");
  EXPECT_EQ(j["transfer_function"]["unit_distance"], "auto");
  EXPECT_EQ(j["camera"]["parallel_scale"], "auto");
  EXPECT_FALSE(j["camera"].contains("position"));  // automatic camera stays automatic
  EXPECT_EQ(j["render"]["tile"], 16);
  EXPECT_EQ(j["image"]["samples_per_pixel"], 1);
  EXPECT_TRUE(j["data"].is_object());
  EXPECT_EQ(j["data"]["grid"], "g.xyz");
  Scene s2 = parse_scene(j, "/b");
  expect_same(s, s2);
  EXPECT_EQ(scene_to_json(s2), j);
}

TEST(SceneRoundTrip, ThroughAFileGivesTheSameScene) {
  std::string dir = temp_dir();
  fs::create_directories(dir + "/scenes");
  Scene s = parse_scene(json::parse(kFullScene), dir + "/scenes");
  write_file(dir + "/scenes/s.json", scene_to_json(s).dump(1));
  Scene s2 = load_scene(dir + "/scenes/s.json");
  expect_same(s, s2);
}

// --- Validation: every error names its key path. ---

TEST(SceneErrors, UnknownKeys) {
  json doc = minimal();
  doc["render"] = {{"tiel", 8}};
  std::string m = parse_error(doc);
  EXPECT_HAS(m, "render.tiel: unknown key");
  EXPECT_HAS(m, "did you mean 'tile'");
  doc = minimal();
  doc["cmaera"] = json::object();
  EXPECT_HAS(parse_error(doc), "cmaera: unknown key");
  EXPECT_HAS(error_with("data.gird=\"x\""), "data.gird: unknown key");
  EXPECT_HAS(error_with("transfer_function.zzz=1"), "transfer_function.zzz: unknown key (expected one of:");
  doc = minimal();
  doc["walls"] = json::parse(R"([{"surface": "kmin"}, {"surface": "kmax", "colour": [1, 1, 1]}])");
  EXPECT_HAS(parse_error(doc), "walls.1.colour: unknown key (did you mean 'color'?)");
}

TEST(SceneErrors, WrongTypes) {
  EXPECT_HAS(error_with("image.width=\"wide\""), "image.width: must be an integer in [1, 65536], found \"wide\"");
  EXPECT_HAS(error_with("image.width=2.5"), "image.width: must be an integer");
  EXPECT_HAS(error_with("render.termination=\"high\""), "render.termination: must be a number in (0, 1]");
  EXPECT_HAS(error_with("camera.position=3"), "camera.position: must be a list of 3 finite numbers, found 3");
  EXPECT_HAS(error_with("camera=[]"), "camera: must be an object, found []");
  EXPECT_HAS(error_with("data.grid=7"), "data.grid: must be a non-empty string, found 7");
  EXPECT_HAS(error_with("data.scalar=true"), "data.scalar: must be a non-empty string");
  EXPECT_HAS(error_with("data.format=[1]"), "data.format: must be a non-empty string");
  EXPECT_HAS(error_with("data=5"), "data: must be an object or a list of objects, found 5");
  EXPECT_HAS(error_with("walls={}"), "walls: must be a list of objects");
  EXPECT_HAS(error_with("walls=[3]"), "walls.0: must be an object, found 3");
  EXPECT_HAS(error_with("geometry=[{}]"), "geometry.0.file: required key is missing");
  EXPECT_HAS(error_with("transfer_function.color=3"), "transfer_function.color: must be a list of [u, r, g, b] points");
  EXPECT_HAS(error_with("render.precision=\"half\""), "render.precision: must be one of float, double, found \"half\"");
  EXPECT_HAS(error_with("render.optical_model=\"avg\""), "render.optical_model: must be one of preintegrated, averaged, exact");
  EXPECT_HAS(error_with("camera.projection=\"fisheye\""), "camera.projection: must be one of orthographic, perspective");
  EXPECT_HAS(parse_error(json::array()), "scene: must be a JSON object");
  EXPECT_HAS(parse_error(json::object()), "data: required key is missing");
  EXPECT_HAS(parse_error(json::parse(R"({"data": {}})")), "data.grid: required key is missing");
  EXPECT_HAS(parse_error(json::parse(R"({"data": []})")), "data: must not be an empty list");
  EXPECT_HAS(parse_error(json::parse(R"({"data": [{"grid": "a"}, {"grid": "b", "gamma": "x"}]})")),
             "data.1.gamma: must be a number > 1");
}

TEST(SceneErrors, OutOfRange) {
  EXPECT_HAS(error_with("image.width=-3"), "image.width: must be an integer in [1, 65536], found -3");
  EXPECT_HAS(error_with("image.height=65537"), "image.height: must be an integer in [1, 65536], found 65537");
  EXPECT_HAS(error_with("image.width=18446744073709551615"), "image.width: must be an integer in [1, 65536]");
  EXPECT_HAS(error_with("data.gamma=1"), "data.gamma: must be a number > 1, found 1");
  EXPECT_HAS(error_with("render.termination=0"), "render.termination: must be a number in (0, 1], found 0");
  EXPECT_HAS(error_with("render.termination=1.5"), "render.termination: must be a number in (0, 1]");
  EXPECT_HAS(error_with("render.tile=0"), "render.tile: must be an integer in [1, 256], found 0");
  EXPECT_HAS(error_with("render.tile=257"), "render.tile: must be an integer in [1, 256]");
  EXPECT_HAS(error_with("camera.view_angle=180"), "camera.view_angle: must be a number in (0, 180), found 180");
  EXPECT_HAS(error_with("camera.view_angle=0"), "camera.view_angle: must be a number in (0, 180)");
  EXPECT_HAS(error_with("camera.parallel_scale=0"), "camera.parallel_scale: must be \"auto\" or a number > 0, found 0");
  EXPECT_HAS(error_with("camera.parallel_scale=\"big\""), "camera.parallel_scale: must be \"auto\"");
  EXPECT_HAS(error_with("walls=[{\"block\": -1, \"surface\": \"kmin\"}]"), "walls.0.block: must be an integer >= 0");
  EXPECT_HAS(error_with("walls=[{\"surface\": \"kmn\"}]"),
             "walls.0.surface: must be one of imin, imax, jmin, jmax, kmin, kmax, found \"kmn\"");
  EXPECT_HAS(error_with("walls=[{\"block\": 1}]"), "walls.0.surface: required key is missing");
  EXPECT_HAS(error_with("walls=[{\"surface\": \"imin\", \"j\": [5, 2]}]"), "walls.0.j: must be [lo, hi]");
  EXPECT_HAS(error_with("walls=[{\"surface\": \"imin\", \"k\": [0, 1.5]}]"), "walls.0.k: must be [lo, hi]");
  EXPECT_HAS(error_with("walls=[{\"surface\": \"imin\", \"color\": [1, 2, 0]}]"),
             "walls.0.color: must be a list of 3 numbers in [0, 1], found [1,2,0]");
  EXPECT_HAS(error_with("geometry=[{\"file\": \"a.obj\", \"color\": [0, 0]}]"), "geometry.0.color: must be a list of 3");
  EXPECT_HAS(error_with("transfer_function.range=[2, 1]"), "transfer_function.range: must be \"auto\" or [min, max]");
  EXPECT_HAS(error_with("transfer_function.range=\"full\""), "transfer_function.range: must be \"auto\" or [min, max]");
  EXPECT_HAS(error_with("transfer_function.unit_distance=0"), "transfer_function.unit_distance: must be \"auto\" or a number > 0");
  EXPECT_HAS(error_with("transfer_function.color=[]"), "transfer_function.color: must be a non-empty list");
  EXPECT_HAS(error_with("transfer_function.color=[[0, 0, 0, 0], [0.5, 1, 1, 1.5]]"),
             "transfer_function.color.1: must be a list of 4 numbers in [0, 1]");
  EXPECT_HAS(error_with("transfer_function.color=[[0.5, 0, 0, 0], [0.25, 1, 1, 1]]"),
             "transfer_function.color.1: u = 0.25 is less than the previous point's u = 0.5");
  EXPECT_HAS(error_with("transfer_function.opacity=[[0, 0], [1.5, 1]]"), "transfer_function.opacity.1: must be a list of 2");
  EXPECT_HAS(error_with("transfer_function.opacity=[[0, 1.01]]"), "transfer_function.opacity.0:");
}

TEST(SceneErrors, CameraPlacement) {
  EXPECT_HAS(error_with("camera.position=[1, 2, 3]"), "camera.focal_point: required key is missing");
  EXPECT_HAS(error_with("camera.focal_point=[1, 2, 3]"), "camera.position: required key is missing");
  json doc = minimal();
  doc["camera"] = json::parse(R"({"position": [0, 0, 5], "focal_point": [0, 0, 1], "view_up": [0, 0, -2]})");
  EXPECT_HAS(parse_error(doc), "camera.view_up: must not be parallel to the view direction");
  doc["camera"]["view_up"] = {0, 0, 0};
  EXPECT_HAS(parse_error(doc), "camera.view_up: must not be the zero vector");
  doc["camera"]["view_up"] = {0, 1, 0};
  doc["camera"]["focal_point"] = {0, 0, 5};
  EXPECT_HAS(parse_error(doc), "camera.focal_point: must differ from camera.position");
  // The automatic camera looks along -z, so view_up along z is parallel too.
  EXPECT_HAS(error_with("camera.view_up=[0, 0, 1]"), "camera.view_up: must not be parallel to the view direction");
  EXPECT_EQ(error_with("camera.view_up=[1, 0, 0]"), "");
}

TEST(SceneErrors, SamplesPerPixelAndImageSize) {
  for (int n : {1, 4, 9, 16, 25, 36, 49, 64}) EXPECT_EQ(error_with("image.samples_per_pixel=" + std::to_string(n)), "");
  EXPECT_HAS(error_with("image.samples_per_pixel=3"), "image.samples_per_pixel: must be an integer that is a perfect square");
  EXPECT_HAS(error_with("image.samples_per_pixel=3"), "found 3");
  EXPECT_HAS(error_with("image.samples_per_pixel=81"), "image.samples_per_pixel:");
  EXPECT_HAS(error_with("image.samples_per_pixel=0"), "image.samples_per_pixel:");
  json doc = minimal();
  doc["image"] = {{"width", 65536}, {"height", 65536}};
  EXPECT_HAS(parse_error(doc), "image: width x height = 65536 x 65536 = 4294967296 pixels exceeds the limit");
  doc["image"] = {{"width", 65536}, {"height", 4096}};  // exactly 2^28
  EXPECT_EQ(parse_error(doc), "");
}

TEST(SceneErrors, FileProblemsNameTheFile) {
  std::string dir = temp_dir();
  std::string bad = dir + "/bad.json";
  write_file(bad, "{\n  \"data\": {\"grid\": \"g\"},\n  \"image\": { \"width\": 5, }\n}\n");
  try {
    load_scene(bad);
    FAIL() << "no error";
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_HAS(m, bad + ": invalid JSON");
    EXPECT_HAS(m, "line 3");
    EXPECT_HAS(m, "column");
  }
  write_file(bad, "{\"data\": {\"grid\": \"g\"}} // comment\n");
  EXPECT_THROW(load_scene(bad), InputError);  // plain JSON: no comments
  try {
    load_scene(dir + "/missing.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), dir + "/missing.json: cannot open scene file");
  }
  // A key error inside a file names both.
  std::string scene = dir + "/s.json";
  write_file(scene, R"({"data": {"grid": "g"}, "render": {"tile": 0}})");
  try {
    load_scene(scene);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), scene + ": render.tile: must be an integer in [1, 256], found 0");
  }
}

// --- Overrides ---

TEST(SceneOverrides, ValuesAndPaths) {
  json doc = minimal();
  apply_override(doc, "camera.parallel_scale=3");
  EXPECT_EQ(doc["camera"]["parallel_scale"], 3);  // created camera on the way
  apply_override(doc, "data.scalar=mach");        // not JSON: a string
  EXPECT_EQ(doc["data"]["scalar"], "mach");
  apply_override(doc, "data.format=\"binary\"");  // a JSON string
  EXPECT_EQ(doc["data"]["format"], "binary");
  apply_override(doc, "image.background=[0.1, 0.2, 0.3]");
  EXPECT_EQ(doc["image"]["background"][2], 0.3);
  apply_override(doc, " render.tile = 8");
  EXPECT_EQ(doc["render"]["tile"], 8);
  apply_override(doc, "camera.projection=perspective");
  Scene s = parse_scene(doc, "/b");
  EXPECT_EQ(s.camera.parallel_scale, 3);
  EXPECT_FALSE(s.camera.parallel_scale_auto);
  EXPECT_EQ(s.data[0].scalar, "mach");
  EXPECT_EQ(s.render.tile, 8);
  EXPECT_TRUE(s.camera.perspective);

  json list = json::parse(R"({"data": [{"grid": "a"}, {"grid": "b"}], "walls": [{"surface": "kmin"}]})");
  apply_override(list, "data.1.grid=c.xyz");
  apply_override(list, "walls.0.color=[0, 1, 0]");
  apply_override(list, "walls.1.surface=imax");  // one past the end appends
  apply_override(list, "geometry.0.file=body.obj");  // missing list created
  Scene t = parse_scene(list, "/b");
  EXPECT_EQ(t.data[1].grid, "/b/c.xyz");
  EXPECT_EQ(t.walls[0].color, (std::array<double, 3>{0, 1, 0}));
  ASSERT_EQ(t.walls.size(), 2u);
  EXPECT_EQ(t.walls[1].surface, "imax");
  ASSERT_EQ(t.geometry.size(), 1u);
  EXPECT_EQ(t.geometry[0].file, "/b/body.obj");

  // Through load_scene, applied before validation.
  std::string dir = temp_dir();
  write_file(dir + "/s.json", minimal().dump());
  Scene u = load_scene(dir + "/s.json", {"image.width=64", "transfer_function.range=[0, 2]"});
  EXPECT_EQ(u.image.width, 64);
  EXPECT_FALSE(u.transfer_function.range_auto);
  EXPECT_EQ(u.transfer_function.range, (std::array<double, 2>{0, 2}));
  try {
    load_scene(dir + "/s.json", {"image.width=-3"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "image.width: must be an integer in [1, 65536], found -3");
  }
}

TEST(SceneOverrides, MalformedNameTheOverride) {
  auto message = [](const std::string& a) {
    json doc = json::parse(R"({"data": [{"grid": "a"}], "image": {"width": 5}})");
    try {
      apply_override(doc, a);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_HAS(message("camera.parallel_scale"), "override 'camera.parallel_scale': expected key.path=value");
  EXPECT_HAS(message("=3"), "override '=3': empty key path");
  EXPECT_HAS(message("camera..x=1"), "override 'camera..x=1': empty component");
  EXPECT_HAS(message("data.5.grid=x"), "override 'data.5.grid=x': index 5 is out of range: 'data' has 1 entries");
  EXPECT_HAS(message("data.first.grid=x"), "override 'data.first.grid=x': 'data' is a list");
  EXPECT_HAS(message("image.0=1"), "override 'image.0=1': 'image' is an object, not a list");
  EXPECT_HAS(message("image.width.x=1"), "override 'image.width.x=1': 'image.width' is number");
  std::string dir = temp_dir();
  write_file(dir + "/s.json", minimal().dump());
  try {
    load_scene(dir + "/s.json", {"render.tile"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_HAS(e.what(), "override 'render.tile'");
  }
}

// --- ParaView presets ---

const char* kPresets = R"([
  { "Name": "Cool to Warm", "ColorSpace": "Diverging",
    "RGBPoints": [-2, 0.23, 0.299, 0.754,  0, 0.865, 0.865, 0.865,  6, 0.706, 0.016, 0.15] },
  { "Name": "Gray", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1] }
])";

TEST(SceneParaView, PresetByName) {
  std::string dir = temp_dir();
  fs::create_directories(dir + "/maps");
  write_file(dir + "/maps/presets.json", kPresets);
  json doc = minimal();
  doc["transfer_function"] = {{"color", {{"paraview", "maps/presets.json"}, {"name", "Cool to Warm"}}}};
  Scene s = parse_scene(doc, dir);
  const auto& tf = s.transfer_function;
  EXPECT_EQ(tf.paraview_file, dir + "/maps/presets.json");
  EXPECT_EQ(tf.paraview_name, "Cool to Warm");
  ASSERT_EQ(tf.color.size(), 3u);
  EXPECT_EQ(tf.color[0], (std::array<double, 4>{0, 0.23, 0.299, 0.754}));
  EXPECT_EQ(tf.color[1], (std::array<double, 4>{0.25, 0.865, 0.865, 0.865}));  // x = 0 over [-2, 6]
  EXPECT_EQ(tf.color[2], (std::array<double, 4>{1, 0.706, 0.016, 0.15}));

  json j = scene_to_json(s);
  EXPECT_EQ(j["transfer_function"]["color"]["paraview"], "maps/presets.json");
  EXPECT_EQ(j["transfer_function"]["color"]["name"], "Cool to Warm");
  Scene s2 = parse_scene(j, dir);
  expect_same(s, s2);
  EXPECT_EQ(scene_to_json(s2), j);
}

TEST(SceneParaView, Errors) {
  std::string dir = temp_dir();
  write_file(dir + "/p.json", kPresets);
  write_file(dir + "/broken.json", "[{\"Name\": \"x\", ");
  write_file(dir + "/one.json", R"({"Name": "Only", "RGBPoints": [5, 1, 0, 0, 5, 0, 0, 1]})");
  auto err = [&](const json& color) {
    json doc = minimal();
    doc["transfer_function"] = {{"color", color}};
    return parse_error(doc, dir);
  };
  EXPECT_HAS(err({{"paraview", "p.json"}}), "transfer_function.color.name: required");
  EXPECT_HAS(err({{"paraview", "p.json"}, {"name", "Viridis"}}),
             "transfer_function.color.name: no preset named 'Viridis'");
  EXPECT_HAS(err({{"paraview", "p.json"}, {"name", "Viridis"}}), "Cool to Warm, Gray");
  EXPECT_HAS(err({{"paraview", "nope.json"}, {"name", "Gray"}}), "transfer_function.color.paraview: cannot open");
  EXPECT_HAS(err({{"paraview", "broken.json"}}), "transfer_function.color.paraview: '" + dir + "/broken.json': invalid JSON");
  EXPECT_HAS(err({{"paraview", "p.json"}, {"nmae", "Gray"}}), "transfer_function.color.nmae: unknown key");
  EXPECT_HAS(err({{"name", "Gray"}}), "transfer_function.color.paraview: required key is missing");
  // A single preset needs no name; equal x everywhere maps to u = 0.
  json doc = minimal();
  doc["transfer_function"] = {{"color", {{"paraview", "one.json"}}}};
  Scene s = parse_scene(doc, dir);
  EXPECT_EQ(s.transfer_function.paraview_name, "Only");
  ASSERT_EQ(s.transfer_function.color.size(), 2u);
  EXPECT_EQ(s.transfer_function.color[1], (std::array<double, 4>{0, 0, 0, 1}));
}

}  // namespace
}  // namespace gridlight

namespace gridlight {
namespace {

// Found by tests/fuzz/fuzz_scene (issue 11): a --set value that is not
// UTF-8 was taken as a string and made the scene impossible to write back
// (--write-scene ended in an internal error). Now the override is refused,
// naming it; and a path that is not UTF-8 (the quick path takes file names
// from the command line) makes writing the scene an InputError.
TEST(SceneOverrides, AValueThatIsNotUtf8IsRefusedNamingTheOverride) {
  const std::string text = R"({"data": {"grid": "builtin:demo"}})";
  try {
    parse_scene_text(text, "", "s.json", {"data.format=\xff"});
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("override 'data.format="), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not valid UTF-8"), std::string::npos) << e.what();
  }
  // Valid UTF-8 beyond ASCII is a string like any other, and round-trips.
  const Scene s = parse_scene_text(text, "", "s.json", {"data.scalar=\xc3\xa9nergie"});
  EXPECT_EQ(s.data[0].scalar, "\xc3\xa9nergie");
  EXPECT_EQ(scene_to_json_text(parse_scene_text(scene_to_json_text(s), "", "w.json")), scene_to_json_text(s));
}

TEST(SceneOverrides, WritingAScenePathThatIsNotUtf8IsAnInputError) {
  Scene s = builtin_demo_scene();
  s.data[0].grid = "/data/run\xff.xyz";
  EXPECT_THROW(scene_to_json_text(s), InputError);
}

}  // namespace
}  // namespace gridlight
