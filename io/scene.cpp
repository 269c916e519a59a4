#include "io/scene.h"

#include <cstdio>
#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gridlight/error.h"
#include "io/colormap_presets.h"
#include "io/demo_dataset.h"

namespace gridlight {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// Messages. Every error is "key.path: problem[, found X]".

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw InputError(path + ": " + problem);
}

std::string found(const json& v) {
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return "found " + s;
}

std::string child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string child(const std::string& path, size_t index) { return child(path, std::to_string(index)); }

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& item : items) s += (s.empty() ? "" : ", ") + item;
  return s;
}

// An unknown (e.g. misspelt) key is an error, never silently ignored.
void check_keys(const json& obj, const std::string& path, const std::vector<std::string>& known) {
  for (const auto& item : obj.items()) {
    const std::string& key = item.key();
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    std::string best;
    size_t best_d = 3;
    for (const auto& k : known) {
      size_t d = edit_distance(key, k);
      if (d < best_d) best_d = d, best = k;
    }
    fail(child(path, key), best.empty() ? "unknown key (expected one of: " + join(known) + ")"
                                        : "unknown key (did you mean '" + best + "'?)");
  }
}

const json* find(const json& obj, const char* key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

void need_object(const json& v, const std::string& path) {
  if (!v.is_object()) fail(path, "must be an object, " + found(v));
}

// Range text like "[0, 1]", "(0, 180)", "> 1"; the check is done by the caller.
double number_where(const json& v, const std::string& path, bool ok, const std::string& range) {
  if (!v.is_number() || !ok) fail(path, "must be a number " + range + ", " + found(v));
  return v.get<double>();
}

double number_in(const json& v, const std::string& path, double lo, double hi, bool lo_open, bool hi_open,
                 const std::string& range) {
  bool ok = false;
  if (v.is_number()) {
    double d = v.get<double>();
    ok = std::isfinite(d) && (lo_open ? d > lo : d >= lo) && (hi_open ? d < hi : d <= hi);
  }
  return number_where(v, path, ok, range);
}

int64_t integer_in(const json& v, const std::string& path, int64_t lo, int64_t hi, const std::string& range) {
  bool ok = false;
  int64_t value = 0;
  if (v.is_number_unsigned()) {
    uint64_t u = v.get<uint64_t>();
    ok = u <= uint64_t(INT64_MAX) && int64_t(u) >= lo && int64_t(u) <= hi;
    value = ok ? int64_t(u) : 0;
  } else if (v.is_number_integer()) {
    value = v.get<int64_t>();
    ok = value >= lo && value <= hi;
  }
  if (!ok) fail(path, "must be an integer " + range + ", " + found(v));
  return value;
}

std::string nonempty_string(const json& v, const std::string& path) {
  if (!v.is_string() || v.get<std::string>().empty()) fail(path, "must be a non-empty string, " + found(v));
  return v.get<std::string>();
}

std::string one_of(const json& v, const std::string& path, const std::vector<std::string>& options) {
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    if (std::find(options.begin(), options.end(), s) != options.end()) return s;
  }
  fail(path, "must be one of " + join(options) + ", " + found(v));
}

bool is_auto(const json& v) { return v.is_string() && v.get<std::string>() == "auto"; }

// N finite numbers, each inside [lo, hi].
template <size_t N>
std::array<double, N> numbers(const json& v, const std::string& path, double lo = -HUGE_VAL,
                              double hi = HUGE_VAL, const std::string& what = "") {
  std::string expect = "must be a list of " + std::to_string(N) + " " + (what.empty() ? "finite numbers" : what);
  if (!v.is_array() || v.size() != N) fail(path, expect + ", " + found(v));
  std::array<double, N> out{};
  for (size_t i = 0; i < N; ++i) {
    if (!v[i].is_number()) fail(path, expect + ", " + found(v));
    out[i] = v[i].get<double>();
    if (!std::isfinite(out[i]) || out[i] < lo || out[i] > hi) fail(path, expect + ", " + found(v));
  }
  return out;
}

std::array<double, 3> color3(const json& v, const std::string& path) {
  return numbers<3>(v, path, 0, 1, "numbers in [0, 1]");
}

// ---------------------------------------------------------------------------
// Paths: stored resolved against the scene's directory, written back relative.

