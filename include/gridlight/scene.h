#pragma once
// Scene files (SPEC 3): everything needed to reproduce one image. Parsing
// validates every key (errors name the key path; unknown keys are errors),
// fills defaults, applies `--set key.path=value` overrides, and writes a scene
// back out. Nothing here exits; errors are InputError.
#include <array>
#include <string>
#include <vector>

namespace gridlight {

// A data.grid value that names the built-in demo dataset instead of a file.
inline constexpr const char* kBuiltinDemo = "builtin:demo";

struct DataSource {
  std::string grid;            // resolved against the scene file's directory
  std::string solution;        // "" when none
  std::string format = "auto";
  std::string scalar;          // "" = default (density for Plot3D)
  double gamma = 1.4;
};

struct WallSpec {
  int block = 0;
  std::string surface;              // imin, imax, jmin, jmax, kmin, kmax
  bool has_i = false, has_j = false, has_k = false;
  std::array<int, 2> i{}, j{}, k{}; // inclusive node-index ranges
  std::array<double, 3> color{1, 1, 1};
};

// An embedded triangle mesh (OBJ, STL or PLY), placed by scale, then
// rotate (degrees, right-handed, p' = Rz Ry Rx p), then translate.
struct GeometrySpec {
  std::string file;
  std::array<double, 3> color{0.8, 0.8, 0.8};
  std::array<double, 3> scale{1, 1, 1};
  std::array<double, 3> rotate{0, 0, 0};
  std::array<double, 3> translate{0, 0, 0};
};

struct TransferFunctionSpec {
  bool range_auto = true;
  std::array<double, 2> range{0, 1};
  std::vector<std::array<double, 4>> color{{0, 0, 0, 1}, {0.5, 1, 1, 1}, {1, 1, 0, 0}};
  std::vector<std::array<double, 2>> opacity{{0, 0}, {0.3, 0.02}, {0.7, 0.1}, {1, 0.3}};
  // When color came from a colour map shipped with gridlight ({"preset": name};
  // color holds its points) or from a ParaView preset file (the file and name).
  std::string preset;
  std::string paraview_file, paraview_name;
  bool unit_distance_auto = true;
  double unit_distance = 1;
};

struct CameraSpec {
  bool perspective = false;
  bool has_position = false, has_focal_point = false;  // neither: automatic camera
  std::array<double, 3> position{0, 0, 1}, focal_point{0, 0, 0}, view_up{0, 1, 0};
  bool parallel_scale_auto = true;
  double parallel_scale = 1;
  double view_angle = 30;  // degrees
};

struct ImageSpec {
  int width = 512, height = 512;
  std::array<double, 3> background{0, 0, 0};
  int samples_per_pixel = 1;  // 1, 4, 16 (any perfect square)
};

struct RenderSpec {
  std::string optical_model = "preintegrated";  // preintegrated | averaged | exact
  double termination = 0.999;              // (0, 1]
  int tile = 16;
  std::string precision = "float";         // float | double
};

struct Scene {
  std::string base_dir;       // directory of the scene file ("" = cwd)
  bool data_is_list = false;  // how "data" was written (kept for writing back)
  std::vector<DataSource> data;
  std::vector<WallSpec> walls;
  std::vector<GeometrySpec> geometry;
  TransferFunctionSpec transfer_function;
  CameraSpec camera;
  ImageSpec image;
  RenderSpec render;
};

// Reads the file, applies overrides ("key.path=value", value parsed as JSON,
// else taken as a string), then parses. Errors name the file and key path.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});
// A scene from JSON text; base_dir resolves relative paths; `name` names the
// text in messages (e.g. an upload's name).
Scene parse_scene_text(const std::string& text, const std::string& base_dir, const std::string& name,
                       const std::vector<std::string>& overrides = {});
// The built-in demo scene (the word "demo" on the command line), overrides applied.
Scene builtin_demo_scene(const std::vector<std::string>& overrides = {});

// The scene as JSON text with every key written (defaults included, "auto"
// kept), paths relative to base_dir: parse_scene_text of it gives the scene back.
std::string scene_to_json_text(const Scene& scene);
// The same scene with its paths made absolute and base_dir set to `dir`, so
// that scene_to_json_text writes paths relative to `dir` (for a scene written
// to another directory).
Scene with_base_dir(Scene scene, const std::string& dir);

// A path a scene names, as the parser stores it: resolved against base_dir
// ("" = the current directory) and normalised; builtin:demo as it is.
std::string resolve_scene_path(const std::string& base_dir, const std::string& p);

// The names of the colour maps shipped with gridlight, for "color": {"preset": name}.
std::vector<std::string> colormap_names();
// The scene with overrides applied, as load_scene applies them.
Scene apply_overrides(const Scene& scene, const std::vector<std::string>& overrides);

// A transfer-function file: a transfer_function object, or a scene whose
// transfer_function is used (for --tf). Relative ParaView preset paths are
// resolved against the file's directory; errors name the file.
TransferFunctionSpec load_transfer_function_file(const std::string& path);

}  // namespace gridlight
