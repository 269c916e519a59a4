// The gridlight command line, run as a real process: what it prints, its
// exit codes (0 ok, 1 bad input, 2 usage, 3 device, 4 internal), that bad
// input leaves no output file behind, and the images it writes.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <thread>
#include <filesystem>
#include <fstream>
#include <array>
#include <random>
#include <set>

#include <nlohmann/json.hpp>

#include "cli_helpers.h"
#include "gridlight/image.h"
#include "test_util.h"

using namespace gridlight;
using namespace gridlight::test;
namespace fs = std::filesystem;

namespace {

std::string plot3d(const std::string& name) { return shared_path("data/plot3d/" + name); }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Bit-for-bit equality of two images' RGBA (NaN-safe, -0 != +0).
::testing::AssertionResult same_rgba(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height)
    return ::testing::AssertionFailure() << "sizes differ: " << a.width << "x" << a.height << " vs " << b.width << "x"
                                         << b.height;
  if (a.rgba.size() != b.rgba.size()) return ::testing::AssertionFailure() << "rgba sizes differ";
  size_t differing = 0, first = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i)
    if (std::memcmp(&a.rgba[i], &b.rgba[i], sizeof(float)) != 0) {
      if (differing++ == 0) first = i;
    }
  if (differing == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << differing << " of " << a.rgba.size() << " channel values differ; first at pixel "
                                       << first / 4 << " channel " << first % 4 << ": " << a.rgba[first] << " vs "
                                       << b.rgba[first];
}

bool any_coverage(const Image& im) {
  for (size_t p = 0; p < im.rgba.size(); p += 4)
    if (im.rgba[p + 3] > 0) return true;
  return false;
}

}  // namespace

// ---------------------------------------------------------------------------
// info

TEST(CliInfo, BluntfinReportsDimensionsNoIblankAndTrailingBytesWarning) {
  if (!shared_available()) GTEST_SKIP() << "needs ../shared/data";
  CliResult r = run_gridlight({"info", plot3d("bluntfinxyz.bin"), plot3d("bluntfinq.bin")});
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_TRUE(contains(r.out, "blocks: 1")) << r.describe();
  EXPECT_TRUE(contains(r.out, "block 0: 40x32x32, 40960 nodes, 37479 cells")) << r.describe();
  EXPECT_TRUE(contains(r.out, "iblank: none")) << r.describe();
  EXPECT_TRUE(contains(r.out, "scalar density: min ")) << r.describe();
  // SPEC 2: the shipped bluntfinq.bin carries 484 trailing bytes: one warning line.
  std::vector<std::string> err = split_lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.describe();
  EXPECT_EQ(err[0].rfind("warning: ", 0), 0u) << r.describe();
  EXPECT_TRUE(contains(err[0], "484 trailing bytes")) << r.describe();
  EXPECT_TRUE(contains(err[0], "bluntfinq.bin")) << r.describe();
}

TEST(CliInfo, PostReportsIblankCounts) {
  if (!shared_available()) GTEST_SKIP() << "needs ../shared/data";
  CliResult r = run_gridlight({"info", plot3d("postxyz.bin"), plot3d("postq.bin")});
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_TRUE(contains(r.out, "block 0: 38x76x38, 109744 nodes")) << r.describe();
  EXPECT_TRUE(contains(r.out, "1 on 105412 nodes")) << r.describe();
  EXPECT_TRUE(contains(r.out, "-1 (fringe, live) on 4332 nodes")) << r.describe();
  EXPECT_TRUE(contains(r.out, "none blanked")) << r.describe();
  EXPECT_FALSE(contains(r.out, "(blanked)")) << r.describe();
  EXPECT_EQ(r.err, "") << r.describe();
}

TEST(CliInfo, DemoReportsBlocksHoleAndScalars) {
  CliResult r = run_gridlight({"info", "demo"});
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_TRUE(contains(r.out, "grid: built-in demo")) << r.describe();
  EXPECT_TRUE(contains(r.out, "blocks: 2")) << r.describe();
  EXPECT_TRUE(contains(r.out, "block 0: ")) << r.describe();
  EXPECT_TRUE(contains(r.out, "block 1: ")) << r.describe();
  // Block 1 has a blanked hole where the O-grid sits.
  EXPECT_TRUE(contains(r.out, "0 (blanked) on ")) << r.describe();
  EXPECT_TRUE(contains(r.out, "scalar mach: ")) << r.describe();
  EXPECT_EQ(r.err, "") << r.describe();
}

