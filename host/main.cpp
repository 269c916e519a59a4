// gridlight: the command-line front end. Only this file decides exit codes.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "host/grid_setup.h"
#include "host/renderer.h"
#include "host/scene_data.h"
#include "io/demo_dataset.h"
#include "io/error.h"
#include "io/image_io.h"
#include "io/plot3d_reader.h"
#include "io/scalars.h"
#include "io/scene.h"

using namespace gridlight;

namespace {

// Exit codes.
constexpr int kOk = 0;
constexpr int kInputError = 1;   // a file, scene key or value is wrong
constexpr int kUsageError = 2;   // the command line is wrong
constexpr int kDeviceError = 3;  // no usable OpenCL device, kernel build failure, out of memory
constexpr int kInternalError = 4;

const char* kMainHelp =
    "gridlight - direct volume rendering of curvilinear and multi-block grids\n"
    "\n"
    "usage: gridlight COMMAND [options]\n"
    "\n"
    "commands:\n"
    "  render SCENE -o OUT.exr   render a scene file (or the word 'demo') to OpenEXR/PNG\n"
    "  info GRID [SOLUTION]      describe a Plot3D grid and its solution (or 'demo')\n"
    "  devices                   list OpenCL devices\n"
    "  demo --write DIR          write the built-in demo dataset as Plot3D plus a scene\n"
    "  bench SCENE [--repeat N]  time N frames after a warm-up: median per phase, peak memory\n"
    "\n"
    "Run 'gridlight COMMAND --help' for a command's options.\n"
    "Exit codes: 0 success, 1 bad input (file, scene key or value), 2 bad command line,\n"
    "            3 OpenCL device problem (none, build failure, out of memory), 4 internal error.\n"
    "Environment: GRIDLIGHT_DEVICE=N picks the OpenCL device when --device is not given.\n";

const char* kRenderHelp =
    "usage: gridlight render SCENE -o OUT.exr [options]\n"
    "\n"
    "Renders SCENE (a JSON scene file, see SPEC.md section 3; 'demo' for the built-in demo).\n"
    "  -o, --output FILE     OpenEXR image (RGBA float32, premultiplied; adds Z and N with --aux)\n"
    "  --png FILE            also write a PNG composited over the scene's background\n"
    "  --set KEY.PATH=VALUE  override a scene key (repeatable), e.g. --set camera.parallel_scale=3\n"
    "  --tf FILE             a transfer_function object (repeatable): render the view once, keep the\n"
    "                        intersection lists, and re-composite one image per FILE; %d in -o/--png\n"
    "                        becomes the FILE's index (0, 1, ...)\n"
    "  --aux                 write the Z and N channels into the EXR\n"
    "  --stats               print the SPEC 8 statistics to stdout\n"
    "  --stats-json FILE     write the statistics as JSON\n"
    "  --write-scene FILE    write the effective scene (defaults filled in) as JSON\n"
    "  --device N            OpenCL device number (see 'gridlight devices')\n"
    "  -q, --quiet           no progress or warnings on stderr\n";

const char* kInfoHelp =
    "usage: gridlight info GRID [SOLUTION] [--format FORMAT] [--device N]\n"
    "\n"
    "Prints blocks, dimensions, node/cell/face counts (internal, external), iblank counts,\n"
    "the bounding box and the min/max of every scalar. GRID may be 'demo'.\n"
    "FORMAT is 'auto' or tokens like 'fortran,big,float32,multi,iblank' (see README).\n";

const char* kDevicesHelp = "usage: gridlight devices\n\nLists every OpenCL device with its number for --device.\n";

const char* kDemoHelp =
    "usage: gridlight demo --write DIR\n"
    "\n"
    "Writes the built-in demo (a warped O-grid around a cylinder plus a background block\n"
    "with a blanked hole, and a potential-flow Q solution) as DIR/demo.xyz, DIR/demo.q and\n"
    "the scene DIR/demo.json that renders it.\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Writes text to a temporary file beside `path`, then renames it: a failed
// write leaves nothing behind and names the file.
void write_text_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp-" + std::to_string(getpid());
  {
    std::ofstream out(tmp);
    out << text;
    out.close();
    if (!out) {
      std::remove(tmp.c_str());
      const std::string dir = std::filesystem::path(path).parent_path().string();
      throw InputError(path + ": cannot write" +
                       (!dir.empty() && !std::filesystem::is_directory(dir) ? ": directory '" + dir + "' does not exist"
                                                                            : std::string()));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot write: " + ec.message());
  }
}

// A scene file, or the word "demo" for the built-in demo scene.
Scene load_scene_or_demo(const std::string& path, const std::vector<std::string>& sets) {
  if (path != "demo") return load_scene(path, sets);
  nlohmann::json j = demo_scene_json(kBuiltinDemo, "");
  j["data"].erase("solution");
  for (auto& s : sets) apply_override(j, s);
  return parse_scene(j, "");
}

bool has_help(const std::vector<std::string>& args) {
  for (auto& a : args)
    if (a == "-h" || a == "--help") return true;
  return false;
}

std::string need_value(const std::vector<std::string>& args, size_t& i) {
  if (i + 1 >= args.size()) throw UsageError(args[i] + " needs a value");
  return args[++i];
}

int parse_device(const std::string& s) {
  char* end = nullptr;
  long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || v < 0 || v > 1000) throw UsageError("--device: expected a device number, found '" + s + "'");
  return int(v);
}

