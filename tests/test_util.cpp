#include "test_util.h"

// Under AddressSanitizer (GRIDLIGHT_SANITIZE): leaks inside Debian's
// libraries are not ours to fix. libcgns 3.4 leaks a few small blocks when a
// damaged file fails to open (cgi_read's error paths); assimp 5.2 keeps two
// objects it allocates on first use until exit.
extern "C" const char* __lsan_default_suppressions() { return "leak:libcgns.so\nleak:libassimp.so\n"; }

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace gridlight::test {
namespace fs = std::filesystem;

std::string shared_path(const std::string& rel) { return std::string(GRIDLIGHT_SHARED_DIR) + "/" + rel; }

bool shared_available() { return fs::exists(shared_path("data/plot3d/bluntfinxyz.bin")); }

namespace {
struct TempRoot {
  std::string path;
  TempRoot() {
    path = (fs::temp_directory_path() / ("gridlight_test_" + std::to_string(getpid()))).string();
    fs::create_directories(path);
  }
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
}  // namespace

std::string temp_dir() {
  static TempRoot root;
  static int counter = 0;
  std::string d = root.path + "/" + std::to_string(counter++);
  fs::create_directories(d);
  return d;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

ScopedEnv::ScopedEnv(const char* name, const char* value) : name_(name) {
  if (const char* old = std::getenv(name)) old_ = std::string(old);
  if (value) setenv(name, value, 1);
  else unsetenv(name);
}

ScopedEnv::~ScopedEnv() {
  if (old_) setenv(name_.c_str(), old_->c_str(), 1);
  else unsetenv(name_.c_str());
}
}  // namespace gridlight::test