bool is_builtin(const std::string& p) { return p.rfind("builtin:", 0) == 0; }

std::string resolve_path(const std::string& base_dir, const std::string& p) {
  if (is_builtin(p)) return p;  // e.g. builtin:demo names data, not a file
  fs::path q(p);
  if (q.is_absolute() || base_dir.empty()) return q.lexically_normal().string();
  return (fs::path(base_dir) / q).lexically_normal().string();
}

std::string relative_path(const std::string& base_dir, const std::string& p) {
  if (base_dir.empty() || p.empty() || is_builtin(p)) return p;
  // Two absolute paths that share nothing below the root ("/data/x" beside
  // "/work/scenes") read better absolute than as a run of "../".
  const fs::path pp(p), base = fs::path(base_dir).lexically_normal();
  if (pp.is_absolute() && base.is_absolute()) {
    auto a = pp.begin(), b = base.begin();
    if (a != pp.end()) ++a;
    if (b != base.end()) ++b;
    if (a == pp.end() || b == base.end() || b->empty() || *a != *b) return p;
  }
  std::string rel = fs::path(p).lexically_relative(fs::path(base_dir).lexically_normal()).string();
  if (!rel.empty() && resolve_path(base_dir, rel) == p) return rel;
  // Not expressible relative to base_dir (e.g. absolute vs relative): an
  // absolute path still resolves to itself.
  if (fs::path(p).is_absolute()) return p;
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec);
  return ec ? p : abs.lexically_normal().string();
}

