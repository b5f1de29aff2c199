#pragma once
/// @file cl.hpp
/// @brief The OpenCL layer: device discovery, one context + in-order queue, program builds
/// with real file names in build logs, error names, and per-kernel profiling.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <CL/opencl.hpp>

#include "pbf/embedded_kernels.hpp"
#include "pbf/errors.hpp"

namespace pbf {

/// OpenCL's name for an error code, e.g. -5 -> "CL_OUT_OF_RESOURCES".
const char* cl_error_name(int code);

/// Turns a cl::Error into a DeviceError "<what>: <call> failed with <CL_NAME> (<code>)".
[[noreturn]] void throw_device_error(const cl::Error& e, const std::string& what);

struct DeviceInfo {
  std::string id;        ///< "P:D": platform index, device index, as `pbf devices` prints and --device takes
  std::string platform;
  std::string name;
  std::string type;      ///< "GPU", "CPU", "accelerator", ...
  std::string version;   ///< CL_DEVICE_VERSION
  std::string driver;    ///< CL_DRIVER_VERSION
  std::string platform_version;  ///< CL_PLATFORM_VERSION
  std::uint64_t global_memory = 0;
  std::uint64_t max_allocation = 0;
  std::uint32_t compute_units = 0;
  std::size_t max_work_group = 0;
  bool is_gpu = false;
};

/// Every device of every platform. Empty when no OpenCL platform is installed.
std::vector<DeviceInfo> list_devices();

/// Why there is no device, in one line for the user: no platform installed, a platform without
/// devices, or PoCL unable to write its kernel cache (a read-only HOME).
std::string no_device_reason();

/// The device `id` names ("P:D"), or, when id is empty, the first GPU, else the first device.
/// Throws InputError for an unknown id and DeviceError when there is no device at all.
DeviceInfo choose_device(const std::string& id);

/// One device, its context and one in-order queue (profiling enabled on request).
class ClContext {
 public:
  explicit ClContext(const std::string& device_id = {}, bool profiling = false);

  const DeviceInfo& info() const { return info_; }
  cl::Context& context() { return context_; }
  cl::Device& device() { return device_; }
  cl::CommandQueue& queue() { return queue_; }
  bool profiling() const { return profiling_; }

  /// Builds the embedded kernels/*.cl into one program (compiled once per context).
  /// Throws DeviceError carrying the build log, whose positions name the real .cl files.
  cl::Program& program();

  /// Builds a program from the given sources (kernels/ layout: .cl files plus headers they
  /// include). program() is this over the embedded kernels; tests use it on broken sources.
  cl::Program build_program(const std::vector<EmbeddedFile>& files);

 private:
  DeviceInfo info_;
  cl::Device device_;
  cl::Context context_;
  cl::CommandQueue queue_;
  cl::Program program_;
  bool built_ = false;
  bool profiling_ = false;
};

/// The work-group size to launch every kernel in `kernels` with: at most `wanted`, the device's
/// maximum and each kernel's own CL_KERNEL_WORK_GROUP_SIZE (registers and local memory lower it
/// below the device's), rounded down to a power of two; or the size a kernel's
/// reqd_work_group_size attribute fixes. Throws DeviceError when no size fits them all.
std::size_t work_group_for(const std::vector<cl::Kernel>& kernels, const cl::Device& device, std::size_t wanted);
/// The options every kernel program is built with (they change results: FMA contraction,
/// denormals), recorded in checkpoints.
const char* kernel_build_options();

/// The embedded sources as one program text: each .cl file preceded by `#line 1 "name.cl"`,
/// `#include "x.h"` of embedded headers expanded in place (once each) with #line markers.
std::string assemble_program_source(const std::vector<EmbeddedFile>& files);

/// Device time per kernel name, summed from profiling events. The kernel's function name is the
/// label, so what the benchmark prints is what grep finds in kernels/.
class KernelProfile {
 public:
  void record(const std::string& kernel, cl::Event event);
  /// Waits for the recorded events and adds their times into the totals.
  void collect();
  const std::map<std::string, double>& seconds() const { return seconds_; }
  const std::map<std::string, std::uint64_t>& launches() const { return launches_; }
  void clear();

 private:
  std::vector<std::pair<std::string, cl::Event>> pending_;
  std::map<std::string, double> seconds_;
  std::map<std::string, std::uint64_t> launches_;
};

}  // namespace pbf