std::string human_bytes(uint64_t b) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << double(b) / (1024.0 * 1024.0) << " MiB";
  return s.str();
}

int cmd_devices(const std::vector<std::string>& args) {
  if (has_help(args)) {
    std::cout << kDevicesHelp;
    return kOk;
  }
  if (!args.empty()) throw UsageError("devices takes no arguments");
  auto devices = list_devices();
  if (devices.empty()) throw DeviceError("no OpenCL device found: install an OpenCL driver (on Debian: apt-get install pocl-opencl-icd)");
  for (auto& d : devices) {
    std::cout << d.index << ": " << d.name << "\n"
              << "   vendor " << d.vendor << ", platform " << d.platform << ", " << d.type << "\n"
              << "   " << d.compute_units << " compute units, " << human_bytes(d.global_mem) << " global ("
              << human_bytes(d.max_alloc) << " per buffer), " << d.local_mem / 1024 << " KiB local, "
              << "fp64 " << (d.fp64 ? "yes" : "no") << "\n"
              << "   " << d.version << ", driver " << d.driver << "\n";
  }
  return kOk;
}

int cmd_info(const std::vector<std::string>& args) {
  if (has_help(args)) {
    std::cout << kInfoHelp;
    return kOk;
  }
  std::vector<std::string> pos;
  std::string format = "auto";
  int device = -1;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--format") format = need_value(args, i);
    else if (args[i] == "--device") device = parse_device(need_value(args, i));
    else if (!args[i].empty() && args[i][0] == '-') throw UsageError("info: unknown option " + args[i]);
    else pos.push_back(args[i]);
  }
  if (pos.empty() || pos.size() > 2) throw UsageError("info needs GRID [SOLUTION]");
  Plot3DFormatHint hint = Plot3DFormatHint::parse(format);
  StructuredGrid grid;
  Solution solution;
  bool has_solution = false;
  if (pos[0] == "demo") {
    DemoDataset d = make_demo_dataset();
    grid = std::move(d.grid);
    solution = std::move(d.solution);
    has_solution = true;
    std::cout << "grid: built-in demo\n";
  } else {
    Plot3DReadResult r = read_plot3d_grid(pos[0], hint);
    for (auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
    grid = std::move(r.grid);
    std::cout << "grid: " << pos[0] << " (" << r.layout.describe() << ")\n";
    if (pos.size() == 2) {
      SolutionReadResult q = read_plot3d_solution(pos[1], grid, hint);
      for (auto& w : q.warnings) std::cerr << "warning: " << w << "\n";
      solution = std::move(q.solution);
      has_solution = true;
      std::cout << "solution: " << pos[1] << " (" << q.layout.describe() << ")\n";
    }
  }
  // Faces come from the device's grid-setup kernel.
  std::vector<GlFace> faces;
  std::string face_note;
  try {
    ClRuntime rt(device);
    DeviceGrid dg = setup_faces(rt, grid);
    faces = dg.faces.download(rt, "face list");
  } catch (const DeviceError& e) {
    face_note = std::string("unavailable (") + e.what() + ")";
  }
  std::vector<GlBlock> descs = describe_blocks(grid);
  std::cout << "blocks: " << grid.blocks.size() << "\n";
  uint64_t tot_nodes = 0, tot_cells = 0;
  FaceCounts tot_faces;
  for (size_t b = 0; b < grid.blocks.size(); ++b) {
    const StructuredBlock& blk = grid.blocks[b];
    const uint64_t nodes = uint64_t(blk.node_count());
    const uint64_t cells = uint64_t(blk.ni - 1) * uint64_t(blk.nj - 1) * uint64_t(blk.nk - 1);
    tot_nodes += nodes;
    tot_cells += cells;
    std::cout << "block " << b << ": " << blk.ni << "x" << blk.nj << "x" << blk.nk << ", " << nodes << " nodes, "
              << cells << " cells";
    if (!faces.empty()) {
      const size_t first = descs[b].face_offset, n = size_t(face_slot_count(blk));
      FaceCounts c = count_faces(std::vector<GlFace>(faces.begin() + long(first), faces.begin() + long(first + n)));
      tot_faces.internal += c.internal;
      tot_faces.external += c.external;
      std::cout << ", " << c.existing() << " faces (" << c.internal << " internal, " << c.external << " external)";
    }
    std::cout << "\n";
    if (blk.iblank.empty()) {
      std::cout << "  iblank: none (every node live)\n";
    } else {
      std::map<int32_t, uint64_t> counts;
      for (int32_t v : blk.iblank) counts[v]++;
      std::cout << "  iblank:";
      for (auto& [v, n] : counts)
        std::cout << " " << v << (v == 0 ? " (blanked)" : v < 0 ? " (fringe, live)" : "") << " on " << n << " nodes;";
      std::cout << (counts.count(0) ? "" : " none blanked") << "\n";
    }
  }
  std::cout << "total: " << tot_nodes << " nodes, " << tot_cells << " cells, ";
  if (faces.empty()) std::cout << "faces " << face_note << "\n";
  else
    std::cout << tot_faces.internal + tot_faces.external << " faces (" << tot_faces.internal << " internal, "
              << tot_faces.external << " external)\n";
  const double inf = std::numeric_limits<double>::infinity();
  double box[6] = {inf, inf, inf, -inf, -inf, -inf};
  for (auto& blk : grid.blocks)
    for (size_t n = 0; n < blk.x.size(); ++n) {
      const double p[3] = {blk.x[n], blk.y[n], blk.z[n]};
      for (int a = 0; a < 3; ++a) {
        box[a] = std::min(box[a], p[a]);
        box[a + 3] = std::max(box[a + 3], p[a]);
      }
    }
  std::cout << std::setprecision(6) << "bounding box: x [" << box[0] << ", " << box[3] << "], y [" << box[1] << ", "
            << box[4] << "], z [" << box[2] << ", " << box[5] << "]\n";
  if (has_solution) {
    for (const std::string& name : scalar_names(solution)) {
      double lo = inf, hi = -inf;
      for (size_t b = 0; b < grid.blocks.size(); ++b) {
        std::vector<double> s = derive_scalar(solution, b, name);
        for (size_t n = 0; n < s.size(); ++n) {
          if (!grid.blocks[b].live(int64_t(n))) continue;
          lo = std::min(lo, s[n]);
          hi = std::max(hi, s[n]);
        }
      }
      std::cout << "scalar " << name << ": min " << lo << ", max " << hi << " (live nodes)\n";
    }
  }
  return kOk;
}