std::string read_text(const std::string& file, const std::string& key_path, const std::string& what) {
  std::error_code ec;
  if (fs::is_directory(file, ec)) fail(key_path, "cannot read " + what + " '" + file + "': it is a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(key_path, "cannot open " + what + " '" + file + "' (" + std::strerror(errno) + ")");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) fail(key_path, "cannot read " + what + " '" + file + "'");
  return s.str();
}

// nlohmann's message minus its "[json.exception.parse_error.101] " prefix;
// it already says "parse error at line L, column C: ...".
std::string json_error_text(const json::exception& e) {
  std::string m = e.what();
  if (!m.empty() && m[0] == '[') {
    size_t close = m.find("] ");
    if (close != std::string::npos) m = m.substr(close + 2);
  }
  return m;
}

// ---------------------------------------------------------------------------
// Sections.

DataSource parse_data_source(const json& v, const std::string& path, const std::string& base_dir) {
  need_object(v, path);
  check_keys(v, path, {"grid", "solution", "format", "scalar", "gamma"});
  DataSource d;
  const json* grid = find(v, "grid");
  if (!grid) fail(child(path, "grid"), "required key is missing");
  d.grid = resolve_path(base_dir, nonempty_string(*grid, child(path, "grid")));
  if (const json* s = find(v, "solution")) d.solution = resolve_path(base_dir, nonempty_string(*s, child(path, "solution")));
  if (const json* f = find(v, "format")) d.format = nonempty_string(*f, child(path, "format"));
  if (const json* s = find(v, "scalar")) d.scalar = nonempty_string(*s, child(path, "scalar"));
  if (const json* g = find(v, "gamma")) {
    double x = 0;
    bool ok = g->is_number() && std::isfinite(x = g->get<double>()) && x > 1;
    d.gamma = number_where(*g, child(path, "gamma"), ok, "> 1");
  }
  return d;
}

std::array<int, 2> index_range(const json& v, const std::string& path) {
  const std::string expect = "must be [lo, hi], two integers with 0 <= lo <= hi, ";
  if (!v.is_array() || v.size() != 2) fail(path, expect + found(v));
  std::array<int, 2> r{};
  for (size_t i = 0; i < 2; ++i) {
    if (!v[i].is_number_integer()) fail(path, expect + found(v));
    bool ok = v[i].is_number_unsigned() ? v[i].get<uint64_t>() <= uint64_t(INT_MAX)
                                        : v[i].get<int64_t>() >= 0 && v[i].get<int64_t>() <= INT_MAX;
    if (!ok) fail(path, expect + found(v));
    r[i] = int(v[i].get<int64_t>());
  }
  if (r[0] > r[1]) fail(path, expect + found(v));
  return r;
}

WallSpec parse_wall(const json& v, const std::string& path) {
  need_object(v, path);
  check_keys(v, path, {"block", "surface", "i", "j", "k", "color"});
  WallSpec w;
  if (const json* b = find(v, "block")) w.block = int(integer_in(*b, child(path, "block"), 0, INT_MAX, ">= 0"));
  const json* s = find(v, "surface");
  if (!s) fail(child(path, "surface"), "required key is missing");
  w.surface = one_of(*s, child(path, "surface"), {"imin", "imax", "jmin", "jmax", "kmin", "kmax"});
  if (const json* r = find(v, "i")) w.has_i = true, w.i = index_range(*r, child(path, "i"));
  if (const json* r = find(v, "j")) w.has_j = true, w.j = index_range(*r, child(path, "j"));
  if (const json* r = find(v, "k")) w.has_k = true, w.k = index_range(*r, child(path, "k"));
  if (const json* c = find(v, "color")) w.color = color3(*c, child(path, "color"));
  return w;
}

GeometrySpec parse_geometry(const json& v, const std::string& path, const std::string& base_dir) {
  need_object(v, path);
  check_keys(v, path, {"file", "color", "scale", "rotate", "translate"});
  GeometrySpec g;
  const json* f = find(v, "file");
  if (!f) fail(child(path, "file"), "required key is missing");
  g.file = resolve_path(base_dir, nonempty_string(*f, child(path, "file")));
  if (const json* c = find(v, "color")) g.color = color3(*c, child(path, "color"));
  if (const json* s = find(v, "scale")) {
    const std::string sp = child(path, "scale");
    if (s->is_number()) {
      const double k = number_where(*s, sp, std::isfinite(s->get<double>()) && s->get<double>() != 0,
                                    "a non-zero number or [sx, sy, sz]");
      g.scale = {k, k, k};
    } else {
      g.scale = numbers<3>(*s, sp);
      if (g.scale[0] == 0 || g.scale[1] == 0 || g.scale[2] == 0) fail(sp, "must not be 0 along any axis, " + found(*s));
    }
  }
  if (const json* r = find(v, "rotate")) g.rotate = numbers<3>(*r, child(path, "rotate"));
  if (const json* t = find(v, "translate")) g.translate = numbers<3>(*t, child(path, "translate"));
  return g;
}

// Points [u, ...] with u in [0, 1], non-decreasing, every value in [0, 1].
template <size_t N>
std::vector<std::array<double, N>> tf_points(const json& v, const std::string& path, const std::string& shape) {
  if (!v.is_array() || v.empty()) fail(path, "must be a non-empty list of " + shape + " points, " + found(v));
  std::vector<std::array<double, N>> points;
  for (size_t i = 0; i < v.size(); ++i) {
    auto p = numbers<N>(v[i], child(path, i), 0, 1, "numbers in [0, 1] (" + shape + ")");
    if (!points.empty() && p[0] < points.back()[0]) {
      std::ostringstream m;
      m << "u = " << p[0] << " is less than the previous point's u = " << points.back()[0]
        << " (points must be in non-decreasing u)";
      fail(child(path, i), m.str());
    }
    points.push_back(p);
  }
  return points;
}

// A ParaView colormap preset: a list of objects (or one object) with "Name"
// and "RGBPoints" [x, r, g, b, ...]; x is mapped over its own min..max to u.
void read_paraview_preset(TransferFunctionSpec& tf, const json& v, const std::string& path,
                          const std::string& base_dir) {
  check_keys(v, path, {"paraview", "name"});
  const json* file = find(v, "paraview");
  const std::string file_path = child(path, "paraview"), name_path = child(path, "name");
  if (!file) fail(file_path, "required key is missing");
  tf.paraview_file = resolve_path(base_dir, nonempty_string(*file, file_path));
  std::string wanted;
  const json* name = find(v, "name");
  if (name) wanted = nonempty_string(*name, name_path);

  const std::string& f = tf.paraview_file;
  json doc;
  try {
    doc = json::parse(read_text(f, file_path, "ParaView preset"));
  } catch (const json::exception& e) {
    fail(file_path, "'" + f + "': invalid JSON: " + json_error_text(e));
  }
  std::vector<const json*> presets;
  if (doc.is_object()) presets.push_back(&doc);
  else if (doc.is_array())
    for (const auto& p : doc)
      if (p.is_object()) presets.push_back(&p);
  std::vector<std::string> names;
  const json* chosen = nullptr;
  for (const json* p : presets) {
    const json* n = find(*p, "Name");
    std::string pname = n && n->is_string() ? n->get<std::string>() : "";
    if (!find(*p, "RGBPoints")) continue;
    names.push_back(pname.empty() ? "(unnamed)" : pname);
    if (name ? pname == wanted : !chosen) chosen = p;
  }
  if (names.empty()) fail(file_path, "'" + f + "' holds no preset with RGBPoints");
  if (!name && names.size() > 1)
    fail(name_path, "required: '" + f + "' holds " + std::to_string(names.size()) + " presets (" +
                        join(std::vector<std::string>(names.begin(), names.begin() + std::min<size_t>(names.size(), 8))) +
                        (names.size() > 8 ? ", ..." : "") + ")");
  if (!chosen) {
    std::string list = join(std::vector<std::string>(names.begin(), names.begin() + std::min<size_t>(names.size(), 8)));
    fail(name_path, "no preset named '" + wanted + "' in '" + f + "' (it has: " + list + (names.size() > 8 ? ", ..." : "") + ")");
  }
  const json* n = find(*chosen, "Name");
  tf.paraview_name = n && n->is_string() ? n->get<std::string>() : "";
  const json& pts = (*chosen)["RGBPoints"];
  const std::string where = "'" + f + "': preset '" + tf.paraview_name + "': RGBPoints ";
  if (!pts.is_array() || pts.empty() || pts.size() % 4 != 0)
    fail(file_path, where + "must be a non-empty list of x, r, g, b numbers (4 per point)");
  std::vector<double> x(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].is_number() || !std::isfinite(pts[i].get<double>()))
      fail(file_path, where + "entry " + std::to_string(i) + " is not a finite number");
    x[i] = pts[i].get<double>();
  }
  const size_t count = x.size() / 4;
  const double x0 = x[0], x1 = x[4 * (count - 1)];
  tf.color.clear();
  for (size_t p = 0; p < count; ++p) {
    if (p > 0 && x[4 * p] < x[4 * (p - 1)])
      fail(file_path, where + "point " + std::to_string(p) + " has x below the previous point's");
    double u = x1 > x0 ? (x[4 * p] - x0) / (x1 - x0) : 0.0;
    // Presets occasionally carry 1.0000001 and the like; clamp rather than reject foreign data.
    auto c = [](double c) { return std::min(1.0, std::max(0.0, c)); };
    tf.color.push_back({u, c(x[4 * p + 1]), c(x[4 * p + 2]), c(x[4 * p + 3])});
  }
}

