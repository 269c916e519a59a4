#include "server/scene_view.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gridlight/camera.h"
#include "gridlight/error.h"
#include "gridlight/output.h"
#include "server/exploration.h"

namespace gridlight::server {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr size_t kMaxSceneBytes = size_t(16) << 20;
constexpr int kHistogramBins = 128;
constexpr size_t kMaxOutlineSegments = 150000;
constexpr size_t kMaxOutlinePoints = 40000;

json vec3(const double* v) { return json::array({v[0], v[1], v[2]}); }

json camera_json(const ResolvedCamera& c) {
  return {{"perspective", c.perspective}, {"position", vec3(c.position)}, {"focal_point", vec3(c.focal)},
          {"view_up", vec3(c.v)},         {"parallel_scale", c.parallel_scale}, {"view_angle", c.view_angle}};
}

// The scalar's histogram over live, finite node values.
json histogram(const SceneData& data) {
  const std::vector<double> v = live_scalar_values(data);
  std::vector<uint64_t> counts(kHistogramBins, 0);
  if (v.empty()) return {{"min", 0}, {"max", 1}, {"counts", counts}, {"values", 0}};
  const auto [lo_it, hi_it] = std::minmax_element(v.begin(), v.end());
  const double lo = *lo_it, hi = *hi_it;
  for (double x : v) {
    const int k = hi > lo ? int((x - lo) / (hi - lo) * kHistogramBins) : 0;
    counts[size_t(std::clamp(k, 0, kHistogramBins - 1))]++;
  }
  return {{"min", lo}, {"max", hi}, {"counts", counts}, {"values", v.size()}};
}

// The local view's drawing: grid lines on every structured block's six
// boundary faces (about a dozen per direction), and a sample of the nodes of
// unstructured blocks and embedded geometry ("external nodes", seed 1.3.1).
json outline(const SceneData& data) {
  std::vector<float> lines, points;
  auto segment = [&](const StructuredBlock& b, int64_t p, int64_t q) {
    if (!b.live(p) || !b.live(q)) return;
    for (int64_t n : {p, q}) {
      lines.push_back(float(b.x[size_t(n)]));
      lines.push_back(float(b.y[size_t(n)]));
      lines.push_back(float(b.z[size_t(n)]));
    }
  };
  size_t unstructured_nodes = 0;
  for (const DataBlock& db : data.blocks)
    if (const auto* u = std::get_if<UnstructuredBlock>(&db.geometry)) unstructured_nodes += u->x.size();
  for (const SurfaceMesh& m : data.geometry) unstructured_nodes += m.x.size();
  const size_t point_stride = std::max<size_t>(1, (unstructured_nodes + kMaxOutlinePoints - 1) / kMaxOutlinePoints);
  auto sample = [&](const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z) {
    for (size_t n = 0; n < x.size(); n += point_stride) {
      points.push_back(float(x[n]));
      points.push_back(float(y[n]));
      points.push_back(float(z[n]));
    }
  };
  for (const DataBlock& db : data.blocks) {
    if (const auto* u = std::get_if<UnstructuredBlock>(&db.geometry)) {
      sample(u->x, u->y, u->z);
      continue;
    }
    const StructuredBlock& b = std::get<StructuredBlock>(db.geometry);
    const int64_t n[3] = {b.ni, b.nj, b.nk};
    auto node = [&](const int64_t* ijk) { return b.node_index(ijk[0], ijk[1], ijk[2]); };
    // For each face (axis a fixed at its min or max), lines along the other
    // two axes: every `stride`-th line, and the last one.
    for (int a = 0; a < 3; ++a) {
      if (n[a] < 1) continue;
      for (int64_t side : {int64_t(0), n[a] - 1}) {
        for (int along = 0; along < 3; ++along) {
          if (along == a) continue;
          const int across = 3 - a - along;
          const int64_t stride = std::max<int64_t>(1, n[across] / 12);
          const int64_t step = std::max<int64_t>(1, n[along] / 48);
          std::vector<int64_t> lines_at;
          for (int64_t c = 0; c < n[across]; c += stride) lines_at.push_back(c);
          if (lines_at.back() != n[across] - 1) lines_at.push_back(n[across] - 1);
          for (int64_t c : lines_at) {
            int64_t ijk[3];
            ijk[a] = side;
            ijk[across] = c;
            for (int64_t t = 0; t + 1 < n[along]; t += step) {
              ijk[along] = t;
              const int64_t p = node(ijk);
              ijk[along] = std::min(t + step, n[along] - 1);
              segment(b, p, node(ijk));
            }
          }
        }
        if (n[a] == 1) break;
      }
    }
    if (lines.size() / 6 > kMaxOutlineSegments) break;
  }
  for (const SurfaceMesh& m : data.geometry) sample(m.x, m.y, m.z);
  return {{"lines", lines}, {"points", points}};
}

}  // namespace

