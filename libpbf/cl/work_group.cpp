/// @file work_group.cpp
/// @brief Work-group sizes every kernel of a launch set can run with on a device.
#include <algorithm>

#include "pbf/cl.hpp"

namespace pbf {

std::size_t work_group_for(const std::vector<cl::Kernel>& kernels, const cl::Device& device, std::size_t wanted) {
  std::size_t limit = std::max<std::size_t>(1, std::min(wanted, device.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>()));
  std::size_t required = 0;
  try {
    for (const cl::Kernel& k : kernels) {
      // Registers and local memory can hold a kernel below the device's maximum.
      limit = std::min(limit, k.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device));
      const std::size_t compiled = k.getWorkGroupInfo<CL_KERNEL_COMPILE_WORK_GROUP_SIZE>(device)[0];
      if (compiled == 0) continue;
      if (required != 0 && compiled != required)
        throw DeviceError("kernels of one launch set require different work-group sizes (" + std::to_string(required) +
                          " and " + std::to_string(compiled) + ")");
      required = compiled;
    }
  } catch (const cl::Error& e) {
    throw_device_error(e, "querying kernel work-group sizes");
  }
  if (required != 0) {  // reqd_work_group_size: that size or none
    if (required > limit)
      throw DeviceError("a kernel requires work-groups of " + std::to_string(required) + ", the device allows " +
                        std::to_string(limit));
    return required;
  }
  std::size_t size = 1;  // a power of two: global sizes are padded to a multiple of it
  while (size * 2 <= limit) size *= 2;
  return size;
}

}  // namespace pbf