// Every shared mesh: its reader's description, cell counts per type, faces
// (the counts the face extraction finds; tests/kernels/unstructured_faces_test
// checks them against a host reference) and its arrays.
TEST(CliInfo, EverySharedMeshIsDescribedWithCellTypesFacesAndScalars) {
  if (!shared_available()) GTEST_SKIP() << "needs ../shared/data";
  const std::string data = shared_path("data/");
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"unstructured/AngularSector.vtk",
       {"(VTK legacy 3.0, ASCII, UNSTRUCTURED_GRID)",
        "block 0: unstructured, 10141 nodes, 7776 cells (7632 hexahedron, 144 pyramid), 25488 faces (21024 internal, "
        "4464 external)",
        "point array PointId: min 0, max 9126", "default scalar: PointId"}},
      {"unstructured/PentaHexa.vtk",
       {"210 cells (60 pentagonal prism, 150 hexagonal prism)", "cell array scalar1: min 1, max 210",
        "default scalar: scalar2"}},
      {"unstructured/SampleStructGrid.vtk",
       {"STRUCTURED_GRID)", "block 0: 20x30x40, 24000 nodes, 21489 cells", "default scalar: scalars"}},
      {"unstructured/can.vtu",
       {"(VTK XML UnstructuredGrid, appended raw, UInt64 headers, little-endian, 1 piece)",
        "4800 cells (4800 hexahedron), 16240 faces (12560 internal, 3680 external)",
        "point array DISPL (3 components; magnitude)", "cell array EQPS: "}},
      {"unstructured/hexa.vtk", {"10648 cells (10648 hexahedron), 33396 faces (30492 internal, 2904 external)"}},
      {"unstructured/notch_disp.vtu",
       {"binary, zlib, UInt32 headers", "2192 cells (2188 quadratic hexahedron, 4 quadratic wedge)"}},
      {"cgns/multi.cgns",
       {"(CGNS (ADF))", "blocks: 4", "block 0 'Base/Zone   1': 2x123x25, 6150 nodes, 2928 cells",
        "total: 58576 nodes, 28168 cells", "cell array Density: min 0.706341, max 1.01972",
        "default scalar: Density (a cell array, averaged onto nodes)"}},
  };
  for (const auto& [file, lines] : cases) {
    SCOPED_TRACE(file);
    CliResult r = run_gridlight({"info", data + file});
    ASSERT_EQ(r.code, 0) << r.describe();
    EXPECT_TRUE(contains(r.out, "grid: " + data + file)) << r.describe();
    for (const std::string& line : lines) EXPECT_TRUE(contains(r.out, line)) << line << "\n" << r.describe();
  }
}

// ---------------------------------------------------------------------------
// usage

TEST(CliUsage, HelpForEveryCommandExitsZeroAndNamesTheManual) {
  for (const char* cmd : {"render", "info", "devices", "demo", "bench"}) {
    for (const char* flag : {"--help", "-h"}) {
      CliResult r = run_gridlight({cmd, flag});
      EXPECT_EQ(r.code, 0) << r.describe();
      EXPECT_EQ(r.out.rfind(std::string("usage: gridlight ") + cmd, 0), 0u) << r.describe();
      EXPECT_TRUE(contains(r.out, "Manual: docs/")) << r.describe();
      EXPECT_FALSE(contains(r.out, "SPEC.md")) << "SPEC.md is not part of the project\n" << r.describe();
    }
  }
  CliResult main_help = run_gridlight({"--help"});
  EXPECT_EQ(main_help.code, 0) << main_help.describe();
  EXPECT_TRUE(contains(main_help.out, "usage: gridlight COMMAND")) << main_help.describe();
  EXPECT_TRUE(contains(main_help.out, "Manual: docs/README.md")) << main_help.describe();
  // The pages the help texts name exist.
  for (const char* page : {"README.md", "commands.md", "scene.md", "formats.md", "outputs.md", "rendering.md"})
    EXPECT_TRUE(fs::exists(std::string(GRIDLIGHT_SOURCE_DIR) + "/docs/" + page)) << page;
  CliResult version = run_gridlight({"--version"});
  EXPECT_EQ(version.code, 0) << version.describe();
}

TEST(CliUsage, BadCommandLinesExitTwo) {
  const std::vector<std::vector<std::string>> bad = {
      {},                                      // no command: help text, usage error
      {"frobnicate"},                          // unknown command
      {"render", "demo", "-o", "x.exr", "--frob"},  // unknown option
      {"render", "demo"},                      // no -o
      {"render", "-o"},                        // option without its value
      {"render", "demo", "other", "-o", "x.exr"},  // two scenes
      {"render", "demo", "-o", "x.exr", "--device", "abc"},
      {"info", "--frob", "demo"},
      {"info"},
      {"devices", "extra"},
      {"demo"},
      {"demo", "--frob"},
      {"bench", "--frob", "demo"},
      {"bench"},
  };
  const std::string dir = temp_dir();
  for (auto& args : bad) {
    CliResult r = run_gridlight(args, {}, dir);
    EXPECT_EQ(r.code, 2) << r.describe();
    if (!args.empty()) {
      EXPECT_FALSE(r.err.empty()) << r.describe();
    }
  }
  EXPECT_TRUE(dir_entries(dir).empty()) << "a usage error wrote a file";
}

// ---------------------------------------------------------------------------
// malformed inputs: exit 1, one "error: " line naming the file, no output