const char* kBenchHelp =
    "usage: gridlight bench SCENE [--repeat N] [--set KEY.PATH=VALUE ...] [--device N] [--json FILE]\n"
    "\n"
    "Sets the grid up once, renders one warm-up frame, then N frames (default 7), and prints\n"
    "the median time of each phase, the whole frame, a transfer-function-only re-composite\n"
    "(two-phase mode) and the process's peak resident memory.\n";

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

long peak_rss_kib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  return -1;
}

int cmd_bench(const std::vector<std::string>& args) {
  if (has_help(args)) {
    std::cout << kBenchHelp;
    return kOk;
  }
  std::string scene_path, json_out;
  std::vector<std::string> sets;
  int repeat = 7, device = -1;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--repeat") repeat = std::max(1, std::atoi(need_value(args, i).c_str()));
    else if (a == "--set") sets.push_back(need_value(args, i));
    else if (a == "--device") device = parse_device(need_value(args, i));
    else if (a == "--json") json_out = need_value(args, i);
    else if (!a.empty() && a[0] == '-') throw UsageError("bench: unknown option " + a);
    else scene_path = a;
  }
  if (scene_path.empty()) throw UsageError("bench needs a SCENE file (or 'demo')");
  Scene scene = load_scene_or_demo(scene_path, sets);
  SceneData data = load_scene_data(scene);
  ClRuntime rt(device);
  Renderer renderer(rt, scene, data);
  RenderResult warm = renderer.render();
  std::map<std::string, std::vector<double>> times;
  for (int r = 0; r < repeat; ++r) {
    RenderResult res = renderer.render();
    const RenderStats& s = res.stats;
    times["transform"].push_back(s.t_transform);
    times["view_sort"].push_back(s.t_sort_count + s.t_sort_allocate + s.t_sort_fill);
    times["task_order"].push_back(s.t_task_order);
    times["render"].push_back(s.t_render);
    times["frame"].push_back(s.t_total);
  }
  // Two-phase: sample once keeping the lists, then time transfer-function-only
  // re-composites (same transfer function: the same work as any other).
  const long peak_frames_kib = peak_rss_kib();
  RenderResult kept = renderer.render_keep_lists();
  std::vector<double> tf_only;
  if (kept.stats.two_phase_note.find("kept") != std::string::npos) {
    renderer.recomposite(scene.transfer_function, scene.render.optical_model, scene.render.termination);
    for (int r = 0; r < repeat; ++r)
      tf_only.push_back(renderer.recomposite(scene.transfer_function, scene.render.optical_model,
                                             scene.render.termination).stats.t_total);
  }
  nlohmann::json j;
  j["scene"] = scene_path;
  j["two_phase"] = kept.stats.two_phase_note;
  j["two_phase_list_mib"] = double(kept.stats.two_phase_list_bytes) / (1024.0 * 1024.0);
  if (!tf_only.empty()) j["median_ms"]["tf_only"] = median(tf_only);
  j["overrides"] = sets;
  j["device"] = rt.info().name + " (" + rt.info().platform + ", " + rt.info().driver + ")";
  j["repeat"] = repeat;
  j["prepare_ms"] = warm.stats.t_prepare;
  for (auto& [k, v] : times) j["median_ms"][k] = median(v);
  j["peak_rss_mib"] = double(peak_frames_kib) / 1024.0;
  j["peak_rss_two_phase_mib"] = double(peak_rss_kib()) / 1024.0;
  j["image"] = std::to_string(scene.image.width) + "x" + std::to_string(scene.image.height);
  j["faces_in_image"] = warm.stats.faces_in_image;
  j["face_references"] = warm.stats.face_references;
  j["depth_complexity"] = warm.stats.depth_complexity;
  std::cout << j.dump(2) << "\n";
  if (!json_out.empty()) write_text_file(json_out, j.dump(2) + "\n");
  return kOk;
}

