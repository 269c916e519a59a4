#pragma once
// OpenCL devices: what is there, and one opened for rendering. A Device may
// be shared by several Renderers, also on several threads: each renderer has
// its own command queue, and compiled kernels are cached per device behind a
// lock.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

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

// How to open a device. The `*_source` strings say where a value came from
// (a flag, an environment variable) so that messages name it.
struct DeviceOptions {
  int index = 0;  // position in list_devices()
  std::string index_source = "--device";
  // When non-zero, caps the device's global memory and its largest buffer at
  // this many MiB (to rehearse small devices and the out-of-memory path).
  uint64_t memory_cap_mib = 0;
  std::string memory_cap_source = "memory cap";
  // Added to every kernel build (experiments, e.g. -DGL_EXPERIMENT_...).
  std::string build_options;
  // Test hook: when non-zero, the Nth transfer or kernel launch enqueued on
  // this device (counted from 1 over all its queues) fails as an OpenCL
  // CL_OUT_OF_RESOURCES would, so that the failure paths can be tested.
  uint64_t fail_enqueue_at = 0;
  std::string fail_enqueue_source = "fail_enqueue_at";
};

class ClRuntime;  // the OpenCL layer (host/cl_runtime.h)

class Device {
 public:
  // Throws DeviceError when no device exists, the index is out of range or
  // the context cannot be created.
  explicit Device(const DeviceOptions& options = {});
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  const DeviceInfo& info() const;
  std::string describe() const;  // "name (platform)"
  ClRuntime& runtime() { return *runtime_; }

 private:
  std::unique_ptr<ClRuntime> runtime_;
};

}  // namespace gridlight