// A colour map shipped inside gridlight, by name (io/colormap_presets).
void read_named_preset(TransferFunctionSpec& tf, const json& v, const std::string& path) {
  check_keys(v, path, {"preset"});
  const std::string key = child(path, "preset");
  const std::string name = nonempty_string(v["preset"], key);
  const ColormapPreset* p = find_colormap_preset(name);
  if (!p) {
    std::vector<std::string> names;
    for (const ColormapPreset& c : colormap_presets()) names.push_back(c.name);
    fail(key, "no colour map named '" + name + "' (gridlight has: " + join(names) + ")");
  }
  tf.preset = p->name;
  tf.color = p->points;
}

CameraSpec parse_camera(const json& v, const std::string& path) {
  need_object(v, path);
  check_keys(v, path, {"projection", "position", "focal_point", "view_up", "parallel_scale", "view_angle"});
  CameraSpec c;
  if (const json* p = find(v, "projection"))
    c.perspective = one_of(*p, child(path, "projection"), {"orthographic", "perspective"}) == "perspective";
  const json* pos = find(v, "position");
  const json* focal = find(v, "focal_point");
  if (pos) c.has_position = true, c.position = numbers<3>(*pos, child(path, "position"));
  if (focal) c.has_focal_point = true, c.focal_point = numbers<3>(*focal, child(path, "focal_point"));
  if (pos && !focal)
    fail(child(path, "focal_point"), "required key is missing: camera.position is given, so camera.focal_point "
                                     "must be too (give both, or neither for the automatic camera)");
  if (focal && !pos)
    fail(child(path, "position"), "required key is missing: camera.focal_point is given, so camera.position "
                                  "must be too (give both, or neither for the automatic camera)");
  if (const json* up = find(v, "view_up")) c.view_up = numbers<3>(*up, child(path, "view_up"));
  std::array<double, 3> dir{0, 0, 1};  // the automatic camera looks along -z
  if (c.has_position) {
    for (int i = 0; i < 3; ++i) dir[i] = c.position[i] - c.focal_point[i];
    if (dir[0] == 0 && dir[1] == 0 && dir[2] == 0)
      fail(child(path, "focal_point"), "must differ from camera.position");
  }
  const auto& up = c.view_up;
  double up_len = std::sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
  if (up_len == 0) fail(child(path, "view_up"), "must not be the zero vector");
  double dir_len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
  double cx = up[1] * dir[2] - up[2] * dir[1], cy = up[2] * dir[0] - up[0] * dir[2],
         cz = up[0] * dir[1] - up[1] * dir[0];
  // sin(angle) below 1e-6 leaves u = normalize(view_up x w) meaningless.
  if (!(std::sqrt(cx * cx + cy * cy + cz * cz) > 1e-6 * up_len * dir_len))
    fail(child(path, "view_up"), c.has_position ? "must not be parallel to the view direction"
                                                : "must not be parallel to the view direction (0, 0, -1) of the "
                                                  "automatic camera");
  if (const json* s = find(v, "parallel_scale")) {
    if (!is_auto(*s)) {
      double x = 0;
      bool ok = s->is_number() && std::isfinite(x = s->get<double>()) && x > 0;
      if (!ok) fail(child(path, "parallel_scale"), "must be \"auto\" or a number > 0, " + found(*s));
      c.parallel_scale_auto = false, c.parallel_scale = x;
    }
  }
  if (const json* a = find(v, "view_angle"))
    c.view_angle = number_in(*a, child(path, "view_angle"), 0, 180, true, true, "in (0, 180)");
  return c;
}