int cmd_demo(const std::vector<std::string>& args) {
  if (has_help(args)) {
    std::cout << kDemoHelp;
    return kOk;
  }
  std::string dir;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--write") dir = need_value(args, i);
    else throw UsageError("demo: unknown argument " + args[i]);
  }
  if (dir.empty()) throw UsageError("demo needs --write DIR");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create directory: " + ec.message());
  DemoDataset d = make_demo_dataset();
  const std::string xyz = dir + "/demo.xyz", q = dir + "/demo.q", scene = dir + "/demo.json";
  write_plot3d_grid(xyz, d.grid);
  write_plot3d_q(q, d.grid, d.solution);
  write_text_file(scene, demo_scene_json("demo.xyz", "demo.q").dump(2) + "\n");
  std::cout << xyz << "\n" << q << "\n" << scene << "\n";
  return kOk;
}

class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)) {}
  void operator()(double f) {
    if (!enabled_) return;
    int pct = int(f * 100);
    if (pct == last_) return;
    last_ = pct;
    std::fprintf(stderr, "\rrendering %3d%%", pct);
    if (pct >= 100) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  int last_ = -1;
};

// All of a render's files or none: when a later one fails, the earlier ones
// are removed again.
void write_outputs(RenderResult& r, const Scene& scene, const std::string& exr, const std::string& png, bool aux,
                   const std::string& stats_json = "") {
  if (!aux) {
    r.image.z.clear();
    r.image.n.clear();
  }
  std::vector<std::string> done;
  try {
    write_exr(exr, r.image);
    done.push_back(exr);
    if (!png.empty()) {
      write_png(png, r.image, scene.image.background);
      done.push_back(png);
    }
    if (!stats_json.empty()) write_text_file(stats_json, r.stats.to_json().dump(2) + "\n");
  } catch (...) {
    for (auto& f : done) std::remove(f.c_str());
    throw;
  }
}