SceneView::SceneView(Device& device, const DataRoot& root, const ExplorationOptions& options)
    : device_(device), root_(root), options_(options) {}

SceneView::~SceneView() { release(); }

void SceneView::release() {
  renderer_.reset();
  data_.reset();
  data_key_.clear();
  setup_key_.clear();
  view_key_.clear();
  lists_kept_ = false;
  can_keep_lists_ = false;
  full_frames_at_view_ = 0;
}

json SceneView::page_json(const Scene& scene) const {
  return json::parse(scene_to_json_text(with_base_dir(scene, root_.path())));
}

void check_scene_paths(const DataRoot& root, const Scene& s) {
  auto check = [&](const std::string& key, const std::string& p) {
    if (p.empty() || p == kBuiltinDemo) return;
    if (!root.contains(p)) throw InputError(key + ": '" + p + "' is outside the data root");
  };
  for (size_t i = 0; i < s.data.size(); ++i) {
    check("data.grid", s.data[i].grid);
    check("data.solution", s.data[i].solution);
  }
  for (const GeometrySpec& g : s.geometry) check("geometry.file", g.file);
  check("transfer_function.color.paraview", s.transfer_function.paraview_file);
}

void SceneView::check_paths(const Scene& s) const { check_scene_paths(root_, s); }

// Parses a scene after checking, in its raw JSON, that every path it names
// lies inside the data root: the parser itself reads ParaView preset files.
Scene SceneView::parse_checked(const std::string& text, const std::string& base_dir, const std::string& name) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(name + ": not JSON: " + e.what());
  }
  auto check = [&](const std::string& key, const json* v) {
    if (!v || !v->is_string()) return;  // the parser names what is wrong
    const std::string p = v->get<std::string>();
    if (p.empty() || p == kBuiltinDemo) return;
    if (!root_.contains(resolve_scene_path(base_dir, p)))
      throw InputError(name + ": " + key + ": '" + p + "' is outside the data root");
  };
  auto field = [](const json& o, const char* k) -> const json* {
    if (!o.is_object()) return nullptr;
    auto it = o.find(k);
    return it == o.end() ? nullptr : &*it;
  };
  if (doc.is_object()) {
    if (const json* d = field(doc, "data")) {
      std::vector<const json*> entries;
      if (d->is_array())
        for (const json& e : *d) entries.push_back(&e);
      else
        entries.push_back(d);
      for (const json* e : entries) {
        check("data.grid", field(*e, "grid"));
        check("data.solution", field(*e, "solution"));
      }
    }
    if (const json* g = field(doc, "geometry"); g && g->is_array())
      for (const json& e : *g) check("geometry.file", field(e, "file"));
    if (const json* tf = field(doc, "transfer_function"))
      if (const json* c = field(*tf, "color")) check("transfer_function.color.paraview", field(*c, "paraview"));
  }
  Scene s = parse_scene_text(text, base_dir, name);
  check_paths(s);
  return s;
}

Scene SceneView::parse_page_scene(const json& scene) {
  if (!scene.is_object()) throw InputError("scene: must be a JSON object");
  Scene s = parse_checked(scene.dump(), root_.path(), "scene");
  const int64_t pixels = int64_t(s.image.width) * s.image.height;
  if (pixels > options_.max_image_pixels)
    throw InputError("image.width x image.height: " + std::to_string(s.image.width) + " x " +
                     std::to_string(s.image.height) + " is over this server's limit of " +
                     std::to_string(options_.max_image_pixels) + " pixels");
  return s;
}

