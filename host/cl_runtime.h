#pragma once
// The OpenCL layer: device discovery and choice, program builds from the
// embedded kernels (cached per device, thread-safe), command queues, one
// error check for every call, and typed buffers.
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <CL/opencl.hpp>

#include "gridlight/device.h"
#include "gridlight/error.h"

namespace gridlight {

// Throws DeviceError "<call> failed for <what>: <CL error name> (<code>)"
// when err is not CL_SUCCESS.
void cl_check(cl_int err, const char* call, const std::string& what = "");
const char* cl_error_name(cl_int err);

// One device and its context, shared by every queue on it.
class ClRuntime {
 public:
  explicit ClRuntime(const DeviceOptions& options = {});

  const DeviceInfo& info() const { return info_; }
  cl::Context& context() { return context_; }
  cl::Device& device() { return device_; }
  const DeviceOptions& options() const { return options_; }

  // Builds (once per name + options, under a lock: safe from any thread) the
  // embedded kernel file `name` (kernels/<name>.cl). On failure throws
  // DeviceError carrying the device, the options and the full build log;
  // a failed build is not cached.
  cl::Program program(const std::string& name, const std::string& options = "");
  // A new kernel object (kernel objects are not shared: each caller sets its
  // own arguments).
  cl::Kernel kernel(const std::string& program_name, const std::string& kernel_name,
                    const std::string& options = "");

  // Throws DeviceError when a buffer of `bytes` cannot fit the device.
  void check_alloc(uint64_t bytes, const std::string& what) const;
  // "<device> allows X MiB per buffer (Y MiB in all)[, capped by VAR=N]": for messages.
  std::string memory_note() const;

  // Every enqueue (transfer or launch) calls this first: the test hook of
  // DeviceOptions::fail_enqueue_at fails the Nth one. set_fail_enqueue_at
  // (tests) sets N again and restarts the count.
  void count_enqueue(const char* call, const std::string& what);
  void set_fail_enqueue_at(uint64_t n);
  uint64_t enqueues() const { return enqueues_.load(); }

 private:
  DeviceOptions options_;
  DeviceInfo info_;
  uint64_t memory_cap_ = 0;  // bytes; 0: none
  cl::Device device_;
  cl::Context context_;
  std::mutex programs_mutex_;
  std::map<std::string, cl::Program> programs_;
  std::atomic<uint64_t> enqueues_{0};
  std::atomic<uint64_t> fail_enqueue_at_{0};
};

// An in-order command queue on a runtime: every transfer and launch goes
// through one. A renderer owns its queue, so renderers on different threads
// never share one.
class ClQueue {
 public:
  explicit ClQueue(ClRuntime& rt);
  ClRuntime& runtime() { return rt_; }
  const DeviceInfo& info() const { return rt_.info(); }
  cl::CommandQueue& queue() { return queue_; }
  // Waits for everything enqueued; `what` names the work in an error.
  void finish(const std::string& what);

 private:
  ClRuntime& rt_;
  cl::CommandQueue queue_;
};

// A device buffer of `count` elements of T.
template <class T>
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  DeviceBuffer(ClQueue& q, size_t count, const std::string& what, cl_mem_flags flags = CL_MEM_READ_WRITE)
      : count_(count) {
    const size_t bytes = std::max<size_t>(1, count) * sizeof(T);
    q.runtime().check_alloc(bytes, what);
    cl_int err = CL_SUCCESS;
    buffer_ = cl::Buffer(q.runtime().context(), flags, bytes, nullptr, &err);
    cl_check(err, "clCreateBuffer", what);
  }
  DeviceBuffer(ClQueue& q, const std::vector<T>& host, const std::string& what,
               cl_mem_flags flags = CL_MEM_READ_WRITE)
      : DeviceBuffer(q, host.size(), what, flags) {
    if (!host.empty()) upload(q, host, what);
  }
  void upload(ClQueue& q, const std::vector<T>& host, const std::string& what) {
    q.runtime().count_enqueue("clEnqueueWriteBuffer", what);
    cl_check(q.queue().enqueueWriteBuffer(buffer_, CL_TRUE, 0, std::min(host.size(), count_) * sizeof(T), host.data()),
             "clEnqueueWriteBuffer", what);
  }
  // host into elements [first, first + host.size()).
  void upload_at(ClQueue& q, const std::vector<T>& host, size_t first, const std::string& what) {
    if (host.empty()) return;
    if (first + host.size() > count_) cl_check(CL_INVALID_VALUE, "clEnqueueWriteBuffer (past the end)", what);
    q.runtime().count_enqueue("clEnqueueWriteBuffer", what);
    cl_check(q.queue().enqueueWriteBuffer(buffer_, CL_TRUE, first * sizeof(T), host.size() * sizeof(T), host.data()),
             "clEnqueueWriteBuffer", what);
  }
  std::vector<T> download(ClQueue& q, const std::string& what) const {
    std::vector<T> host(count_);
    if (count_) q.runtime().count_enqueue("clEnqueueReadBuffer", what);
    if (count_)
      cl_check(q.queue().enqueueReadBuffer(buffer_, CL_TRUE, 0, count_ * sizeof(T), host.data()),
               "clEnqueueReadBuffer", what);
    return host;
  }
  void fill(ClQueue& q, const T& value, const std::string& what) {
    if (count_) q.runtime().count_enqueue("clEnqueueFillBuffer", what);
    if (count_)
      cl_check(q.queue().enqueueFillBuffer(buffer_, value, 0, count_ * sizeof(T)), "clEnqueueFillBuffer", what);
  }
  // At least `count` elements: reallocated (the old buffer freed first, its
  // contents lost) only when smaller; a buffer reused so is never shrunk.
  void grow(ClQueue& q, size_t count, const std::string& what, cl_mem_flags flags = CL_MEM_READ_WRITE) {
    if (count_ >= count && buffer_()) return;
    *this = DeviceBuffer();
    *this = DeviceBuffer(q, count, what, flags);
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
  if (err != CL_SUCCESS) cl_check(err, ("clSetKernelArg(" + std::to_string(index) + ")").c_str(), kernel_name);
}
template <class T>
void set_arg(cl::Kernel& kernel, cl_uint index, const DeviceBuffer<T>& value, const char* kernel_name) {
  set_arg(kernel, index, value.buffer(), kernel_name);
}

// Sets every argument of a kernel in order: set_args(k, "name", a0, a1, ...).
template <class... Args>
void set_args(cl::Kernel& kernel, const char* kernel_name, const Args&... args) {
  cl_uint index = 0;
  (set_arg(kernel, index++, args, kernel_name), ...);
}

// Builds one program from source; the single build path for every kernel.
cl::Program build_program(ClRuntime& rt, const std::string& name, const std::string& source,
                          const std::string& options);

// Local memory one work-group of `kernel` needs (CL_KERNEL_LOCAL_MEM_SIZE).
uint64_t kernel_local_memory(ClRuntime& rt, const cl::Kernel& kernel, const char* kernel_name);

// " -DGL_SERIAL_WORK_GROUPS" for a device that runs a work-group's
// work-items one after another on one thread between barriers (PoCL's CPU
// devices), else "": the kernels' counts shared in a work-group then need no
// locked instruction (GL_GROUP_INC, kernels/shared/view.h).
std::string serial_work_groups_option(const DeviceInfo& info);

// Enqueues a 1D range of `global` items (rounded up to `local` when local > 0).
void run_1d(ClQueue& q, cl::Kernel& kernel, size_t global, size_t local, const char* kernel_name);

}  // namespace gridlight