ImageSpec parse_image(const json& v, const std::string& path) {
  need_object(v, path);
  check_keys(v, path, {"width", "height", "background", "samples_per_pixel"});
  ImageSpec im;
  if (const json* w = find(v, "width")) im.width = int(integer_in(*w, child(path, "width"), 1, 65536, "in [1, 65536]"));
  if (const json* h = find(v, "height")) im.height = int(integer_in(*h, child(path, "height"), 1, 65536, "in [1, 65536]"));
  const int64_t pixels = int64_t(im.width) * im.height, limit = int64_t(1) << 28;
  if (pixels > limit)
    fail(path, "width x height = " + std::to_string(im.width) + " x " + std::to_string(im.height) + " = " +
                   std::to_string(pixels) + " pixels exceeds the limit of 2^28 = " + std::to_string(limit));
  if (const json* b = find(v, "background")) im.background = numbers<3>(*b, child(path, "background"));
  if (const json* s = find(v, "samples_per_pixel")) {
    const std::string sp = child(path, "samples_per_pixel"), range = "that is a perfect square in [1, 64] (1, 4, 9, 16, 25, 36, 49, 64)";
    int64_t n = integer_in(*s, sp, 1, 64, range);
    int64_t r = int64_t(std::lround(std::sqrt(double(n))));
    if (r * r != n) fail(sp, "must be an integer " + range + ", " + found(*s));
    im.samples_per_pixel = int(n);
  }
  return im;
}

RenderSpec parse_render(const json& v, const std::string& path) {
  need_object(v, path);
  check_keys(v, path, {"optical_model", "termination", "tile", "precision"});
  RenderSpec r;
  if (const json* m = find(v, "optical_model")) r.optical_model = one_of(*m, child(path, "optical_model"), {"preintegrated", "averaged", "exact"});
  if (const json* t = find(v, "termination"))
    r.termination = number_in(*t, child(path, "termination"), 0, 1, true, false, "in (0, 1]");
  if (const json* t = find(v, "tile")) r.tile = int(integer_in(*t, child(path, "tile"), 1, 256, "in [1, 256]"));
  if (const json* p = find(v, "precision")) r.precision = one_of(*p, child(path, "precision"), {"float", "double"});
  return r;
}