TEST(CliBadInput, EachGivesExitOneOneLineNamingTheFileAndNoOutput) {
  if (!shared_available()) GTEST_SKIP() << "needs ../shared/data";
  const std::string in = temp_dir();

  // A truncated copy of bluntfinxyz.bin.
  {
    std::string bytes = read_file(plot3d("bluntfinxyz.bin"));
    ASSERT_GT(bytes.size(), 200000u);
    write_file(in + "/truncated.xyz", bytes.substr(0, 200000));
  }
  // Random bytes, fixed seed.
  {
    const unsigned seed = 20240611;
    std::mt19937 gen(seed);
    std::string bytes(10000, '\0');
    for (char& c : bytes) c = char(gen() & 0xff);
    write_file(in + "/random.bin", bytes);
    write_file(in + "/random_scene.json", bytes);
  }
  auto scene = [&](const std::string& file, const std::string& grid, const std::string& extra) {
    const std::string text = "{ \"data\": { \"grid\": \"" + grid + "\", \"solution\": \"" + plot3d("bluntfinq.bin") +
                             "\" }" + extra + " }\n";
    write_file(in + "/" + file, text);
    return in + "/" + file;
  };

  struct Case {
    std::string what, scene, names;  // names: what the message must name
  };
  const std::vector<Case> cases = {
      {"truncated grid", scene("truncated.json", in + "/truncated.xyz", ""), "truncated.xyz"},
      {"random-byte grid", scene("random.json", in + "/random.bin", ""), "random.bin"},
      {"random bytes as the scene", in + "/random_scene.json", "random_scene.json"},
      {"unknown scene key", scene("unknown_key.json", plot3d("bluntfinxyz.bin"), ", \"camrea\": {}"),
       "unknown_key.json"},
      {"bad scene value", scene("bad_value.json", plot3d("bluntfinxyz.bin"), ", \"image\": { \"width\": -5 }"),
       "bad_value.json"},
      {"missing grid file", scene("missing.json", in + "/no_such_grid.xyz", ""), "no_such_grid.xyz"},
      {"2D grid", scene("grid2d.json", plot3d("multi-bin-2D.xyz"), ""), "multi-bin-2D.xyz"},
  };
  const std::set<std::string> inputs_before = dir_entries(in);
  std::set<std::string> messages;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string out = temp_dir();
    CliResult r = run_gridlight({"render", c.scene, "-o", out + "/OUT.exr", "--png", out + "/OUT.png"}, {}, out);
    EXPECT_EQ(r.code, 1) << r.describe();
    std::vector<std::string> lines = split_lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << "one line on stderr\n" << r.describe();
    EXPECT_EQ(lines[0].rfind("error: ", 0), 0u) << r.describe();
    EXPECT_TRUE(contains(lines[0], c.names)) << "the message names the file\n" << r.describe();
    EXPECT_TRUE(messages.insert(lines[0]).second) << "message not distinct from the other cases: " << lines[0];
    EXPECT_FALSE(fs::exists(out + "/OUT.exr"));
    EXPECT_FALSE(fs::exists(out + "/OUT.png"));
    EXPECT_TRUE(dir_entries(out).empty()) << "leftover file in the output directory: " << *dir_entries(out).begin();
    EXPECT_EQ(r.out, "") << r.describe();
  }
  EXPECT_EQ(dir_entries(in), inputs_before) << "a failed render wrote into the input directory";
  EXPECT_EQ(messages.size(), cases.size());
}

TEST(CliBadInput, InfoOnBadGridExitsOneNamingTheFile) {
  if (!shared_available()) GTEST_SKIP() << "needs ../shared/data";
  const std::string in = temp_dir();
  write_file(in + "/truncated.xyz", read_file(plot3d("bluntfinxyz.bin")).substr(0, 200000));
  std::mt19937 gen(20240611);
  std::string bytes(10000, '\0');
  for (char& c : bytes) c = char(gen() & 0xff);
  write_file(in + "/random.bin", bytes);
  for (const std::string& grid : {in + "/truncated.xyz", in + "/random.bin", plot3d("multi-bin-2D.xyz"),
                                  in + "/no_such_grid.xyz"}) {
    CliResult r = run_gridlight({"info", grid});
    EXPECT_EQ(r.code, 1) << r.describe();
    std::vector<std::string> lines = split_lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.describe();
    EXPECT_EQ(lines[0].rfind("error: " + grid + ": ", 0), 0u) << r.describe();
  }
  // A Q file that does not belong to the grid.
  CliResult r = run_gridlight({"info", plot3d("bluntfinxyz.bin"), plot3d("postq.bin")});
  EXPECT_EQ(r.code, 1) << r.describe();
  EXPECT_TRUE(contains(r.err, "postq.bin")) << r.describe();
}

// ---------------------------------------------------------------------------
// outputs that cannot be written

namespace {
const std::vector<std::string> kSmall = {"--set", "image.width=64", "--set", "image.height=48"};
std::vector<std::string> with_small(std::vector<std::string> args) {
  args.insert(args.end(), kSmall.begin(), kSmall.end());
  return args;
}
}  // namespace

TEST(CliOutput, UnwritableImageOrStatsFailWithExitOne) {
  const std::string dir = temp_dir(), missing = dir + "/missing_dir";
  CliResult exr = run_gridlight(with_small({"render", "demo", "-o", missing + "/x.exr"}));
  EXPECT_EQ(exr.code, 1) << exr.describe();
  EXPECT_TRUE(contains(exr.err, missing + "/x.exr")) << exr.describe();
  CliResult png = run_gridlight(with_small({"render", "demo", "-o", dir + "/a.exr", "--png", missing + "/a.png"}));
  EXPECT_EQ(png.code, 1) << png.describe();
  EXPECT_TRUE(contains(png.err, missing + "/a.png")) << png.describe();
  CliResult js =
      run_gridlight(with_small({"render", "demo", "-o", dir + "/b.exr", "--stats-json", missing + "/s.json"}));
  EXPECT_EQ(js.code, 1) << js.describe();
  EXPECT_TRUE(contains(js.err, missing + "/s.json")) << js.describe();
  EXPECT_FALSE(fs::exists(missing));
}

