// The malformed-input table of docs/malformed_inputs.md, kept current by
// this test (issue 11). Each row is a damaged file, a bad scene or value, or
// a machine fault, given to the real `gridlight` binary. For every row the
// test checks a non-zero exit, a one-line message naming the file or key,
// and that no output file was written. It then rebuilds the table and
// compares it with the one in the docs. Temporary folders read as DIR, the
// device's name as DEVICE, kernel build options as '...'. After a deliberate change of wording, run
//   GRIDLIGHT_UPDATE_DOCS=1 build/tests/test_host --gtest_filter='MalformedInputs.*'
// and commit docs/malformed_inputs.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "cli_helpers.h"
#include "gridlight/device.h"
#include "test_util.h"

namespace gridlight::test {
namespace {

namespace fs = std::filesystem;

struct Row {
  std::string tried;  // markdown: what was given
  std::function<std::vector<std::string>(const std::string& dir)> make;  // writes files, returns the arguments
  std::vector<std::string> env;
};

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  if (from.empty()) return s;
  for (size_t at = 0; (at = s.find(from, at)) != std::string::npos; at += to.size()) s.replace(at, from.size(), to);
  return s;
}

// The message: the first line gridlight itself wrote (OpenCL compilers print
// their own lines too).
std::string message_of(const std::string& err) {
  std::istringstream in(err);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("error: ", 0) == 0 || line.rfind("device error: ", 0) == 0 || line.rfind("gridlight: ", 0) == 0)
      return line;
  return err.substr(0, err.find('\n'));
}

// The built-in demo's files (Fortran records, little-endian, multi-block,
// float64, iblank), written once per row.
std::string demo_files(const std::string& dir) {
  const CliResult r = run_gridlight({"demo", "--write", dir + "/demo"});
  EXPECT_EQ(r.code, 0) << r.describe();
  return dir + "/demo";
}

