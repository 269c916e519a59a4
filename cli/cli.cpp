
#include "cli.h"

#include "gridlight/error.h"

#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>

namespace gridlight::cli {

bool has_help(const Args& args) {
  for (auto& a : args)
    if (a == "-h" || a == "--help") return true;
  return false;
}

std::string need_value(const Args& args, size_t& i) {
  if (i + 1 >= args.size()) throw UsageError(args[i] + " needs a value");
  return args[++i];
}

long parse_count(const std::string& what, const std::string& value, long lo, long hi) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (value.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi)
    throw UsageError(what + ": must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) +
                     ", found '" + value + "'");
  return v;
}

int parse_device(const std::string& s) {
  char* end = nullptr;
  long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || v < 0 || v > 1000)
    throw UsageError("--device: expected a device number, found '" + s + "'");
  return int(v);
}

Environment read_environment(const Getenv& getenv) {
  Environment env;
  auto value = [&](const char* name) -> const char* {
    const char* v = getenv(name);
    return v && *v ? v : nullptr;  // an empty value is as good as none
  };
  if (const char* v = value("GRIDLIGHT_DEVICE")) {
    env.device.index = int(parse_count("GRIDLIGHT_DEVICE", v, 0, 1000));
    env.device.index_source = "GRIDLIGHT_DEVICE";
  }
  if (const char* v = value("GRIDLIGHT_DEVICE_MEMORY_MB")) {
    env.device.memory_cap_mib = uint64_t(parse_count("GRIDLIGHT_DEVICE_MEMORY_MB", v, 1, 1L << 40));
    env.device.memory_cap_source = "GRIDLIGHT_DEVICE_MEMORY_MB";
  }
  if (const char* v = value("GRIDLIGHT_CL_OPTIONS")) env.device.build_options = v;
  if (const char* v = value("GRIDLIGHT_WORKERS")) env.render.workers = uint32_t(parse_count("GRIDLIGHT_WORKERS", v, 1, 65536));
  if (const char* v = value("GRIDLIGHT_TEST_FAIL_ENQUEUE")) {
    env.device.fail_enqueue_at = uint64_t(parse_count("GRIDLIGHT_TEST_FAIL_ENQUEUE", v, 1, 1L << 40));
    env.device.fail_enqueue_source = "GRIDLIGHT_TEST_FAIL_ENQUEUE";
  }
  if (const char* v = value("GRIDLIGHT_EXACT_QUADRATURE")) {
    const long q = parse_count("GRIDLIGHT_EXACT_QUADRATURE", v, 2, 8);
    if (q != 2 && q != 4 && q != 8)
      throw UsageError(std::string("GRIDLIGHT_EXACT_QUADRATURE: must be 2, 4 or 8, found '") + v + "'");
    env.render.exact_quadrature = int(q);
  }
  return env;
}

DeviceOptions device_options(int device) {
  DeviceOptions d = read_environment().device;
  if (device >= 0) {
    d.index = device;
    d.index_source = "--device";
  }
  return d;
}

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_interrupt(int sig) {
  g_signal = sig;
  std::signal(sig, SIG_DFL);  // a second one ends the process at once
}
}  // namespace

void install_interrupt_handlers() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}

int interrupt_signal() { return int(g_signal); }

void check_interrupt() {
  if (g_signal) throw Cancelled();
}

Progress::Progress(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO)) {}

bool Progress::operator()(double f) {
  if (g_signal) {
    if (enabled_ && last_ >= 0) std::fprintf(stderr, "\n");
    return false;
  }
  if (!enabled_) return true;
  const int pct = int(f * 100);
  if (pct == last_) return true;
  last_ = pct;
  std::fprintf(stderr, "\rrendering %3d%%", pct);
  if (pct >= 100) std::fprintf(stderr, "\n");
  std::fflush(stderr);
  return true;
}

}  // namespace gridlight::cli