// An unwritable --write-scene or bench --json path is an error naming the
// file (exit 1), not a silent skip.
TEST(CliOutput, UnwritableWriteSceneOrBenchJsonFailWithExitOne) {
  const std::string dir = temp_dir(), missing = dir + "/missing_dir";
  CliResult ws =
      run_gridlight(with_small({"render", "demo", "-o", dir + "/c.exr", "--write-scene", missing + "/scene.json"}));
  EXPECT_EQ(ws.code, 1) << ws.describe();
  EXPECT_TRUE(contains(ws.err, missing + "/scene.json")) << ws.describe();
  CliResult bench = run_gridlight(with_small({"bench", "demo", "--repeat", "1", "--json", missing + "/bench.json"}));
  EXPECT_EQ(bench.code, 1) << bench.describe();
  EXPECT_TRUE(contains(bench.err, missing + "/bench.json")) << bench.describe();
}

// The fuzzer's finding of issue 11: an override whose value is not UTF-8,
// with --write-scene, ended in "internal error" (exit 4). Now it is bad
// input (exit 1) naming the override, and nothing is written.
TEST(CliOutput, AnOverrideThatIsNotUtf8WithWriteSceneIsBadInput) {
  const std::string dir = temp_dir();
  CliResult r = run_gridlight(with_small({"render", "demo", "-o", dir + "/c.png", "--set", "data.format=\xff",
                                          "--write-scene", dir + "/scene.json"}));
  EXPECT_EQ(r.code, 1) << r.describe();
  EXPECT_TRUE(contains(r.err, "override 'data.format=")) << r.describe();
  EXPECT_TRUE(contains(r.err, "not valid UTF-8")) << r.describe();
  EXPECT_FALSE(contains(r.err, "internal error")) << r.describe();
  EXPECT_TRUE(dir_entries(dir).empty()) << r.describe();
}

// ---------------------------------------------------------------------------
// rendering

TEST(CliRender, DemoWritesExrPngAndStatsJson) {
  const std::string dir = temp_dir();
  CliResult r = run_gridlight(
      {"render", "demo", "-o", dir + "/X.exr", "--png", dir + "/X.png", "--stats", "--stats-json", dir + "/S.json"});
  ASSERT_EQ(r.code, 0) << r.describe();
  ASSERT_TRUE(fs::exists(dir + "/X.exr"));
  ASSERT_TRUE(fs::exists(dir + "/X.png"));
  ASSERT_TRUE(fs::exists(dir + "/S.json"));
  EXPECT_EQ(dir_entries(dir), (std::set<std::string>{"X.exr", "X.png", "S.json"})) << "no temp files left";
  EXPECT_TRUE(contains(r.out, "bucket ratio")) << r.describe();
  EXPECT_TRUE(contains(r.out, dir + "/X.exr")) << r.describe();

  nlohmann::json j = nlohmann::json::parse(read_file(dir + "/S.json"));
  for (const char* key : {"faces", "bucket_ratio", "largest_task", "depth_complexity", "time_ms"})
    EXPECT_TRUE(j.contains(key)) << "stats JSON lacks " << key << ":\n" << j.dump(2);
  EXPECT_TRUE(j["faces"].contains("in_image"));
  EXPECT_GT(j["faces"]["in_image"].get<double>(), 0);
  EXPECT_GE(j["bucket_ratio"].get<double>(), 1.0);
  EXPECT_GT(j["largest_task"].get<double>(), 0);
  EXPECT_GT(j["depth_complexity"].get<double>(), 0);

  Image im = read_exr(dir + "/X.exr");
  EXPECT_EQ(im.width, 512);
  EXPECT_EQ(im.height, 384);
  EXPECT_TRUE(any_coverage(im));
  int w = 0, h = 0;
  std::vector<unsigned char> png = read_png_rgb(dir + "/X.png", &w, &h);
  EXPECT_EQ(w, im.width);
  EXPECT_EQ(h, im.height);
  EXPECT_EQ(png.size(), size_t(w) * size_t(h) * 3);
}

TEST(CliRender, DemoWrittenToFilesRendersLikeTheBuiltin) {
  const std::string dir = temp_dir();
  CliResult w = run_gridlight({"demo", "--write", dir + "/d"});
  ASSERT_EQ(w.code, 0) << w.describe();
  EXPECT_EQ(dir_entries(dir + "/d"), (std::set<std::string>{"demo.xyz", "demo.q", "demo.json"}));
  EXPECT_TRUE(contains(w.out, dir + "/d/demo.json")) << w.describe();

  CliResult from_files = run_gridlight({"render", dir + "/d/demo.json", "-o", dir + "/files.exr"});
  ASSERT_EQ(from_files.code, 0) << from_files.describe();
  CliResult builtin = run_gridlight({"render", "demo", "-o", dir + "/builtin.exr"});
  ASSERT_EQ(builtin.code, 0) << builtin.describe();
  Image a = read_exr(dir + "/files.exr"), b = read_exr(dir + "/builtin.exr");
  EXPECT_TRUE(any_coverage(b));
  EXPECT_TRUE(same_rgba(a, b)) << "demo.json + demo.xyz + demo.q must render bit-identically to 'render demo'";
}