template <typename T, typename F>
std::vector<T> parse_list(const json& v, const std::string& path, F parse_one) {
  if (!v.is_array()) fail(path, "must be a list of objects, " + found(v));
  std::vector<T> out;
  for (size_t i = 0; i < v.size(); ++i) out.push_back(parse_one(v[i], child(path, i)));
  return out;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.size() <= 9 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

std::string resolve_scene_path(const std::string& base_dir, const std::string& p) { return resolve_path(base_dir, p); }

// ---------------------------------------------------------------------------

TransferFunctionSpec parse_transfer_function(const json& v, const std::string& path, const std::string& base_dir) {
  need_object(v, path);
  check_keys(v, path, {"range", "color", "opacity", "unit_distance"});
  TransferFunctionSpec tf;
  if (const json* r = find(v, "range")) {
    if (!is_auto(*r)) {
      const std::string expect = "must be \"auto\" or [min, max], two finite numbers with min <= max, ";
      if (!r->is_array() || r->size() != 2 || !(*r)[0].is_number() || !(*r)[1].is_number())
        fail(child(path, "range"), expect + found(*r));
      double lo = (*r)[0].get<double>(), hi = (*r)[1].get<double>();
      if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) fail(child(path, "range"), expect + found(*r));
      tf.range_auto = false, tf.range = {lo, hi};
    }
  }
  if (const json* c = find(v, "color")) {
    if (c->is_object() && c->contains("preset")) read_named_preset(tf, *c, child(path, "color"));
    else if (c->is_object()) read_paraview_preset(tf, *c, child(path, "color"), base_dir);
    else if (c->is_array()) tf.color = tf_points<4>(*c, child(path, "color"), "[u, r, g, b]");
    else
      fail(child(path, "color"), "must be a list of [u, r, g, b] points, {\"preset\": name} or {\"paraview\": file, "
                                 "\"name\": preset}, " + found(*c));
  }
  if (const json* o = find(v, "opacity")) tf.opacity = tf_points<2>(*o, child(path, "opacity"), "[u, a]");
  if (const json* u = find(v, "unit_distance")) {
    if (!is_auto(*u)) {
      double x = 0;
      bool ok = u->is_number() && std::isfinite(x = u->get<double>()) && x > 0;
      if (!ok) fail(child(path, "unit_distance"), "must be \"auto\" or a number > 0, " + found(*u));
      tf.unit_distance_auto = false, tf.unit_distance = x;
    }
  }
  return tf;
}

Scene parse_scene(const json& doc, const std::string& base_dir) {
  if (!doc.is_object()) fail("scene", "must be a JSON object, " + found(doc));
  check_keys(doc, "", {"data", "walls", "geometry", "transfer_function", "camera", "image", "render"});
  Scene s;
  s.base_dir = base_dir;
  const json* data = find(doc, "data");
  if (!data) fail("data", "required key is missing");
  if (data->is_object()) {
    s.data.push_back(parse_data_source(*data, "data", base_dir));
  } else if (data->is_array()) {
    if (data->empty()) fail("data", "must not be an empty list");
    s.data_is_list = true;
    for (size_t i = 0; i < data->size(); ++i) s.data.push_back(parse_data_source((*data)[i], child("data", i), base_dir));
  } else {
    fail("data", "must be an object or a list of objects, " + found(*data));
  }
  if (const json* w = find(doc, "walls")) s.walls = parse_list<WallSpec>(*w, "walls", parse_wall);
  if (const json* g = find(doc, "geometry"))
    s.geometry = parse_list<GeometrySpec>(*g, "geometry", [&](const json& v, const std::string& p) {
      return parse_geometry(v, p, base_dir);
    });
  if (const json* tf = find(doc, "transfer_function")) s.transfer_function = parse_transfer_function(*tf, "transfer_function", base_dir);
  if (const json* c = find(doc, "camera")) s.camera = parse_camera(*c, "camera");
  else s.camera = parse_camera(json::object(), "camera");
  if (const json* im = find(doc, "image")) s.image = parse_image(*im, "image");
  if (const json* r = find(doc, "render")) s.render = parse_render(*r, "render");
  return s;
}