// "out_%d.exr" with index i; a name without %d is used as is.
std::string indexed(const std::string& pattern, size_t i) {
  const size_t p = pattern.find("%d");
  if (p == std::string::npos) return pattern;
  return pattern.substr(0, p) + std::to_string(i) + pattern.substr(p + 2);
}

// One view, several transfer functions: sample once keeping the lists, then
// re-composite per transfer function (two-phase mode).
int render_transfer_functions(const Scene& scene, const SceneData& data, const std::vector<std::string>& tfs,
                              const std::string& out_exr, const std::string& out_png, bool aux, bool stats,
                              bool quiet, int device) {
  if (tfs.size() > 1 && (out_exr.find("%d") == std::string::npos ||
                         (!out_png.empty() && out_png.find("%d") == std::string::npos)))
    throw UsageError("several --tf files need %d in -o (and --png) to name one image each");
  std::vector<TransferFunctionSpec> specs;
  for (const std::string& f : tfs) {
    std::ifstream in(f);
    if (!in) throw InputError(f + ": cannot open transfer-function file");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::parse_error& e) {
      throw InputError(f + ": invalid JSON: " + e.what());
    }
    if (j.is_object() && j.contains("transfer_function")) j = j["transfer_function"];
    const std::string dir = std::filesystem::path(f).parent_path().string();
    try {
      specs.push_back(parse_transfer_function(j, "transfer_function", dir));
    } catch (const InputError& e) {
      throw InputError(f + ": " + e.what());
    }
  }
  ClRuntime rt(device);
  Renderer renderer(rt, scene, data);
  Progress progress(!quiet);
  RenderResult first = renderer.render_keep_lists([&](double f) { progress(f); });
  if (!quiet)
    for (auto& w : first.stats.warnings) std::cerr << "warning: " << w << "\n";
  if (!quiet && first.stats.two_phase_note.find("kept") == std::string::npos)
    std::cerr << "note: " << first.stats.two_phase_note << "\n";
  if (stats) std::cout << first.stats.to_text();
  for (size_t i = 0; i < specs.size(); ++i) {
    RenderResult r = renderer.recomposite(specs[i], scene.render.optical_model, scene.render.termination);
    if (stats)
      std::cout << "transfer function " << i << " (" << tfs[i] << "): re-composite " << r.stats.t_composite
                << " ms\n";
    const std::string exr = indexed(out_exr, i), png = out_png.empty() ? "" : indexed(out_png, i);
    write_outputs(r, scene, exr, png, aux);
    std::cout << exr << "\n";
    if (!png.empty()) std::cout << png << "\n";
  }
  return kOk;
}