// SPEC 3: a scene is everything needed to reproduce one image, so a scene
// written by --write-scene anywhere (data paths relative to where it is
// written; "builtin:demo" kept as is) renders the same image again.
TEST(CliRender, WrittenSceneReproducesTheImage) {
  const std::string dir = temp_dir();
  ASSERT_EQ(run_gridlight({"demo", "--write", dir + "/d"}).code, 0);
  fs::create_directories(dir + "/elsewhere");
  CliResult first = run_gridlight(
      with_small({"render", dir + "/d/demo.json", "-o", dir + "/first.exr", "--write-scene", dir + "/elsewhere/s.json"}));
  ASSERT_EQ(first.code, 0) << first.describe();
  CliResult again = run_gridlight({"render", dir + "/elsewhere/s.json", "-o", dir + "/again.exr"});
  EXPECT_EQ(again.code, 0) << again.describe();
  if (again.code == 0) {
    EXPECT_TRUE(same_rgba(read_exr(dir + "/first.exr"), read_exr(dir + "/again.exr")));
  }

  CliResult demo = run_gridlight(
      with_small({"render", "demo", "-o", dir + "/demo.exr", "--write-scene", dir + "/elsewhere/demo_scene.json"}));
  ASSERT_EQ(demo.code, 0) << demo.describe();
  CliResult demo_again = run_gridlight({"render", dir + "/elsewhere/demo_scene.json", "-o", dir + "/demo_again.exr"});
  EXPECT_EQ(demo_again.code, 0) << demo_again.describe();
  if (demo_again.code == 0) {
    EXPECT_TRUE(same_rgba(read_exr(dir + "/demo.exr"), read_exr(dir + "/demo_again.exr")));
  }
}

TEST(CliDeterminism, DemoIsBitIdenticalOnOneAndTwoThreads) {
  const std::string dir = temp_dir();
  CliResult one = run_gridlight({"render", "demo", "-o", dir + "/t1.exr"}, {"POCL_MAX_PTHREAD_COUNT=1"});
  ASSERT_EQ(one.code, 0) << one.describe();
  CliResult two = run_gridlight({"render", "demo", "-o", dir + "/t2.exr"}, {"POCL_MAX_PTHREAD_COUNT=2"});
  ASSERT_EQ(two.code, 0) << two.describe();
  Image a = read_exr(dir + "/t1.exr"), b = read_exr(dir + "/t2.exr");
  EXPECT_TRUE(any_coverage(a));
  EXPECT_TRUE(same_rgba(a, b)) << "SPEC 7: bit-identical for any number of threads";
}

TEST(CliDeterminism, DemoIsBitIdenticalForAnyTileSizeAndWorkerCount) {
  // SPEC 7: the same scene gives a bit-identical image for any tile size and
  // any number of work-groups.
  const std::string dir = temp_dir();
  CliResult base = run_gridlight({"render", "demo", "-o", dir + "/base.exr"});
  ASSERT_EQ(base.code, 0) << base.describe();
  CliResult tile8 = run_gridlight({"render", "demo", "-o", dir + "/tile8.exr", "--set", "render.tile=8"});
  ASSERT_EQ(tile8.code, 0) << tile8.describe();
  CliResult workers = run_gridlight({"render", "demo", "-o", dir + "/w5.exr"}, {"GRIDLIGHT_WORKERS=5"});
  ASSERT_EQ(workers.code, 0) << workers.describe();
  Image a = read_exr(dir + "/base.exr");
  EXPECT_TRUE(same_rgba(a, read_exr(dir + "/tile8.exr"))) << "tile 16 vs tile 8";
  EXPECT_TRUE(same_rgba(a, read_exr(dir + "/w5.exr"))) << "default workers vs GRIDLIGHT_WORKERS=5";
}

// ---------------------------------------------------------------------------
// no OpenCL device

TEST(CliDevice, NoOpenClDeviceExitsThree) {
  // ocl-icd reads its vendor list from OCL_ICD_VENDORS: an empty directory
  // leaves the loader with no platform at all.
  const std::string vendors = temp_dir();
  const std::string dir = temp_dir();
  const std::vector<std::string> env = {"OCL_ICD_VENDORS=" + vendors};

  CliResult devices = run_gridlight({"devices"}, env, dir);
  EXPECT_EQ(devices.code, 3) << devices.describe();
  EXPECT_TRUE(contains(devices.err, "no OpenCL device")) << devices.describe();

  CliResult render = run_gridlight({"render", "demo", "-o", dir + "/x.exr"}, env, dir);
  EXPECT_EQ(render.code, 3) << render.describe();
  EXPECT_TRUE(contains(render.err, "no OpenCL device")) << render.describe();
  EXPECT_EQ(split_lines(render.err).size(), 1u) << render.describe();
  EXPECT_FALSE(fs::exists(dir + "/x.exr"));
  EXPECT_TRUE(dir_entries(dir).empty());
}

// ---------------------------------------------------------------------------
// the quick path: data files without a scene

namespace {
// The demo as Plot3D files in a fresh directory: {dir, xyz, q}.
std::array<std::string, 3> demo_files() {
  const std::string dir = temp_dir();
  EXPECT_EQ(run_gridlight({"demo", "--write", dir}).code, 0);
  return {dir, dir + "/demo.xyz", dir + "/demo.q"};
}
}  // namespace

TEST(CliQuickPath, DataFilesRenderLikeTheSceneTheyPrint) {
  const auto [dir, xyz, q] = demo_files();
  CliResult quick = run_gridlight(with_small({"render", xyz, q, "-o", dir + "/quick.exr"}));
  ASSERT_EQ(quick.code, 0) << quick.describe();
  // stdout is the scene alone; the file written is named on stderr.
  nlohmann::json scene = nlohmann::json::parse(quick.out);
  EXPECT_EQ(scene["data"]["grid"], xyz);
  EXPECT_EQ(scene["data"]["scalar"], "density") << "the scalar chosen is said explicitly";
  EXPECT_FALSE(scene["camera"].contains("position")) << "the automatic camera";
  EXPECT_EQ(scene["transfer_function"]["color"], (nlohmann::json{{"preset", "Cool to Warm"}}));
  EXPECT_GE(scene["transfer_function"]["opacity"].size(), 4u);
  EXPECT_TRUE(contains(quick.err, dir + "/quick.exr")) << quick.describe();
  write_file(dir + "/printed.json", quick.out);
  CliResult again = run_gridlight({"render", dir + "/printed.json", "-o", dir + "/again.exr"});
  ASSERT_EQ(again.code, 0) << again.describe();
  const Image a = read_exr(dir + "/quick.exr"), b = read_exr(dir + "/again.exr");
  EXPECT_TRUE(any_coverage(a));
  EXPECT_TRUE(same_rgba(a, b)) << "the printed scene renders the quick path's image";
}