void apply_override(json& doc, const std::string& assignment) {
  auto bad = [&](const std::string& problem) { throw InputError("override '" + assignment + "': " + problem); };
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos) bad("expected key.path=value");
  std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  const auto space = [](char c) { return c == ' ' || c == '\t'; };
  while (!key.empty() && space(key.back())) key.pop_back();
  key.erase(key.begin(), std::find_if_not(key.begin(), key.end(), space));
  if (key.empty()) bad("empty key path");

  std::vector<std::string> parts;
  for (size_t start = 0;;) {
    size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (parts.back().empty()) bad("empty component in key path '" + key + "'");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }

  json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) value = text;  // not JSON: a plain string
  // Scenes are JSON: every string in them is UTF-8 (a value that is not
  // would make the scene impossible to write back, e.g. with --write-scene).
  try {
    (void)value.dump();
  } catch (const json::type_error&) {
    // Named with its bytes escaped (the message itself stays UTF-8).
    std::string shown;
    for (char ch : key + "=" + text) {
      const unsigned char u = static_cast<unsigned char>(ch);
      if (u >= 0x20 && u < 0x7f) {
        shown += ch;
      } else {
        char hex[8];
        std::snprintf(hex, sizeof hex, "\\x%02x", unsigned(u));
        shown += hex;
      }
    }
    throw InputError("override '" + shown + "': the value is not valid UTF-8 text");
  }

  if (doc.is_null()) doc = json::object();
  json* cur = &doc;
  std::string at;
  for (size_t n = 0; n < parts.size(); ++n) {
    const std::string& c = parts[n];
    if (cur->is_array()) {
      if (!is_index(c)) bad("'" + at + "' is a list: expected a numeric index, found '" + c + "'");
      size_t index = std::stoul(c);
      if (index > cur->size())
        bad("index " + c + " is out of range: '" + at + "' has " + std::to_string(cur->size()) + " entries");
      if (index == cur->size()) cur->push_back(nullptr);
      cur = &(*cur)[index];
    } else if (cur->is_object()) {
      // No scene object has numeric keys: "data.0.grid" on a single data object is a mistake.
      if (is_index(c) && !cur->contains(c))
        bad("'" + (at.empty() ? std::string("(scene)") : at) + "' is an object, not a list: cannot take index " + c);
      cur = &(*cur)[c];
    } else {
      bad("'" + at + "' is " + cur->type_name() + " " + cur->dump(-1, ' ', false, json::error_handler_t::replace) +
          ", not an object or list");
    }
    at = child(at, c);
    if (n + 1 < parts.size() && cur->is_null()) *cur = is_index(parts[n + 1]) ? json::array() : json::object();
  }
  *cur = value;
}

Scene parse_scene_text(const std::string& text, const std::string& base_dir, const std::string& name,
                       const std::vector<std::string>& overrides) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(name + ": invalid JSON: " + json_error_text(e));
  }
  try {
    for (const auto& o : overrides) apply_override(doc, o);
    return parse_scene(doc, base_dir);
  } catch (const InputError& e) {
    throw InputError(name + ": " + e.what());
  }
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path + ": cannot read scene file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open scene file (" + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read scene file");
  return parse_scene_text(text.str(), fs::path(path).parent_path().string(), path, overrides);
}

Scene builtin_demo_scene(const std::vector<std::string>& overrides) {
  json j = demo_scene_json(kBuiltinDemo, "");
  j["data"].erase("solution");
  for (auto& o : overrides) apply_override(j, o);
  return parse_scene(j, "");
}

