// Frame benchmarks (Google Benchmark): the grid is set up once, each
// iteration renders one frame (transform, view sort, task order, tiles).
// Scenes: the built-in demo, and the two anchor scenes when ../shared is there.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "host/renderer.h"
#include "io/demo_dataset.h"

using namespace gridlight;

namespace {

ClRuntime& runtime() {
  static ClRuntime rt;
  return rt;
}

void frame_bench(benchmark::State& state, Scene scene) {
  scene.image.width = scene.image.height = int(state.range(0));
  SceneData data = load_scene_data(scene);
  Renderer r(runtime(), scene, data);
  r.render();  // warm-up: kernels compiled for this work-group size
  double render_ms = 0, sort_ms = 0;
  for (auto _ : state) {
    RenderResult res = r.render();
    render_ms += res.stats.t_render;
    sort_ms += res.stats.t_sort_count + res.stats.t_sort_allocate + res.stats.t_sort_fill;
    benchmark::DoNotOptimize(res.image.rgba.data());
  }
  state.counters["render_ms"] = benchmark::Counter(render_ms / double(state.iterations()));
  state.counters["view_sort_ms"] = benchmark::Counter(sort_ms / double(state.iterations()));
  state.SetLabel(runtime().info().name);
}

void register_all() {
  {
    nlohmann::json j = demo_scene_json(kBuiltinDemo, "");
    j["data"].erase("solution");
    benchmark::RegisterBenchmark("frame/demo", frame_bench, parse_scene(j, ""))
        ->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
  }
  for (const char* name : {"bluntfin_anchor", "post_anchor"}) {
    const std::string path = std::string(GRIDLIGHT_SHARED_DIR) + "/scenes/" + name + ".json";
    if (!std::filesystem::exists(path)) continue;
    benchmark::RegisterBenchmark((std::string("frame/") + name).c_str(), frame_bench, load_scene(path))
        ->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->MinTime(1.0)->UseRealTime();
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
