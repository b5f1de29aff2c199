#pragma once
// Runs single kernels on small inputs for the unit tests.
#include <random>
#include <algorithm>
#include <vector>

#include "pbf/cl.hpp"
#include "reference.hpp"
#include "solver/kernel_args.hpp"

namespace pbf::test {

inline ClContext& device() {
  static ClContext cl;  // the default device, as `pbf run` picks it
  return cl;
}

template <class T>
cl::Buffer upload(const std::vector<T>& data) {
  return cl::Buffer(device().context(), CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, std::max<std::size_t>(sizeof(T) * data.size(), 4),
                    const_cast<T*>(data.data()));
}

inline cl::Buffer upload_params(const PbfParams& p) {
  return cl::Buffer(device().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof(PbfParams), const_cast<PbfParams*>(&p));
}

template <class T>
std::vector<T> download(const cl::Buffer& b, std::size_t n) {
  std::vector<T> out(n);
  if (n) device().queue().enqueueReadBuffer(b, CL_TRUE, 0, sizeof(T) * n, out.data());
  return out;
}

/// The solver's kernels on the test device, their arguments bound as the solver binds them.
inline SolverKernels& kernels() {
  static SolverKernels k(device().program());
  return k;
}

/// Runs `k` (its arguments set) over `items` work-items and waits for it.
inline void run(cl::Kernel& k, std::size_t items) {
  const std::size_t wg = 64;
  device().queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange((items + wg - 1) / wg * wg), cl::NDRange(wg));
  device().queue().finish();
}

inline std::vector<float> to_float4(const std::vector<reference::V3>& v) {
  std::vector<float> out(4 * v.size(), 0.0f);
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int a = 0; a < 3; ++a) out[4 * i + a] = static_cast<float>(v[i][a]);
  return out;
}

/// Rounds through float so the reference sees exactly what the device sees.
inline std::vector<reference::V3> as_float(std::vector<reference::V3> v) {
  for (auto& x : v)
    for (double& c : x) c = static_cast<float>(c);
  return v;
}

inline std::vector<reference::V3> from_float4(const std::vector<float>& f) {
  std::vector<reference::V3> out(f.size() / 4);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {f[4 * i], f[4 * i + 1], f[4 * i + 2]};
  return out;
}

inline std::vector<reference::V3> random_points(std::size_t n, const reference::V3& lo, const reference::V3& hi,
                                                unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<reference::V3> pts(n);
  for (auto& p : pts)
    for (int a = 0; a < 3; ++a) p[a] = std::uniform_real_distribution<double>(lo[a], hi[a])(rng);
  return as_float(pts);
}

/// Neighbor lists as find_neighbors writes them (kernels/pbf_shared.h, neighbor_walk): per particle
/// a header (slots used | neighbors << 16, the index just before the first neighbor), and per
/// neighbor its step from the index before it in 16 bits (0 and two halves for a step of 2^16 or
/// more), in the layout the params' strides describe. Each list is put in rising order first, as
/// the device's are.
struct DeviceNeighborLists {
  std::vector<std::uint32_t> headers;  ///< two words a particle (cl_uint2)
  std::vector<std::uint16_t> slots;
};

inline DeviceNeighborLists device_neighbor_lists(const reference::Neighbors& nb, const PbfParams& p) {
  DeviceNeighborLists out{std::vector<std::uint32_t>(2 * nb.size(), 0),
                          std::vector<std::uint16_t>(nb.size() * p.max_neighbors, 0)};
  for (std::size_t i = 0; i < nb.size(); ++i) {
    std::vector<std::uint32_t> rising(nb[i].begin(), nb[i].end());
    std::sort(rising.begin(), rising.end());
    std::uint32_t used = 0, held = 0, last = rising.empty() ? 0 : rising[0] - 1;
    out.headers[2 * i + 1] = last;
    auto put = [&](std::uint32_t k, std::uint32_t value) {
      out.slots[i * p.neighbor_stride_i + k * p.neighbor_stride_k] = static_cast<std::uint16_t>(value);
    };
    for (std::uint32_t j : rising) {
      const std::uint32_t step = j - last, need = step < 0x10000u ? 1 : 3;
      if (used + need > p.max_neighbors) break;
      if (need == 1) {
        put(used, step);
      } else {
        put(used, 0);
        put(used + 1, step >> 16);
        put(used + 2, step & 0xFFFFu);
      }
      used += need;
      ++held;
      last = j;
    }
    out.headers[2 * i] = used | held << 16;
  }
  return out;
}

/// Particle i's neighbors in a device list, decoded.
inline std::vector<std::uint32_t> decode_neighbor_list(const DeviceNeighborLists& lists, std::size_t i,
                                                       const PbfParams& p) {
  std::vector<std::uint32_t> out;
  const std::uint32_t used = lists.headers[2 * i] & 0xFFFFu;
  std::uint32_t j = lists.headers[2 * i + 1];
  auto at = [&](std::uint32_t k) { return std::uint32_t{lists.slots[i * p.neighbor_stride_i + k * p.neighbor_stride_k]}; };
  for (std::uint32_t k = 0; k < used; ++k) {
    std::uint32_t step = at(k);
    if (step == 0) {
      step = at(k + 1) << 16 | at(k + 2);
      k += 2;
    }
    j += step;
    out.push_back(j);
  }
  return out;
}

}  // namespace pbf::test
