#pragma once
// The OpenCL layer: device discovery and choice, program builds from the
// embedded kernels, one error check for every call, and typed buffers.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <CL/opencl.hpp>

#include "io/error.h"

namespace gridlight {

struct DeviceInfo {
  int index = 0;  // position in list_devices(), across all platforms
  std::string platform, vendor, name, version, driver, type;
  uint32_t compute_units = 0;
  uint64_t global_mem = 0, local_mem = 0, max_alloc = 0;
  size_t max_work_group = 0;
  bool fp64 = false;
  bool is_cpu = false;
};

// Every OpenCL device of every platform, in platform order. Empty when the
// ICD loader finds none (no exception).
std::vector<DeviceInfo> list_devices();

// Throws DeviceError "<call> failed for kernel <kernel>: <CL error name> (<code>)"
// when err is not CL_SUCCESS.
void cl_check(cl_int err, const char* call, const std::string& kernel = "");
const char* cl_error_name(cl_int err);

class ClRuntime {
 public:
  // index < 0: the GRIDLIGHT_DEVICE environment variable if set, else device 0.
  // GRIDLIGHT_DEVICE_MEMORY_MB=N, when set, caps info().global_mem and
  // info().max_alloc at N MiB (to rehearse small devices and test the
  // out-of-memory path); check_alloc then names the variable.
  explicit ClRuntime(int index = -1);

  const DeviceInfo& info() const { return info_; }
  cl::Context& context() { return context_; }
  cl::CommandQueue& queue() { return queue_; }
  cl::Device& device() { return device_; }

  // Builds (once per name + options) the embedded kernel file `name`
  // (kernels/<name>.cl). On failure throws DeviceError carrying the device,
  // the options and the full build log.
  cl::Program& program(const std::string& name, const std::string& options = "");
  cl::Kernel kernel(const std::string& program_name, const std::string& kernel_name,
                    const std::string& options = "");

  // Throws DeviceError when a buffer of `bytes` cannot fit the device.
  void check_alloc(uint64_t bytes, const std::string& what) const;

 private:
  DeviceInfo info_;
  uint64_t memory_cap_ = 0;  // bytes from GRIDLIGHT_DEVICE_MEMORY_MB; 0: none
  cl::Device device_;
  cl::Context context_;
  cl::CommandQueue queue_;
  std::map<std::string, cl::Program> programs_;
};

// A device buffer of `count` elements of T.
template <class T>
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  DeviceBuffer(ClRuntime& rt, size_t count, const std::string& what,
               cl_mem_flags flags = CL_MEM_READ_WRITE)
      : count_(count) {
    const size_t bytes = std::max<size_t>(1, count) * sizeof(T);
    rt.check_alloc(bytes, what);
    cl_int err = CL_SUCCESS;
    buffer_ = cl::Buffer(rt.context(), flags, bytes, nullptr, &err);
    cl_check(err, "clCreateBuffer", what);
  }
  DeviceBuffer(ClRuntime& rt, const std::vector<T>& host, const std::string& what,
               cl_mem_flags flags = CL_MEM_READ_WRITE)
      : DeviceBuffer(rt, host.size(), what, flags) {
    if (!host.empty()) upload(rt, host, what);
  }
  void upload(ClRuntime& rt, const std::vector<T>& host, const std::string& what) {
    cl_check(rt.queue().enqueueWriteBuffer(buffer_, CL_TRUE, 0, std::min(host.size(), count_) * sizeof(T),
                                           host.data()),
             "clEnqueueWriteBuffer", what);
  }
  std::vector<T> download(ClRuntime& rt, const std::string& what) const {
    std::vector<T> host(count_);
    if (count_)
      cl_check(rt.queue().enqueueReadBuffer(buffer_, CL_TRUE, 0, count_ * sizeof(T), host.data()),
               "clEnqueueReadBuffer", what);
    return host;
  }
  void fill(ClRuntime& rt, const T& value, const std::string& what) {
    if (count_)
      cl_check(rt.queue().enqueueFillBuffer(buffer_, value, 0, count_ * sizeof(T)), "clEnqueueFillBuffer",
               what);
  }
  size_t size() const { return count_; }
  const cl::Buffer& buffer() const { return buffer_; }
  cl::Buffer& buffer() { return buffer_; }

 private:
  cl::Buffer buffer_;
  size_t count_ = 0;
};

// Sets argument `index` and names the kernel and argument on failure.
template <class T>
void set_arg(cl::Kernel& kernel, cl_uint index, const T& value, const char* kernel_name) {
  cl_int err = kernel.setArg(index, value);
  if (err != CL_SUCCESS)
    cl_check(err, ("clSetKernelArg(" + std::to_string(index) + ")").c_str(), kernel_name);
}
template <class T>
void set_arg(cl::Kernel& kernel, cl_uint index, const DeviceBuffer<T>& value, const char* kernel_name) {
  set_arg(kernel, index, value.buffer(), kernel_name);
}

// Builds one program from source; the single build path for every kernel.
cl::Program build_program(ClRuntime& rt, const std::string& name, const std::string& source,
                          const std::string& options);

// Sets every argument of a kernel in order: set_args(k, "name", a0, a1, ...).
template <class... Args>
void set_args(cl::Kernel& kernel, const char* kernel_name, const Args&... args) {
  cl_uint index = 0;
  (set_arg(kernel, index++, args, kernel_name), ...);
}

// Enqueues a 1D range of `global` items (rounded up to `local` when local > 0).
void run_1d(ClRuntime& rt, cl::Kernel& kernel, size_t global, size_t local, const char* kernel_name);

}  // namespace gridlight