TransferFunctionSpec load_transfer_function_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open transfer-function file");
  std::ostringstream text;
  text << in.rdbuf();
  json j;
  try {
    j = json::parse(text.str());
  } catch (const json::exception& e) {
    throw InputError(path + ": invalid JSON: " + json_error_text(e));
  }
  if (j.is_object() && j.contains("transfer_function")) j = j["transfer_function"];
  try {
    return parse_transfer_function(j, "transfer_function", fs::path(path).parent_path().string());
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

std::vector<std::string> colormap_names() {
  std::vector<std::string> names;
  for (const ColormapPreset& c : colormap_presets()) names.push_back(c.name);
  return names;
}

Scene apply_overrides(const Scene& scene, const std::vector<std::string>& overrides) {
  if (overrides.empty()) return scene;
  json doc = scene_to_json(scene);
  for (const auto& o : overrides) apply_override(doc, o);
  return parse_scene(doc, scene.base_dir);
}

std::string scene_to_json_text(const Scene& scene) {
  try {
    return scene_to_json(scene).dump(2) + "\n";
  } catch (const json::type_error& e) {
    // A path from the command line (the quick path) that is not UTF-8.
    throw InputError(std::string("cannot write the scene as JSON: a path or name in it is not valid UTF-8 (") +
                     e.what() + ")");
  }
}

json scene_to_json(const Scene& s) {
  json out = json::object();
  const std::string& base = s.base_dir;

  json data = json::array();
  for (const auto& d : s.data) {
    json j = {{"grid", relative_path(base, d.grid)}, {"format", d.format}, {"gamma", d.gamma}};
    if (!d.solution.empty()) j["solution"] = relative_path(base, d.solution);
    if (!d.scalar.empty()) j["scalar"] = d.scalar;
    data.push_back(j);
  }
  out["data"] = (s.data_is_list || data.size() != 1) ? data : data[0];

  json walls = json::array();
  for (const auto& w : s.walls) {
    json j = {{"block", w.block}, {"surface", w.surface}, {"color", w.color}};
    if (w.has_i) j["i"] = w.i;
    if (w.has_j) j["j"] = w.j;
    if (w.has_k) j["k"] = w.k;
    walls.push_back(j);
  }
  out["walls"] = walls;

  json geometry = json::array();
  for (const auto& g : s.geometry)
    geometry.push_back({{"file", relative_path(base, g.file)},
                        {"color", g.color},
                        {"scale", g.scale},
                        {"rotate", g.rotate},
                        {"translate", g.translate}});
  out["geometry"] = geometry;

  const auto& tf = s.transfer_function;
  json jtf;
  jtf["range"] = tf.range_auto ? json("auto") : json(tf.range);
  if (!tf.preset.empty()) {
    jtf["color"] = {{"preset", tf.preset}};
  } else if (!tf.paraview_file.empty()) {
    jtf["color"] = {{"paraview", relative_path(base, tf.paraview_file)}};
    if (!tf.paraview_name.empty()) jtf["color"]["name"] = tf.paraview_name;
  } else {
    jtf["color"] = tf.color;
  }
  jtf["opacity"] = tf.opacity;
  jtf["unit_distance"] = tf.unit_distance_auto ? json("auto") : json(tf.unit_distance);
  out["transfer_function"] = jtf;

  const auto& c = s.camera;
  json jc = {{"projection", c.perspective ? "perspective" : "orthographic"},
             {"view_up", c.view_up},
             {"parallel_scale", c.parallel_scale_auto ? json("auto") : json(c.parallel_scale)},
             {"view_angle", c.view_angle}};
  if (c.has_position) jc["position"] = c.position;
  if (c.has_focal_point) jc["focal_point"] = c.focal_point;
  out["camera"] = jc;

  out["image"] = {{"width", s.image.width},
                  {"height", s.image.height},
                  {"background", s.image.background},
                  {"samples_per_pixel", s.image.samples_per_pixel}};
  out["render"] = {{"optical_model", s.render.optical_model},
                   {"termination", s.render.termination},
                   {"tile", s.render.tile},
                   {"precision", s.render.precision}};
  return out;
}

Scene with_base_dir(Scene s, const std::string& dir) {
  auto absolute = [](std::string& p) {
    if (p.empty() || is_builtin(p)) return;
    std::error_code ec;
    fs::path a = fs::absolute(p, ec);
    if (!ec) p = a.lexically_normal().string();
  };
  for (DataSource& d : s.data) {
    absolute(d.grid);
    absolute(d.solution);
  }
  for (GeometrySpec& g : s.geometry) absolute(g.file);
  absolute(s.transfer_function.paraview_file);
  std::error_code ec;
  fs::path b = fs::absolute(dir.empty() ? "." : dir, ec);
  s.base_dir = ec ? dir : b.lexically_normal().string();
  return s;
}

}  // namespace gridlight