// What a view is: the camera as the page's scene says it, and the image.
static std::string view_key(const json& scene_json, const ImageSpec& image) {
  std::ostringstream k;
  k.precision(17);
  k << scene_json["camera"].dump() << ' ' << image.width << 'x' << image.height << 'x' << image.samples_per_pixel << ' '
    << image.background[0] << ',' << image.background[1] << ',' << image.background[2];
  return k.str();
}

void SceneView::ensure(const Scene& s, const json& scene_json, std::unique_ptr<SceneData> loaded) {
  json j = scene_json;
  const std::string data_key = j["data"].dump();
  for (const char* k : {"camera", "image", "transfer_function"}) j.erase(k);
  j["render"].erase("optical_model");
  j["render"].erase("termination");
  const std::string setup_key = j.dump();
  if (loaded || !data_ || data_key != data_key_) {
    renderer_.reset();
    data_.reset();
    data_key_.clear();
    data_ = loaded ? std::move(loaded) : std::make_unique<SceneData>(load_scene_data(s));
    data_key_ = data_key;
  }
  if (!renderer_ || setup_key != setup_key_) {
    renderer_.reset();
    setup_key_.clear();
    renderer_ = std::make_unique<Renderer>(device_, s, *data_, options_.render);
    setup_key_ = setup_key;
    view_key_ = view_key(scene_json, s.image);
    lists_kept_ = false;
    can_keep_lists_ = false;
    full_frames_at_view_ = 0;
  }
}

json SceneView::adopt(const Scene& s, std::unique_ptr<SceneData> loaded) {
  const json scene_json = page_json(s);
  ensure(s, scene_json, std::move(loaded));
  CameraSpec automatic;
  automatic.perspective = s.camera.perspective;
  automatic.view_angle = s.camera.view_angle;
  const ResolvedCamera auto_camera = resolve_camera(automatic, renderer_->live_box());
  // Files named relative to the data root (the page never sees the
  // server's absolute paths).
  std::string files;
  for (const DataSource& d : s.data)
    for (const std::string& f : {d.grid, d.solution})
      if (!f.empty()) files += (files.empty() ? "" : ", ") + (f == kBuiltinDemo ? f : root_.relative(f));
  std::vector<std::string> warnings;
  for (std::string w : data_->warnings) {
    for (size_t at; (at = w.find(root_.path() + "/")) != std::string::npos;) w.erase(at, root_.path().size() + 1);
    warnings.push_back(w);
  }
  json info = {{"blocks", data_->blocks.size()}, {"scalar", data_->scalar_name}, {"path", files},
               {"warnings", warnings}};
  uint64_t nodes = 0;
  for (const DataBlock& b : data_->blocks) nodes += b.scalar.size();
  info["nodes"] = nodes;
  info["scalars"] = data_->scalar_names;  // those the first data entry offers
  const auto& box = renderer_->live_box();
  return {{"type", "loaded"},
          {"scene", scene_json},
          {"camera", camera_json(renderer_->camera())},
          {"auto_camera", camera_json(auto_camera)},
          {"box", box},
          {"histogram", histogram(*data_)},
          {"outline", outline(*data_)},
          {"info", info}};
}

json SceneView::load_initial() {
  if (!initial_) throw InputError("no initial scene");
  check_paths(*initial_);
  return adopt(*initial_);
}

json SceneView::load_demo() { return adopt(builtin_demo_scene()); }

json SceneView::open_files(const std::string& grid, const std::string& solution, const std::string& scalar,
                           const std::string& format, const std::string& colormap) {
  if (grid.empty()) throw InputError("open: no grid file given");
  QuickScene q;
  q.files.push_back(root_.resolve(grid));
  if (!solution.empty()) q.files.push_back(root_.resolve(solution));
  q.scalar = scalar;
  q.format = format;
  q.colormap = colormap;
  auto data = std::make_unique<SceneData>();
  Scene s = quick_scene(q, data.get());
  check_paths(s);
  return adopt(s, std::move(data));
}

