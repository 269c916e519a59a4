// gridlight render SCENE -o OUT.exr: one image (or one per --tf file).
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli.h"
#include "gridlight/dataset.h"
#include "gridlight/error.h"
#include "gridlight/output.h"

namespace gridlight::cli {
namespace {

const char* kHelp =
    "usage: gridlight render SCENE -o OUT.exr|OUT.png [options]\n"
    "       gridlight render GRID [SOLUTION] [--scalar NAME] -o OUT.png [options]\n"
    "\n"
    "Renders SCENE (a JSON scene file, see docs/scene.md; 'demo' for the built-in demo), or,\n"
    "given data files instead, a scene made for them: the automatic camera and a transfer\n"
    "function spread over the scalar (printed on stdout; --write-scene saves it for editing).\n"
    "  -o, --output FILE     the image: OpenEXR (RGBA float32, premultiplied; adds Z and N with\n"
    "                        --aux), or a PNG alone when FILE ends in .png\n"
    "  --png FILE            also write a PNG composited over the scene's background\n"
    "  --scalar NAME         the scalar to render (data.scalar), e.g. density, mach, pressure\n"
    "  --colormap NAME       a colour map shipped with gridlight, e.g. Viridis (see docs/scene.md)\n"
    "  --format TOKENS       data files: data.format, e.g. fortran,big,iblank (see docs/formats.md)\n"
    "  --set KEY.PATH=VALUE  override a scene key (repeatable), e.g. --set camera.parallel_scale=3\n"
    "  --tf FILE             a transfer_function object (repeatable): render the view once, keep the\n"
    "                        intersection lists, and re-composite one image per FILE; %d in -o/--png\n"
    "                        becomes the FILE's index (0, 1, ...)\n"
    "  --aux                 write the Z and N channels into the EXR\n"
    "  --stats               print the SPEC 8 statistics to stdout\n"
    "  --stats-json FILE     write the statistics as JSON\n"
    "  --write-scene FILE    write the effective scene (defaults filled in) as JSON\n"
    "  --device N            OpenCL device number (see 'gridlight devices')\n"
    "  -q, --quiet           no progress or warnings on stderr\n"
    "Manual: docs/README.md (commands: docs/commands.md).\n";

struct RenderArgs {
  std::vector<std::string> inputs;  // a scene (or "demo"), or data files
  std::string exr, png, stats_json, write_scene, scalar, colormap, format;
  std::vector<std::string> sets, tfs;
  bool stats = false, quiet = false, aux = false;
  int device = -1;
};

bool ends_with_png(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png";
}

// A scene file ends in .json or is JSON (its first character after white
// space is '{'). Anything else given to render is a data file.
bool looks_like_scene(const std::string& path) {
  if (path == "demo") return true;
  if (path.size() >= 5) {
    std::string ext = path.substr(path.size() - 5);
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".json") return true;
  }
  std::ifstream in(path, std::ios::binary);
  char c = 0;
  while (in.get(c))
    if (!std::isspace(static_cast<unsigned char>(c))) return c == '{';
  return false;
}

RenderArgs parse(const Args& args) {
  RenderArgs r;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-o" || a == "--output") r.exr = need_value(args, i);
    else if (a == "--scalar") r.scalar = need_value(args, i);
    else if (a == "--colormap") r.colormap = need_value(args, i);
    else if (a == "--format") r.format = need_value(args, i);
    else if (a == "--png") r.png = need_value(args, i);
    else if (a == "--set") r.sets.push_back(need_value(args, i));
    else if (a == "--tf") r.tfs.push_back(need_value(args, i));
    else if (a == "--stats") r.stats = true;
    else if (a == "--stats-json") r.stats_json = need_value(args, i);
    else if (a == "--write-scene") r.write_scene = need_value(args, i);
    else if (a == "--aux") r.aux = true;
    else if (a == "--device") r.device = parse_device(need_value(args, i));
    else if (a == "-q" || a == "--quiet") r.quiet = true;
    else if (!a.empty() && a[0] == '-') throw UsageError("render: unknown option " + a);
    else r.inputs.push_back(a);
  }
  if (r.inputs.empty()) throw UsageError("render needs a SCENE file (or 'demo'), or GRID [SOLUTION]");
  if (r.inputs.size() > 2) throw UsageError("render takes a SCENE, or GRID [SOLUTION]; found " + std::to_string(r.inputs.size()) + " files");
  if (r.inputs.size() == 2 && (looks_like_scene(r.inputs[0]) || looks_like_scene(r.inputs[1])))
    throw UsageError("render takes one SCENE, found a second: " + r.inputs[1]);
  if (r.exr.empty()) throw UsageError("render needs -o OUT.exr (or OUT.png)");
  if (ends_with_png(r.exr)) {
    if (!r.png.empty()) throw UsageError("-o names a PNG already; --png is for an EXR's companion");
    if (r.aux) throw UsageError("--aux adds channels to an EXR; -o names a PNG");
    r.png = r.exr;
    r.exr.clear();
  }
  if (r.tfs.size() > 1 && ((!r.exr.empty() && r.exr.find("%d") == std::string::npos) ||
                           (!r.png.empty() && r.png.find("%d") == std::string::npos)))
    throw UsageError("several --tf files need %d in -o (and --png) to name one image each");
  return r;
}