std::vector<Row> rows() {
  auto render = [](const std::string& dir, std::vector<std::string> in) {
    std::vector<std::string> a = {"render"};
    a.insert(a.end(), in.begin(), in.end());
    a.insert(a.end(), {"-o", dir + "/out/image.exr", "--png", dir + "/out/image.png", "-q"});
    return a;
  };
  return {
      {"an empty grid file",
       [&](const std::string& d) {
         write_file(d + "/empty.xyz", "");
         return render(d, {d + "/empty.xyz"});
       }},
      {"a grid cut in half (the demo's grid)",
       [&](const std::string& d) {
         const std::string g = demo_files(d) + "/demo.xyz";
         const std::string b = read_file(g);
         write_file(g, b.substr(0, b.size() / 2));
         return render(d, {g, d + "/demo/demo.q"});
       }},
      {"a grid with iblank 8 bytes short",
       [&](const std::string& d) {
         const std::string g = demo_files(d) + "/demo.xyz";
         const std::string b = read_file(g);
         write_file(g, b.substr(0, b.size() - 8));
         return render(d, {g, d + "/demo/demo.q"});
       }},
      {"a grid with 5 % of its size in trailing bytes",
       [&](const std::string& d) {
         const std::string g = demo_files(d) + "/demo.xyz";
         const std::string b = read_file(g);
         write_file(g, b + std::string(b.size() / 20, '\x5a'));
         return render(d, {g, d + "/demo/demo.q"});
       }},
      {"a 2D grid",
       [&](const std::string& d) {
         write_file(d + "/flat.xyz", "1\n2 2\n0 1 0 1\n0 0 1 1\n");
         return render(d, {d + "/flat.xyz"});
       }},
      {"a NaN coordinate (ASCII grid)",
       [&](const std::string& d) {
         write_file(d + "/nan.xyz", "1\n2 2 2\n0 1 0 1 0 1 0 nan\n0 0 1 1 0 0 1 1\n0 0 0 0 1 1 1 1\n");
         return render(d, {d + "/nan.xyz"});
       }},
      {"an ASCII repeat count of 10^12",
       [&](const std::string& d) {
         write_file(d + "/repeat.xyz", "1\n2 2 2\n1000000000000*1.0\n");
         return render(d, {d + "/repeat.xyz"});
       }},
      {"a Q file for other dimensions",
       [&](const std::string& d) {
         const std::string dir = demo_files(d);
         write_file(d + "/one.xyz", "1\n2 2 2\n0 1 0 1 0 1 0 1\n0 0 1 1 0 0 1 1\n0 0 0 0 1 1 1 1\n");
         return render(d, {d + "/one.xyz", dir + "/demo.q"});
       }},
      {"a scene with an unknown key",
       [&](const std::string& d) {
         write_file(d + "/s.json", R"({"data": {"grid": "builtin:demo"}, "camera": {"zoom": 2}})");
         return render(d, {d + "/s.json"});
       }},
      {"a scene value of the wrong type",
       [&](const std::string& d) {
         write_file(d + "/s.json", R"({"data": {"grid": "builtin:demo"}, "image": {"width": "wide"}})");
         return render(d, {d + "/s.json"});
       }},
      {"an absurd image size",
       [&](const std::string& d) { return render(d, {"demo", "--set", "image.width=1000000000"}); }},
      {"a `--set` value that is not UTF-8, with `--write-scene`",
       [&](const std::string& d) {
         std::vector<std::string> a = render(d, {"demo", "--set", "data.format=\xff"});
         a.insert(a.end(), {"--write-scene", d + "/out/scene.json"});
         return a;
       }},
      {"a VTK legacy file cut short",
       [&](const std::string& d) {
         write_file(d + "/cut.vtk",
             "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n0 0 0 1 0 0 1 1 0\n");
         return render(d, {d + "/cut.vtk"});
       }},
      {"a .vtu that is not XML",
       [&](const std::string& d) {
         write_file(d + "/bad.vtu", "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid><Piece");
         return render(d, {d + "/bad.vtu"});
       }},
      {"a CGNS file whose ADF header is damaged",
       [&](const std::string& d) {
         write_file(d + "/bad.cgns",
             read_file(std::string(GRIDLIGHT_SOURCE_DIR) + "/tests/fuzz/corpus/cgns/crash-adf-os-size-assert.bin"));
         return render(d, {d + "/bad.cgns"});
       }},
      {"embedded geometry: a PLY header assimp would loop on",
       [&](const std::string& d) {
         write_file(d + "/bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty fl\nend_header\n0 0 0\n");
         write_file(d + "/s.json", R"({"data": {"grid": "builtin:demo"}, "geometry": [{"file": "bad.ply"}]})");
         return render(d, {d + "/s.json"});
       }},
      {"embedded geometry: an OBJ face index out of range",
       [&](const std::string& d) {
         write_file(d + "/bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
         write_file(d + "/s.json", R"({"data": {"grid": "builtin:demo"}, "geometry": [{"file": "bad.obj"}]})");
         return render(d, {d + "/s.json"});
       }},
      {"an output folder that does not exist",
       [&](const std::string& d) {
         return std::vector<std::string>{"render", "demo", "-o", d + "/missing/image.exr", "-q"};
       }},
      {"an output that is a device (`/dev/full`)",
       [&](const std::string&) { return std::vector<std::string>{"render", "demo", "-o", "/dev/full", "-q"}; }},
      {"a malformed `GRIDLIGHT_DEVICE_MEMORY_MB`",
       [&](const std::string& d) { return render(d, {"demo"}); },
       {"GRIDLIGHT_DEVICE_MEMORY_MB=lots"}},
      {"no OpenCL device (the ICD loader finds none)",
       [&](const std::string& d) { return render(d, {"demo"}); },
       {"OCL_ICD_VENDORS=/nonexistent", "OCL_ICD_FILENAMES="}},
      {"a kernel that fails to build (bad `GRIDLIGHT_CL_OPTIONS`)",
       [&](const std::string& d) { return render(d, {"demo"}); },
       {"GRIDLIGHT_CL_OPTIONS=-DGL_TILE=)"}},
      {"an OpenCL enqueue failing mid-frame (test hook)",
       [&](const std::string& d) { return render(d, {"demo"}); },
       {"GRIDLIGHT_TEST_FAIL_ENQUEUE=25"}},
      {"too little device memory even for one layer of cells (rendered in batches, double precision)",
       [&](const std::string& d) { return render(d, {"demo", "--set", "render.precision=double"}); },
       {"GRIDLIGHT_DEVICE_MEMORY_MB=1"}},
  };
}

std::string table_path() { return std::string(GRIDLIGHT_SOURCE_DIR) + "/docs/malformed_inputs.md"; }

const char* kBegin = "<!-- table: generated by tests/host/malformed_inputs_test.cpp -->";
const char* kEnd = "<!-- end of table -->";

TEST(MalformedInputs, EveryRowIsRefusedClearlyAndTheDocsTableIsCurrent) {
  const std::vector<DeviceInfo> devices = list_devices();
  const std::string device_name = devices.empty() ? "" : devices[0].name;
  std::string table = "| what was tried | exit | what gridlight answers |\n|---|---|---|\n";
  for (const Row& row : rows()) {
    SCOPED_TRACE(row.tried);
    const std::string dir = temp_dir();
    fs::create_directories(dir + "/out");
    const std::vector<std::string> args = row.make(dir);
    const CliResult r = run_gridlight(args, row.env);
    EXPECT_NE(r.code, 0) << r.describe();
    EXPECT_NE(r.code, 4) << "an internal error: " << r.describe();
    std::string msg = message_of(r.err);
    EXPECT_FALSE(msg.empty()) << r.describe();
    EXPECT_TRUE(dir_entries(dir + "/out").empty()) << "wrote " << *dir_entries(dir + "/out").begin();
    msg = replace_all(replace_all(msg, dir, "DIR"), device_name, "DEVICE");
    if (!devices.empty()) msg = replace_all(msg, " (" + devices[0].platform + ")", "");
    // Build options depend on the device (its local memory sets the chunk).
    const size_t opt = msg.find("with options '");
    if (opt != std::string::npos) {
      const size_t end = msg.find("'", opt + 14);
      if (end != std::string::npos) msg.replace(opt + 14, end - opt - 14, "...");
    }
    msg = replace_all(msg, "|", "\\|");
    table += "| " + row.tried + " | " + std::to_string(r.code) + " | `` " + msg + " `` |\n";
  }
  std::string doc = read_file(table_path());
  const size_t a = doc.find(kBegin), b = doc.find(kEnd);
  ASSERT_NE(a, std::string::npos) << "docs/malformed_inputs.md lacks the table markers";
  ASSERT_NE(b, std::string::npos);
  const std::string committed = doc.substr(a + std::strlen(kBegin) + 1, b - a - std::strlen(kBegin) - 1);
  if (const char* update = std::getenv("GRIDLIGHT_UPDATE_DOCS"); update && std::string(update) == "1") {
    doc.replace(a + std::strlen(kBegin) + 1, b - a - std::strlen(kBegin) - 1, table);
    write_file(table_path(), doc);
    return;
  }
  EXPECT_EQ(committed, table) << "docs/malformed_inputs.md is out of date: rerun with GRIDLIGHT_UPDATE_DOCS=1";
}

}  // namespace
}  // namespace gridlight::test
