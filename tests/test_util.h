#pragma once
// Helpers shared by the test binaries.
#include <string>

namespace gridlight::test {
// ../shared beside the checkout (CI has it), e.g. shared_path("data/plot3d/bluntfinxyz.bin").
std::string shared_path(const std::string& rel);
bool shared_available();
// A fresh directory under the system temp dir, removed when the process ends.
std::string temp_dir();
std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& bytes);
}  // namespace gridlight::test