// "out_%d.exr" with index i; a name without %d is used as is.
std::string indexed(const std::string& pattern, size_t i) {
  const size_t p = pattern.find("%d");
  if (p == std::string::npos) return pattern;
  return pattern.substr(0, p) + std::to_string(i) + pattern.substr(p + 2);
}

void warn(const RenderArgs& a, const std::vector<std::string>& warnings) {
  if (!a.quiet)
    for (auto& w : warnings) std::cerr << "warning: " << w << "\n";
}

// One view, several transfer functions: sample once keeping the lists, then
// re-composite per transfer function (two-phase mode).
int render_transfer_functions(const RenderArgs& a, const Scene& scene, const SceneData& data,
                              const Environment& env, std::ostream& info) {
  std::vector<TransferFunctionSpec> specs;
  for (const std::string& f : a.tfs) specs.push_back(load_transfer_function_file(f));
  Device device(device_options(a.device));
  Renderer renderer(device, scene, data, env.render);
  Progress progress(!a.quiet);
  const RenderResult first = renderer.render_keep_lists([&](double f) { return progress(f); });
  warn(a, first.stats.warnings);
  if (!a.quiet && !first.stats.lists_kept) std::cerr << "note: " << first.stats.two_phase_note() << "\n";
  if (a.stats) info << first.stats.to_text();
  for (size_t i = 0; i < specs.size(); ++i) {
    check_interrupt();  // images already written stay: each is whole
    renderer.set_transfer_function(specs[i]);
    const RenderResult r = renderer.recomposite();
    if (a.stats)
      info << "transfer function " << i << " (" << a.tfs[i] << "): re-composite " << r.stats.t_composite
                << " ms\n";
    RenderOutputs out;
    out.exr = a.exr.empty() ? "" : indexed(a.exr, i);
    out.png = a.png.empty() ? "" : indexed(a.png, i);
    out.aux = a.aux;
    out.background = scene.image.background;
    write_render_outputs(out, r.image);
    if (!out.exr.empty()) info << out.exr << "\n";
    if (!out.png.empty()) info << out.png << "\n";
  }
  return 0;
}

// The scene to render: the scene file with --scalar, --colormap and --set
// applied, or the quick path's scene for data files.
Scene make_scene(const RenderArgs& a, SceneData* data, bool* quick) {
  std::vector<std::string> sets;
  *quick = !(a.inputs.size() == 1 && looks_like_scene(a.inputs[0]));
  if (*quick) {
    QuickScene q;
    q.files = a.inputs;
    q.scalar = a.scalar;
    if (!a.format.empty()) q.format = a.format;
    if (!a.colormap.empty()) q.colormap = a.colormap;
    Scene s = apply_overrides(quick_scene(q, data), a.sets);
    if (!a.sets.empty()) *data = load_scene_data(s);
    return s;
  }
  if (!a.format.empty()) throw UsageError("--format is for data files; a scene says data.format itself");
  if (!a.scalar.empty()) sets.push_back("data.scalar=" + a.scalar);
  if (!a.colormap.empty()) sets.push_back("transfer_function.color={\"preset\": \"" + a.colormap + "\"}");
  sets.insert(sets.end(), a.sets.begin(), a.sets.end());
  const std::string& path = a.inputs[0];
  Scene s = path == "demo" ? builtin_demo_scene(sets) : load_scene(path, sets);
  *data = load_scene_data(s);
  return s;
}

}  // namespace

int render_command(const Args& args) {
  if (has_help(args)) {
    std::cout << kHelp;
    return 0;
  }
  const RenderArgs a = parse(args);
  const Environment env = read_environment();
  SceneData data;
  bool quick = false;
  const Scene scene = make_scene(a, &data, &quick);
  if (!a.write_scene.empty()) {
    const std::string dir = std::filesystem::path(a.write_scene).parent_path().string();
    write_text_file(a.write_scene, scene_to_json_text(with_base_dir(scene, dir)));
  }
  // The quick path says which scene it made (stdout: pipe it into a file to edit it).
  if (quick) std::cout << scene_to_json_text(scene);
  std::ostream& info = quick ? std::cerr : std::cout;  // in the quick path stdout holds the scene
  warn(a, data.warnings);
  if (!a.tfs.empty()) return render_transfer_functions(a, scene, data, env, info);
  Device device(device_options(a.device));
  Progress progress(!a.quiet);
  const RenderResult r = render_scene(device, scene, data, env.render, [&](double f) { return progress(f); });
  warn(a, r.stats.warnings);
  RenderOutputs out;
  out.exr = a.exr;
  out.png = a.png;
  out.stats_json = a.stats_json;
  out.aux = a.aux;
  out.background = scene.image.background;
  write_render_outputs(out, r.image, a.stats_json.empty() ? "" : r.stats.to_json());
  if (a.stats) info << r.stats.to_text();
  if (!quick || !a.quiet) {
    if (!out.exr.empty()) info << out.exr << "\n";
    if (!out.png.empty()) info << out.png << "\n";
  }
  return 0;
}

}  // namespace gridlight::cli
