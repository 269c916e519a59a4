#pragma once
// What the command-line tool's commands share: usage errors, flag parsing,
// the environment variables, and the progress display. Only cli/main.cpp
// turns exceptions into exit codes.
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "gridlight/device.h"
#include "gridlight/renderer.h"

namespace gridlight::cli {

// The command line (or the environment) is wrong: exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using Args = std::vector<std::string>;

// One function per command (cli/<command>_command.cpp).
int render_command(const Args& args);
int info_command(const Args& args);
int devices_command(const Args& args);
int demo_command(const Args& args);
int bench_command(const Args& args);
int serve_command(const Args& args);

bool has_help(const Args& args);
// The value after flag args[i] (advancing i); UsageError when there is none.
std::string need_value(const Args& args, size_t& i);
// --device N: a device number.
int parse_device(const std::string& value);
// A whole number in [lo, hi] for `what` (a flag or variable name).
long parse_count(const std::string& what, const std::string& value, long lo, long hi);

// The GRIDLIGHT_* environment variables, each parsed strictly (UsageError
// naming the variable otherwise):
//   GRIDLIGHT_DEVICE=N              device number (when --device is not given)
//   GRIDLIGHT_DEVICE_MEMORY_MB=N    cap the device memory gridlight uses at N MiB
//   GRIDLIGHT_CL_OPTIONS=...        extra OpenCL build options (experiments)
//   GRIDLIGHT_WORKERS=N             persistent work-groups that take tiles
//   GRIDLIGHT_EXACT_QUADRATURE=2|4|8  Gauss points of the exact model
//   GRIDLIGHT_TEST_FAIL_ENQUEUE=N   test hook: the Nth OpenCL enqueue fails
struct Environment {
  DeviceOptions device;
  RenderOptions render;
};
using Getenv = std::function<const char*(const char*)>;
Environment read_environment(const Getenv& getenv = [](const char* name) { return std::getenv(name); });
// The environment's device options with --device applied (device < 0: not given).
DeviceOptions device_options(int device);

// SIGINT and SIGTERM: the first sets a flag that every Progress (and the
// --tf loop) reads, so that the work at hand is cancelled within a tile
// batch; the second gets the default action. interrupt_signal() is the
// signal caught (0: none).
void install_interrupt_handlers();
int interrupt_signal();
// Throws Cancelled when a signal was caught.
void check_interrupt();

// Percentage on stderr when it is a terminal; quiet otherwise. Returns
// false (cancelling the frame) once SIGINT or SIGTERM was caught.
class Progress {
 public:
  explicit Progress(bool enabled);
  bool operator()(double fraction);

 private:
  bool enabled_;
  int last_ = -1;
};

}  // namespace gridlight::cli