int cmd_render(const std::vector<std::string>& args) {
  if (has_help(args)) {
    std::cout << kRenderHelp;
    return kOk;
  }
  std::string scene_path, out_exr, out_png, stats_json, write_scene;
  std::vector<std::string> sets, tfs;
  bool stats = false, quiet = false, aux = false;
  int device = -1;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-o" || a == "--output") out_exr = need_value(args, i);
    else if (a == "--png") out_png = need_value(args, i);
    else if (a == "--set") sets.push_back(need_value(args, i));
    else if (a == "--tf") tfs.push_back(need_value(args, i));
    else if (a == "--stats") stats = true;
    else if (a == "--stats-json") stats_json = need_value(args, i);
    else if (a == "--write-scene") write_scene = need_value(args, i);
    else if (a == "--aux") aux = true;
    else if (a == "--device") device = parse_device(need_value(args, i));
    else if (a == "-q" || a == "--quiet") quiet = true;
    else if (!a.empty() && a[0] == '-') throw UsageError("render: unknown option " + a);
    else if (scene_path.empty()) scene_path = a;
    else throw UsageError("render takes one SCENE, found a second: " + a);
  }
  if (scene_path.empty()) throw UsageError("render needs a SCENE file (or 'demo')");
  if (out_exr.empty()) throw UsageError("render needs -o OUT.exr");
  Scene scene = load_scene_or_demo(scene_path, sets);
  if (!write_scene.empty()) {
    const std::string dir = std::filesystem::path(write_scene).parent_path().string();
    write_text_file(write_scene, scene_to_json(with_base_dir(scene, dir)).dump(2) + "\n");
  }
  SceneData data = load_scene_data(scene);
  if (!quiet)
    for (auto& w : data.warnings) std::cerr << "warning: " << w << "\n";
  if (!tfs.empty()) return render_transfer_functions(scene, data, tfs, out_exr, out_png, aux, stats, quiet, device);
  ClRuntime rt(device);
  Progress progress(!quiet);
  RenderResult r = render_scene(rt, scene, data, [&](double f) { progress(f); });
  if (!quiet)
    for (auto& w : r.stats.warnings) std::cerr << "warning: " << w << "\n";
  write_outputs(r, scene, out_exr, out_png, aux, stats_json);
  if (stats) std::cout << r.stats.to_text();
  std::cout << out_exr << "\n";
  if (!out_png.empty()) std::cout << out_png << "\n";
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
    std::cout << kMainHelp;
    return args.empty() ? kUsageError : kOk;
  }
  const std::string cmd = args[0];
  args.erase(args.begin());
  try {
    if (cmd == "render") return cmd_render(args);
    if (cmd == "info") return cmd_info(args);
    if (cmd == "devices") return cmd_devices(args);
    if (cmd == "demo") return cmd_demo(args);
    if (cmd == "bench") return cmd_bench(args);
    if (cmd == "--version") {
      std::cout << "gridlight 0.1.0\n";
      return kOk;
    }
    throw UsageError("unknown command '" + cmd + "' (try gridlight --help)");
  } catch (const UsageError& e) {
    std::cerr << "gridlight: " << e.what() << "\n";
    return kUsageError;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kInputError;
  } catch (const DeviceError& e) {
    std::cerr << "device error: " << e.what() << "\n";
    return kDeviceError;
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of host memory\n";
    return kDeviceError;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return kInternalError;
  }
}