TEST(CliQuickPath, ScalarColormapAndWriteScene) {
  const auto [dir, xyz, q] = demo_files();
  CliResult r = run_gridlight(with_small({"render", xyz, q, "--scalar", "mach", "--colormap", "viridis", "-o",
                                          dir + "/mach.exr", "--write-scene", dir + "/saved/mach.json"}));
  ASSERT_EQ(r.code, 1) << "the --write-scene directory does not exist\n" << r.describe();
  fs::create_directories(dir + "/saved");
  r = run_gridlight(with_small({"render", xyz, q, "--scalar", "mach", "--colormap", "viridis", "-o",
                                dir + "/mach.exr", "--write-scene", dir + "/saved/mach.json"}));
  ASSERT_EQ(r.code, 0) << r.describe();
  const nlohmann::json printed = nlohmann::json::parse(r.out);
  EXPECT_EQ(printed["data"]["scalar"], "mach");
  EXPECT_EQ(printed["transfer_function"]["color"]["preset"], "Viridis");
  const nlohmann::json saved = nlohmann::json::parse(read_file(dir + "/saved/mach.json"));
  EXPECT_EQ(saved["data"]["grid"], "../demo.xyz") << "paths relative to where the scene is written";
  CliResult again = run_gridlight({"render", dir + "/saved/mach.json", "-o", dir + "/again.exr"});
  ASSERT_EQ(again.code, 0) << again.describe();
  EXPECT_TRUE(same_rgba(read_exr(dir + "/mach.exr"), read_exr(dir + "/again.exr")));
  // A colour map gridlight does not ship, and a scalar the file does not have.
  CliResult bad = run_gridlight({"render", xyz, q, "--colormap", "Virdis", "-o", dir + "/x.png"});
  EXPECT_EQ(bad.code, 1) << bad.describe();
  EXPECT_TRUE(contains(bad.err, "Virdis")) << bad.describe();
  CliResult scalar = run_gridlight({"render", xyz, q, "--scalar", "vorticity", "-o", dir + "/x.png"});
  EXPECT_EQ(scalar.code, 1) << scalar.describe();
  EXPECT_TRUE(contains(scalar.err, "data.scalar")) << scalar.describe();
  EXPECT_FALSE(fs::exists(dir + "/x.png"));
}

TEST(CliRender, OutputEndingInPngWritesAPngAlone) {
  const std::string dir = temp_dir();
  CliResult r = run_gridlight(with_small({"render", "demo", "-o", dir + "/only.png"}));
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_EQ(dir_entries(dir), (std::set<std::string>{"only.png"}));
  int w = 0, h = 0;
  const std::vector<unsigned char> rgb = read_png_rgb(dir + "/only.png", &w, &h);
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 48);
  // The same bytes as the PNG written beside an EXR.
  CliResult both = run_gridlight(with_small({"render", "demo", "-o", dir + "/x.exr", "--png", dir + "/x.png"}));
  ASSERT_EQ(both.code, 0) << both.describe();
  EXPECT_EQ(read_file(dir + "/only.png"), read_file(dir + "/x.png"));
  CliResult aux = run_gridlight(with_small({"render", "demo", "-o", dir + "/y.png", "--aux"}));
  EXPECT_EQ(aux.code, 2) << "--aux needs an EXR\n" << aux.describe();
}

TEST(CliRender, ColormapAndScalarOptionsApplyToASceneFile) {
  const std::string dir = temp_dir();
  CliResult a = run_gridlight(with_small({"render", "demo", "--colormap", "Inferno", "--scalar", "pressure", "-o",
                                          dir + "/a.exr", "--write-scene", dir + "/a.json"}));
  ASSERT_EQ(a.code, 0) << a.describe();
  const nlohmann::json s = nlohmann::json::parse(read_file(dir + "/a.json"));
  EXPECT_EQ(s["transfer_function"]["color"]["preset"], "Inferno");
  EXPECT_EQ(s["data"]["scalar"], "pressure");
  CliResult b = run_gridlight(with_small({"render", "demo", "--set", "transfer_function.color={\"preset\":\"Inferno\"}",
                                          "--set", "data.scalar=pressure", "-o", dir + "/b.exr"}));
  ASSERT_EQ(b.code, 0) << b.describe();
  EXPECT_TRUE(same_rgba(read_exr(dir + "/a.exr"), read_exr(dir + "/b.exr")));
}

