#pragma once
// One exception type for everything a user can get wrong (files, scene keys,
// devices). Its message is one line that names the file or key and the
// problem; only main() turns it into an exit code.
#include <stdexcept>
#include <string>

namespace gridlight {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// Where a run failed because of the machine, not the input (no OpenCL device,
// kernel build failure, out of device memory).
class DeviceError : public std::runtime_error {
 public:
  explicit DeviceError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace gridlight
