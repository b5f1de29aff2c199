#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "pbf/cl.hpp"

namespace pbf {

namespace {

std::string device_type_name(cl_device_type type) {
  if (type & CL_DEVICE_TYPE_GPU) return "GPU";
  if (type & CL_DEVICE_TYPE_CPU) return "CPU";
  if (type & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

struct FoundDevice {
  DeviceInfo info;
  cl::Device device;
};

std::vector<cl::Platform> find_platforms() {
  std::vector<cl::Platform> platforms;
  try {
    cl::Platform::get(&platforms);
  } catch (const cl::Error& e) {
    // An ICD loader with no platform installed reports CL_PLATFORM_NOT_FOUND_KHR: no devices.
    if (e.err() != CL_PLATFORM_NOT_FOUND_KHR) throw;
    platforms.clear();
  }
  return platforms;
}

/// `empty`, when given, receives the names of platforms that offer no device.
std::vector<FoundDevice> find_devices(std::vector<std::string>* empty = nullptr) {
  const std::vector<cl::Platform> platforms = find_platforms();
  std::vector<FoundDevice> found;
  for (std::size_t p = 0; p < platforms.size(); ++p) {
    std::vector<cl::Device> devices;
    try {
      platforms[p].getDevices(CL_DEVICE_TYPE_ALL, &devices);
    } catch (const cl::Error&) {
      devices.clear();  // a platform without devices: CL_DEVICE_NOT_FOUND
    }
    if (devices.empty() && empty) empty->push_back(platforms[p].getInfo<CL_PLATFORM_NAME>());
    for (std::size_t d = 0; d < devices.size(); ++d) {
      FoundDevice f;
      f.device = devices[d];
      DeviceInfo& i = f.info;
      i.id = std::to_string(p) + ":" + std::to_string(d);
      i.platform = platforms[p].getInfo<CL_PLATFORM_NAME>();
      i.name = devices[d].getInfo<CL_DEVICE_NAME>();
      const cl_device_type type = devices[d].getInfo<CL_DEVICE_TYPE>();
      i.type = device_type_name(type);
      i.is_gpu = (type & CL_DEVICE_TYPE_GPU) != 0;
      i.version = devices[d].getInfo<CL_DEVICE_VERSION>();
      i.driver = devices[d].getInfo<CL_DRIVER_VERSION>();
      i.platform_version = platforms[p].getInfo<CL_PLATFORM_VERSION>();
      i.global_memory = devices[d].getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
      i.max_allocation = devices[d].getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
      i.compute_units = devices[d].getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
      i.max_work_group = devices[d].getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
      found.push_back(std::move(f));
    }
  }
  return found;
}

FoundDevice find_device(const std::string& id) {
  std::vector<FoundDevice> all;
  try {
    all = find_devices();
  } catch (const cl::Error& e) {
    throw_device_error(e, "listing OpenCL devices");
  }
  if (all.empty()) throw DeviceError(no_device_reason());
  if (id.empty()) {
    auto gpu = std::find_if(all.begin(), all.end(), [](const FoundDevice& f) { return f.info.is_gpu; });
    return gpu != all.end() ? *gpu : all.front();
  }
  for (const FoundDevice& f : all)
    if (f.info.id == id) return f;
  std::string known;
  for (const FoundDevice& f : all) known += (known.empty() ? "" : ", ") + f.info.id;
  throw InputError("--device: expected one of " + known + " (see `pbf devices`), got \"" + id + "\"");
}

/// The folder PoCL keeps compiled kernels in (pocl_cache.c): POCL_CACHE_DIR, else
/// $XDG_CACHE_HOME/pocl, else $HOME/.cache/pocl. Empty when none of them is set.
std::string pocl_cache_folder() {
  if (const char* dir = std::getenv("POCL_CACHE_DIR"); dir && *dir) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::string(xdg) + "/pocl";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/pocl";
  return {};
}

}  // namespace

std::string no_device_reason() {
  std::vector<std::string> empty;
  try {
    find_devices(&empty);
  } catch (const cl::Error&) {
  }
  if (empty.empty())
    return "no OpenCL device found: no OpenCL platform is installed; install an OpenCL driver (on Debian: "
           "pocl-opencl-icd) and check `clinfo -l`";
  std::string names;
  for (const std::string& n : empty) names += (names.empty() ? "\"" : ", \"") + n + "\"";
  std::string reason = "no OpenCL device found: the platform " + names + " offers no device";
  // PoCL (the CPU driver) offers no device when it cannot create its kernel cache.
  const bool pocl = std::any_of(empty.begin(), empty.end(),
                                [](const std::string& n) { return n.find("Portable Computing Language") != std::string::npos; });
  const std::string cache = pocl_cache_folder();
  if (pocl && !cache.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(cache, ec);
    if (ec || ::access(cache.c_str(), W_OK) != 0) {
      const std::string why = ec ? ec.message() : std::strerror(errno);
      return reason + ": PoCL cannot write its kernel cache " + cache + " (" + why +
             "); make HOME writable or set POCL_CACHE_DIR to a writable folder";
    }
  }
  return reason + "; check `clinfo -l`";
}

std::vector<DeviceInfo> list_devices() {
  std::vector<DeviceInfo> infos;
  try {
    for (const FoundDevice& f : find_devices()) infos.push_back(f.info);
  } catch (const cl::Error& e) {
    throw_device_error(e, "listing OpenCL devices");
  }
  return infos;
}

DeviceInfo choose_device(const std::string& id) { return find_device(id).info; }

ClContext::ClContext(const std::string& device_id, bool profiling) : profiling_(profiling) {
  FoundDevice found = find_device(device_id);
  info_ = found.info;
  device_ = found.device;
  try {
    context_ = cl::Context(device_);
    queue_ = cl::CommandQueue(context_, device_, profiling ? CL_QUEUE_PROFILING_ENABLE : 0);
  } catch (const cl::Error& e) {
    throw_device_error(e, "creating an OpenCL context on " + info_.name);
  }
}

}  // namespace pbf