// ---------------------------------------------------------------------------
// SIGINT and SIGTERM (issue 11): a long render, or a --tf sweep, stops soon
// after the signal (within a second here; the tile batches are sized to a
// quarter of a second), exits 128 + the signal, and leaves no file behind.
namespace gridlight::test {
namespace {

struct Interrupted {
  int status = -1;
  double seconds_after_signal = -1;
};

Interrupted interrupt_after(const std::vector<std::string>& args, int sig, double seconds, const std::string& dir) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string log = dir + "/../stderr.txt";
    FILE* f = std::freopen(log.c_str(), "w", stderr);
    (void)f;
    std::vector<char*> argv;
    static std::string bin = GRIDLIGHT_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  Interrupted r;
  std::this_thread::sleep_for(std::chrono::milliseconds(int64_t(seconds * 1000)));
  int status = 0;
  if (waitpid(pid, &status, WNOHANG) == pid) return r;  // ended before the signal: the test is too short
  const auto t0 = std::chrono::steady_clock::now();
  kill(pid, sig);
  for (int k = 0; k < 600; ++k) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      r.status = status;
      r.seconds_after_signal = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return r;
}

TEST(CliSignals, SigintAndSigtermStopALongRenderAndASweepLeavingNoFiles) {
  const std::vector<std::string> slow = {"--set", "image.width=1500", "--set", "image.height=1500", "--set",
                                         "image.samples_per_pixel=16", "--set", "render.optical_model=exact"};
  struct Case {
    int sig;
    bool sweep;
  };
  {
    // The same kernels built once, small, so that the signal below lands in
    // the render and not in a kernel build (which no signal interrupts, and
    // which with PoCL's cache empty and the machine loaded can outlast the
    // wait; the test then failed by seconds).
    const std::string warm = temp_dir();
    write_file(warm + "/t.json", R"({"opacity": [[0, 0], [1, 0.4]]})");
    for (const bool sweep : {false, true}) {
      std::vector<std::string> args = {"render", "demo", "-o", warm + "/w_%d.exr", "-q"};
      if (sweep) args.insert(args.end(), {"--tf", warm + "/t.json", "--tf", warm + "/t.json"});
      args.insert(args.end(), slow.begin(), slow.end());
      args.insert(args.end(), {"--set", "image.width=24", "--set", "image.height=24"});
      const CliResult w = run_gridlight(args);
      ASSERT_EQ(w.code, 0) << w.describe();
    }
  }
  for (const Case c : {Case{SIGINT, false}, Case{SIGTERM, false}, Case{SIGINT, true}}) {
    const std::string base = temp_dir();
    const std::string dir = base + "/out";
    fs::create_directories(dir);
    std::vector<std::string> args = {"render", "demo", "-o", dir + "/a.exr", "--png", dir + "/a.png",
                                     "--stats-json", dir + "/s.json", "-q"};
    if (c.sweep) {
      write_file(base + "/t0.json", R"({"opacity": [[0, 0], [1, 0.4]]})");
      write_file(base + "/t1.json", R"({"opacity": [[0, 0.1], [1, 0.2]]})");
      args = {"render", "demo", "-o", dir + "/t_%d.exr", "--tf", base + "/t0.json", "--tf", base + "/t1.json", "-q"};
    }
    args.insert(args.end(), slow.begin(), slow.end());
    // 4 s: past set-up and the kernel builds (which no signal interrupts),
    // even when other tests load the machine, and well inside the render.
    const Interrupted r = interrupt_after(args, c.sig, 4.0, dir);
    ASSERT_GE(r.seconds_after_signal, 0) << "the render ended before the signal, or did not stop within 30 s";
    EXPECT_LT(r.seconds_after_signal, 1.5) << "stopped " << r.seconds_after_signal << " s after the signal";
    ASSERT_TRUE(WIFEXITED(r.status)) << "killed instead of exiting";
    EXPECT_EQ(WEXITSTATUS(r.status), 128 + c.sig);
    EXPECT_TRUE(dir_entries(dir).empty()) << "left " << *dir_entries(dir).begin();
    const std::string err = read_file(base + "/stderr.txt");
    EXPECT_TRUE(contains(err, c.sig == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM")) << err;
  }
}

}  // namespace
}  // namespace gridlight::test

namespace gridlight::test {
namespace {

// Issue 11: an OpenCL call failing mid-frame, through the CLI's mapping of
// the device test hook: exit 3 with the call named, no file written.
TEST(CliFaults, AnEnqueueFailingMidFrameIsADeviceErrorAndWritesNothing) {
  for (const char* n : {"1", "12", "40"}) {
    const std::string dir = temp_dir();
    CliResult r = run_gridlight({"render", "demo", "-o", dir + "/a.exr", "--png", dir + "/a.png", "--set",
                                 "image.width=64", "--set", "image.height=48"},
                                {std::string("GRIDLIGHT_TEST_FAIL_ENQUEUE=") + n});
    EXPECT_EQ(r.code, 3) << r.describe();
    EXPECT_TRUE(contains(r.err, std::string("[failure injected at enqueue ") + n + " by GRIDLIGHT_TEST_FAIL_ENQUEUE]"))
        << r.describe();
    EXPECT_TRUE(dir_entries(dir).empty()) << r.describe();
  }
  CliResult bad = run_gridlight({"render", "demo", "-o", "/tmp/x.exr"}, {"GRIDLIGHT_TEST_FAIL_ENQUEUE=zero"});
  EXPECT_EQ(bad.code, 2) << bad.describe();
}

// The demo at width x height with --aux, uncapped and under
// GRIDLIGHT_DEVICE_MEMORY_MB=cap_mib: the two EXRs must be byte-identical.
// Returns the statistics of both, uncapped first.
static std::pair<nlohmann::json, nlohmann::json> render_capped_and_whole(const std::string& dir, int width,
                                                                         int height, int cap_mib) {
  const std::vector<std::string> common = {"render", "demo", "--aux", "--set", "image.width=" + std::to_string(width),
                                           "--set", "image.height=" + std::to_string(height), "-q"};
  std::vector<std::string> whole = common, capped = common;
  whole.insert(whole.end(), {"-o", dir + "/whole.exr", "--stats-json", dir + "/whole.json"});
  capped.insert(capped.end(), {"-o", dir + "/capped.exr", "--stats-json", dir + "/capped.json"});
  CliResult a = run_gridlight(whole);
  CliResult b = run_gridlight(capped, {"GRIDLIGHT_DEVICE_MEMORY_MB=" + std::to_string(cap_mib)});
  EXPECT_EQ(a.code, 0) << a.describe();
  EXPECT_EQ(b.code, 0) << b.describe();
  if (a.code != 0 || b.code != 0) return {};
  EXPECT_EQ(read_file(dir + "/whole.exr"), read_file(dir + "/capped.exr"));
  return {nlohmann::json::parse(read_file(dir + "/whole.json")), nlohmann::json::parse(read_file(dir + "/capped.json"))};
}

// Issue 11: GRIDLIGHT_DEVICE_MEMORY_MB too small for the whole image: the
// render goes in bands, says so in its statistics, and writes the same
// EXR (Z and N included) byte for byte as an uncapped render.
TEST(CliFaults, ACappedDeviceRendersInBandsTheSameFile) {
  const auto [whole, capped] = render_capped_and_whole(temp_dir(), 512, 384, 4);
  ASSERT_FALSE(capped.is_null());
  EXPECT_GT(capped["bands"].get<int>(), 1) << capped.dump();
  EXPECT_EQ(whole["bands"], 1);
}

// Issue 12: GRIDLIGHT_DEVICE_MEMORY_MB too small for the whole grid: the
// grid is rendered in batches (their lists merged per sample), the
// statistics say so, and the EXR (Z and N included) is the uncapped one byte
// for byte. Too small for the image and the grid both: a clear device error
// (exit 3), no file.
TEST(CliFaults, ACappedDeviceRendersAGridInBatchesTheSameFile) {
  const std::string dir = temp_dir();
  const auto [whole, capped] = render_capped_and_whole(dir, 64, 48, 3);
  ASSERT_FALSE(capped.is_null());
  EXPECT_GT(capped["batches"].get<int>(), 1) << capped.dump();
  EXPECT_EQ(capped["bands"].get<int>(), 1) << capped.dump();
  EXPECT_EQ(whole["batches"], 1);
  CliResult c = run_gridlight({"render", "demo", "--set", "image.width=256", "--set", "image.height=192", "-q", "-o",
                               dir + "/big.exr"},
                              {"GRIDLIGHT_DEVICE_MEMORY_MB=2"});
  EXPECT_EQ(c.code, 3) << c.describe();
  EXPECT_TRUE(contains(c.err, "batches")) << c.describe();
  EXPECT_FALSE(fs::exists(dir + "/big.exr"));
}

// Issue 11: an output folder that cannot be written, and a full disk.
TEST(CliFaults, UnwritableOutputAndAFullDiskAreClearErrorsWithNothingPartial) {
  const std::string dir = temp_dir();
  const std::string ro = dir + "/readonly";
  fs::create_directories(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  const bool root = geteuid() == 0;  // root writes anywhere: the permission case then says nothing
  CliResult r = run_gridlight({"render", "demo", "-o", ro + "/a.exr", "--set", "image.width=32", "--set",
                               "image.height=24"});
  if (!root) {
    EXPECT_EQ(r.code, 1) << r.describe();
    EXPECT_TRUE(contains(r.err, ro + "/a.exr")) << r.describe();
  }
  fs::permissions(ro, fs::perms::owner_all);
  // /dev/full: every write fails with ENOSPC. It is not a regular file, so
  // it is refused before anything is written; no temporary file is left in /dev.
  const std::set<std::string> dev_before = dir_entries("/dev");
  CliResult full = run_gridlight({"render", "demo", "-o", "/dev/full", "--set", "image.width=32", "--set",
                                  "image.height=24"});
  EXPECT_EQ(full.code, 1) << full.describe();
  EXPECT_TRUE(contains(full.err, "/dev/full")) << full.describe();
  EXPECT_EQ(dir_entries("/dev"), dev_before);
  // A real full disk: a 64 KiB tmpfs (when this machine lets the test mount
  // one), where the EXR's write fails with ENOSPC half-way.
  const std::string small = dir + "/small";
  fs::create_directories(small);
  if (std::system(("mount -t tmpfs -o size=64k tmpfs " + sh_quote(small) + " 2>/dev/null").c_str()) != 0) {
    std::printf("note: cannot mount a tmpfs here; the ENOSPC case is not run\n");
    return;
  }
  CliResult nospace = run_gridlight({"render", "demo", "-o", small + "/a.exr", "--png", small + "/a.png", "--set",
                                     "image.width=256", "--set", "image.height=192"});
  const std::set<std::string> left = dir_entries(small);
  std::system(("umount " + sh_quote(small)).c_str());
  EXPECT_EQ(nospace.code, 1) << nospace.describe();
  EXPECT_TRUE(contains(nospace.err, small + "/a.")) << nospace.describe();
  EXPECT_TRUE(contains(nospace.err, "No space left on device")) << nospace.describe();
  EXPECT_TRUE(left.empty()) << "left " << *left.begin();
}

}  // namespace
}  // namespace gridlight::test