json SceneView::load_scene_file(const std::string& path) {
  const std::string abs = root_.resolve(path);
  std::ifstream in(abs, std::ios::binary);
  if (!in) throw InputError("'" + path + "': cannot open");
  std::string text;
  text.resize(kMaxSceneBytes + 1);
  in.read(text.data(), std::streamsize(text.size()));
  text.resize(size_t(in.gcount()));
  if (text.size() > kMaxSceneBytes) throw InputError("'" + path + "': over 16 MiB; not a scene file");
  return adopt(parse_checked(text, fs::path(abs).parent_path().string(), path));
}

json SceneView::load_scene_text(const std::string& text, const std::string& name) {
  if (text.size() > kMaxSceneBytes) throw InputError(name + ": over 16 MiB; not a scene file");
  return adopt(parse_checked(text, root_.path(), name));
}

SceneView::Frame SceneView::render(const json& page_scene, bool preview, const ProgressFn& progress) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  const auto t0 = Clock::now();
  Scene s = parse_page_scene(page_scene);
  const json scene_json = page_json(s);
  ensure(s, scene_json);
  const auto t1 = Clock::now();
  ImageSpec image = s.image;
  if (preview) {
    image.width = std::max(1, (image.width + 1) / 2);
    image.height = std::max(1, (image.height + 1) / 2);
    image.samples_per_pixel = 1;
  }
  const std::string key = view_key(scene_json, image);
  if (key != view_key_) {
    view_key_.clear();
    lists_kept_ = false;
    can_keep_lists_ = false;
    full_frames_at_view_ = 0;
    renderer_->set_view(s.camera, image);
    view_key_ = key;
  }
  renderer_->set_transfer_function(s.transfer_function);
  renderer_->set_compositing(s.render.optical_model, s.render.termination);
  const auto t2 = Clock::now();
  RenderResult r;
  std::string mode;
  if (preview) {
    lists_kept_ = false;
    r = renderer_->render(progress);
    mode = "preview";
  } else if (lists_kept_) {
    r = renderer_->recomposite();
    mode = "recomposite";
  } else if (full_frames_at_view_ == 0) {
    // The first full frame at a view: its lists are kept afterwards, when
    // the tab is idle (keep_lists), so that a view change is not charged
    // for them.
    r = renderer_->render(progress);
    mode = "render";
  } else {
    // A second full frame at the same view (a transfer-function edit) that
    // found no kept lists: keep them now for the edits that follow.
    r = renderer_->render_keep_lists(progress);
    lists_kept_ = r.stats.lists_kept;
    mode = "render";
  }
  if (!preview) ++full_frames_at_view_;
  can_keep_lists_ = !preview && !lists_kept_;
  Frame f;
  f.background = image.background;
  f.header = {{"mode", mode},
              {"preview", preview},
              {"width", r.image.width},
              {"height", r.image.height},
              {"stats", json::parse(r.stats.to_json())},
              {"camera", camera_json(renderer_->camera())},
              {"color_points", s.transfer_function.color},
              {"server_ms", {{"scene", ms(t0, t1)}, {"view", ms(t1, t2)}, {"frame", ms(t2, Clock::now())}}}};
  f.image = std::move(r.image);
  return f;
}

bool SceneView::keep_lists(const ProgressFn& progress) {
  if (!renderer_ || !can_keep_lists_) return false;
  can_keep_lists_ = false;
  const RenderResult r = renderer_->render_keep_lists(progress);
  lists_kept_ = r.stats.lists_kept;
  return lists_kept_;
}

json SceneView::save_scene(const std::string& path, const json& page_scene) {
  if (path.size() < 6 || path.compare(path.size() - 5, 5, ".json") != 0)
    throw InputError("save_scene: '" + path + "' must end in .json");
  Scene s = parse_page_scene(page_scene);
  const std::string target = root_.resolve(path, false);
  write_text_file(target, scene_to_json_text(with_base_dir(s, fs::path(target).parent_path().string())));
  return {{"type", "saved"}, {"path", root_.relative(target)}};
}

}  // namespace gridlight::server
