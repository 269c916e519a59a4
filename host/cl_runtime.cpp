#include "host/cl_runtime.h"

#include <algorithm>
#include <sstream>

#include "host/embedded_kernels.h"

namespace gridlight {

const char* cl_error_name(cl_int err) {
  switch (err) {
#define GL_CASE(x) \
  case x:          \
    return #x;
    GL_CASE(CL_SUCCESS)
    GL_CASE(CL_DEVICE_NOT_FOUND)
    GL_CASE(CL_DEVICE_NOT_AVAILABLE)
    GL_CASE(CL_COMPILER_NOT_AVAILABLE)
    GL_CASE(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    GL_CASE(CL_OUT_OF_RESOURCES)
    GL_CASE(CL_OUT_OF_HOST_MEMORY)
    GL_CASE(CL_BUILD_PROGRAM_FAILURE)
    GL_CASE(CL_INVALID_VALUE)
    GL_CASE(CL_INVALID_DEVICE)
    GL_CASE(CL_INVALID_CONTEXT)
    GL_CASE(CL_INVALID_COMMAND_QUEUE)
    GL_CASE(CL_INVALID_MEM_OBJECT)
    GL_CASE(CL_INVALID_PROGRAM)
    GL_CASE(CL_INVALID_PROGRAM_EXECUTABLE)
    GL_CASE(CL_INVALID_KERNEL_NAME)
    GL_CASE(CL_INVALID_KERNEL)
    GL_CASE(CL_INVALID_ARG_INDEX)
    GL_CASE(CL_INVALID_ARG_VALUE)
    GL_CASE(CL_INVALID_ARG_SIZE)
    GL_CASE(CL_INVALID_KERNEL_ARGS)
    GL_CASE(CL_INVALID_WORK_DIMENSION)
    GL_CASE(CL_INVALID_WORK_GROUP_SIZE)
    GL_CASE(CL_INVALID_WORK_ITEM_SIZE)
    GL_CASE(CL_INVALID_GLOBAL_OFFSET)
    GL_CASE(CL_INVALID_BUFFER_SIZE)
    GL_CASE(CL_INVALID_BUILD_OPTIONS)
    GL_CASE(CL_INVALID_OPERATION)
    GL_CASE(CL_PLATFORM_NOT_FOUND_KHR)
#undef GL_CASE
    default:
      return "unknown OpenCL error";
  }
}

void cl_check(cl_int err, const char* call, const std::string& kernel) {
  if (err == CL_SUCCESS) return;
  std::ostringstream m;
  m << call << " failed";
  if (!kernel.empty()) m << " for " << kernel;
  m << ": " << cl_error_name(err) << " (" << err << ")";
  if (err == CL_MEM_OBJECT_ALLOCATION_FAILURE || err == CL_OUT_OF_RESOURCES || err == CL_OUT_OF_HOST_MEMORY)
    m << " - the device ran out of memory; try a smaller image, fewer samples per pixel or a smaller tile";
  throw DeviceError(m.str());
}

namespace {

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\0' || s.back() == ' ' || s.back() == '\n')) s.pop_back();
  return s;
}

DeviceInfo describe(const cl::Platform& platform, const cl::Device& d, int index) {
  DeviceInfo info;
  info.index = index;
  info.platform = trim(platform.getInfo<CL_PLATFORM_NAME>());
  info.vendor = trim(d.getInfo<CL_DEVICE_VENDOR>());
  info.name = trim(d.getInfo<CL_DEVICE_NAME>());
  info.version = trim(d.getInfo<CL_DEVICE_VERSION>());
  info.driver = trim(d.getInfo<CL_DRIVER_VERSION>());
  cl_device_type type = d.getInfo<CL_DEVICE_TYPE>();
  info.is_cpu = (type & CL_DEVICE_TYPE_CPU) != 0;
  info.type = info.is_cpu ? "CPU" : (type & CL_DEVICE_TYPE_GPU) ? "GPU" : "accelerator";
  info.compute_units = d.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
  info.global_mem = d.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
  info.local_mem = d.getInfo<CL_DEVICE_LOCAL_MEM_SIZE>();
  info.max_alloc = d.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
  info.max_work_group = d.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
  info.fp64 = d.getInfo<CL_DEVICE_DOUBLE_FP_CONFIG>() != 0;
  return info;
}

struct Found {
  DeviceInfo info;
  cl::Device device;
};

std::vector<Found> find_all() {
  std::vector<Found> all;
  std::vector<cl::Platform> platforms;
  if (cl::Platform::get(&platforms) != CL_SUCCESS) return all;
  for (auto& p : platforms) {
    std::vector<cl::Device> devices;
    if (p.getDevices(CL_DEVICE_TYPE_ALL, &devices) != CL_SUCCESS) continue;
    for (auto& d : devices) all.push_back({describe(p, d, int(all.size())), d});
  }
  return all;
}

}  // namespace

std::vector<DeviceInfo> list_devices() {
  std::vector<DeviceInfo> out;
  for (auto& f : find_all()) out.push_back(f.info);
  return out;
}

ClRuntime::ClRuntime(const DeviceOptions& options) : options_(options), fail_enqueue_at_(options.fail_enqueue_at) {
  std::vector<Found> all = find_all();
  if (all.empty())
    throw DeviceError(
        "no OpenCL device found: install an OpenCL driver (on Debian: apt-get install pocl-opencl-icd) "
        "and check `gridlight devices`");
  const int index = options.index;
  if (index < 0 || index >= int(all.size()))
    throw DeviceError(options.index_source + ": device " + std::to_string(index) + " does not exist; there are " +
                      std::to_string(all.size()) + " (see `gridlight devices`)");
  info_ = all[size_t(index)].info;
  device_ = all[size_t(index)].device;
  if (options.memory_cap_mib > 0) {
    memory_cap_ = options.memory_cap_mib * 1024 * 1024;
    info_.global_mem = std::min(info_.global_mem, memory_cap_);
    info_.max_alloc = std::min(info_.max_alloc, memory_cap_);
  }
  cl_int err = CL_SUCCESS;
  context_ = cl::Context(device_, nullptr, nullptr, nullptr, &err);
  cl_check(err, "clCreateContext");
}

cl::Program ClRuntime::program(const std::string& name, const std::string& options) {
  const std::string key = name + "|" + options;
  std::lock_guard<std::mutex> lock(programs_mutex_);
  auto it = programs_.find(key);
  if (it != programs_.end()) return it->second;
  const EmbeddedKernel* src = nullptr;
  for (auto& k : embedded_kernels())
    if (k.name == name) src = &k;
  if (!src) throw DeviceError("no embedded kernel file kernels/" + name + ".cl");
  cl::Program built = build_program(*this, name, src->source, options);
  programs_.emplace(key, built);
  return built;
}

cl::Program build_program(ClRuntime& rt, const std::string& name, const std::string& source,
                          const std::string& options) {
  cl_int err = CL_SUCCESS;
  cl::Program prog(rt.context(), source, false, &err);
  cl_check(err, "clCreateProgramWithSource", "kernels/" + name + ".cl");
  const std::string& extra = rt.options().build_options;
  const std::string opts = options + " -cl-std=CL1.2" + (extra.empty() ? std::string() : " " + extra);
  err = prog.build(std::vector<cl::Device>{rt.device()}, opts.c_str());
  if (err != CL_SUCCESS) {
    std::string log;
    prog.getBuildInfo(rt.device(), CL_PROGRAM_BUILD_LOG, &log);
    throw DeviceError("building kernels/" + name + ".cl failed on " + rt.info().name + " (" + rt.info().platform +
                      ") with options '" + opts + "': " + cl_error_name(err) + "\n--- build log ---\n" + trim(log));
  }
  return prog;
}

cl::Kernel ClRuntime::kernel(const std::string& program_name, const std::string& kernel_name,
                             const std::string& options) {
  cl_int err = CL_SUCCESS;
  cl::Kernel k(program(program_name, options), kernel_name.c_str(), &err);
  cl_check(err, "clCreateKernel", kernel_name);
  return k;
}

std::string ClRuntime::memory_note() const {
  std::ostringstream m;
  m << info_.name << " allows " << info_.max_alloc / (1024.0 * 1024.0) << " MiB per buffer ("
    << info_.global_mem / (1024.0 * 1024.0) << " MiB in all)";
  if (memory_cap_) m << ", capped by " << options_.memory_cap_source << "=" << memory_cap_ / (1024 * 1024);
  return m.str();
}

void ClRuntime::check_alloc(uint64_t bytes, const std::string& what) const {
  if (bytes > info_.max_alloc || bytes > info_.global_mem) {
    std::ostringstream m;
    m << "too little device memory for " << what << ": needs " << bytes / (1024.0 * 1024.0) << " MiB in one buffer, "
      << memory_note();
    throw DeviceError(m.str());
  }
}

ClQueue::ClQueue(ClRuntime& rt) : rt_(rt) {
  cl_int err = CL_SUCCESS;
  queue_ = cl::CommandQueue(rt.context(), rt.device(), 0, &err);
  cl_check(err, "clCreateCommandQueue");
}

void ClQueue::finish(const std::string& what) { cl_check(queue_.finish(), "clFinish", what); }

uint64_t kernel_local_memory(ClRuntime& rt, const cl::Kernel& kernel, const char* kernel_name) {
  cl_ulong bytes = 0;
  cl_check(kernel.getWorkGroupInfo(rt.device(), CL_KERNEL_LOCAL_MEM_SIZE, &bytes),
           "clGetKernelWorkGroupInfo(CL_KERNEL_LOCAL_MEM_SIZE)", kernel_name);
  return uint64_t(bytes);
}

void ClRuntime::count_enqueue(const char* call, const std::string& what) {
  const uint64_t at = fail_enqueue_at_.load();
  const uint64_t n = ++enqueues_;
  if (at != 0 && n == at)
    cl_check(CL_OUT_OF_RESOURCES, call,
             what + " [failure injected at enqueue " + std::to_string(n) + " by " + options_.fail_enqueue_source + "]");
}

void ClRuntime::set_fail_enqueue_at(uint64_t n) {
  enqueues_ = 0;
  fail_enqueue_at_ = n;
}

std::string serial_work_groups_option(const DeviceInfo& info) {
  const bool serial = info.is_cpu && info.platform.find("Portable Computing Language") != std::string::npos;
  return serial ? " -DGL_SERIAL_WORK_GROUPS" : "";
}

void run_1d(ClQueue& q, cl::Kernel& kernel, size_t global, size_t local, const char* kernel_name) {
  if (global == 0) return;
  q.runtime().count_enqueue("clEnqueueNDRangeKernel", kernel_name);
  if (local > 0) global = (global + local - 1) / local * local;
  cl_check(q.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(global),
                                          local > 0 ? cl::NDRange(local) : cl::NullRange),
           "clEnqueueNDRangeKernel", kernel_name);
}

Device::Device(const DeviceOptions& options) : runtime_(std::make_unique<ClRuntime>(options)) {}
Device::~Device() = default;
const DeviceInfo& Device::info() const { return runtime_->info(); }
std::string Device::describe() const { return info().name + " (" + info().platform + ")"; }

}  // namespace gridlight
