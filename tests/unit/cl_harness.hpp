#pragma once
// Runs single kernels on small inputs for the unit tests.
#include <random>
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

/// Neighbor lists in the layout the params' strides describe.
inline std::vector<std::uint32_t> device_neighbor_lists(const reference::Neighbors& nb, const PbfParams& p) {
  std::vector<std::uint32_t> out(nb.size() * p.max_neighbors, 0);
  for (std::size_t i = 0; i < nb.size(); ++i)
    for (std::size_t k = 0; k < nb[i].size() && k < p.max_neighbors; ++k)
      out[i * p.neighbor_stride_i + k * p.neighbor_stride_k] = nb[i][k];
  return out;
}

}  // namespace pbf::test
