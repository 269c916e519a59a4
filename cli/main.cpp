// gridlight: the command-line tool. One file per command (cli/*_command.cpp);
// only this file decides exit codes.
#include <csignal>
#include <iostream>
#include <new>

#include "cli.h"
#include "gridlight/error.h"

using namespace gridlight;
using namespace gridlight::cli;

#if defined(__SANITIZE_ADDRESS__)
// The sanitizer build (GRIDLIGHT_SANITIZE): leaks inside Debian's libcgns 3.4
// (error paths) and assimp 5.2 (objects kept until exit) are not ours.
extern "C" const char* __lsan_default_suppressions() { return "leak:libcgns.so\nleak:libassimp.so\n"; }
#endif

namespace {

// Exit codes.
constexpr int kOk = 0;
constexpr int kInputError = 1;   // a file, scene key or value is wrong
constexpr int kUsageError = 2;   // the command line (or a GRIDLIGHT_* variable) is wrong
constexpr int kDeviceError = 3;  // no usable OpenCL device, kernel build failure, out of memory
constexpr int kInternalError = 4;

const char* kMainHelp =
    "gridlight - direct volume rendering of curvilinear and multi-block grids\n"
    "\n"
    "usage: gridlight COMMAND [options]\n"
    "\n"
    "commands:\n"
    "  render SCENE -o OUT.exr   render a scene file (or the word 'demo') to OpenEXR/PNG\n"
    "  render GRID [SOLUTION] -o OUT.png\n"
    "                            render data files with a scene made for them\n"
    "  info GRID [SOLUTION]      describe a Plot3D grid and its solution (or 'demo')\n"
    "  devices                   list OpenCL devices\n"
    "  demo --write DIR          write the built-in demo dataset as Plot3D plus a scene\n"
    "  bench SCENE [--repeat N]  time frames, view changes and re-composites: medians, peak memory\n"
    "  serve [SCENE]             serve the interactive page (rotate, edit the transfer function) to a\n"
    "                            browser; prints the URL to open\n"
    "\n"
    "Run 'gridlight COMMAND --help' for a command's options. Manual: docs/README.md.\n"
    "Exit codes: 0 success, 1 bad input (file, scene key or value), 2 bad command line or\n"
    "            environment variable, 3 OpenCL device problem (none, build failure, out of\n"
    "            memory), 4 internal error.\n"
    "Environment: GRIDLIGHT_DEVICE=N picks the OpenCL device when --device is not given;\n"
    "             GRIDLIGHT_DEVICE_MEMORY_MB, GRIDLIGHT_WORKERS, GRIDLIGHT_EXACT_QUADRATURE and\n"
    "             GRIDLIGHT_CL_OPTIONS are described in docs/commands.md.\n";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
    std::cout << kMainHelp;
    return args.empty() ? kUsageError : kOk;
  }
  const std::string cmd = args[0];
  args.erase(args.begin());
  install_interrupt_handlers();
  try {
    if (cmd == "render") return render_command(args);
    if (cmd == "info") return info_command(args);
    if (cmd == "devices") return devices_command(args);
    if (cmd == "demo") return demo_command(args);
    if (cmd == "bench") return bench_command(args);
    if (cmd == "serve") return serve_command(args);
    if (cmd == "--version") {
      std::cout << "gridlight 0.1.0\n";
      return kOk;
    }
    throw UsageError("unknown command '" + cmd + "' (try gridlight --help)");
  } catch (const Cancelled&) {
    const int sig = interrupt_signal();
    std::cerr << "gridlight: interrupted by " << (sig == SIGTERM ? "SIGTERM" : "SIGINT")
              << "; stopped, nothing more written\n";
    return 128 + (sig ? sig : SIGINT);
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
