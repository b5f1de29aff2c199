// pbf-bench-roofline [PARTICLES] [FRAMES]: how far each solver kernel is from the device's roof.
//
// Measures the device's peak fp32 rate (independent FMA chains on float8) and its streaming
// bandwidth (a triad over arrays far larger than any cache), then runs the accuracy benchmark's
// block in a tank (pbf bench) for FRAMES frames at PARTICLES (default 100,000) with OpenCL
// profiling, and prints for each kernel: time per launch, the flops and streamed bytes a particle
// costs (counted from kernels/*.cl per neighbor and per candidate, the mean neighbor count measured
// on the frame), and the achieved GFLOP/s and GB/s against the peaks. Streamed bytes are each
// array read or written once per particle or per neighbor slot; gathers of neighbors' data are
// assumed to hit cache (sorted by cell), so a kernel far under both roofs is bound by something
// else: latency, gathers, branches, or the code PoCL generates.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "pbf/cl.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"

namespace {

using namespace pbf;

const char* const kProbe = R"CL(
__kernel void fma_peak(__global float* out, int iterations, float b, float c) {
  const float g = (float)get_global_id(0);
  float8 a0 = g + (float8)(0, 1, 2, 3, 4, 5, 6, 7), a1 = a0 + 1.0f, a2 = a0 + 2.0f, a3 = a0 + 3.0f;
  float8 a4 = a0 + 4.0f, a5 = a0 + 5.0f, a6 = a0 + 6.0f, a7 = a0 + 7.0f;
  for (int k = 0; k < iterations; ++k) {
    a0 = fma(a0, b, c); a1 = fma(a1, b, c); a2 = fma(a2, b, c); a3 = fma(a3, b, c);
    a4 = fma(a4, b, c); a5 = fma(a5, b, c); a6 = fma(a6, b, c); a7 = fma(a7, b, c);
  }
  const float8 s = a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7;
  out[get_global_id(0)] = s.s0 + s.s1 + s.s2 + s.s3 + s.s4 + s.s5 + s.s6 + s.s7;
}
__kernel void triad(__global const float4* a, __global const float4* b, __global float4* c, float s) {
  const size_t i = get_global_id(0);
  c[i] = a[i] + s * b[i];
}
)CL";

double event_seconds(const cl::Event& e) {
  return 1e-9 * double(e.getProfilingInfo<CL_PROFILING_COMMAND_END>() - e.getProfilingInfo<CL_PROFILING_COMMAND_START>());
}

struct Peaks {
  double gflops = 0, gbytes = 0;
};

Peaks measure_peaks(ClContext& cl) {
  cl::Program program(cl.context(), kProbe);
  program.build({cl.device()});
  Peaks peaks;
  {
    cl::Kernel kernel(program, "fma_peak");
    const std::size_t items = 64 * 1024;
    const int iterations = 4096;
    cl::Buffer out(cl.context(), CL_MEM_WRITE_ONLY, items * sizeof(float));
    kernel.setArg(0, out);
    kernel.setArg(1, iterations);
    kernel.setArg(2, 0.999f);
    kernel.setArg(3, 0.001f);
    double best = 1e30;
    for (int r = 0; r < 4; ++r) {  // the first run compiles for the work-group size
      cl::Event e;
      cl.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(items), cl::NullRange, nullptr, &e);
      e.wait();
      if (r > 0) best = std::min(best, event_seconds(e));
    }
    peaks.gflops = double(items) * iterations * 8 * 8 * 2 / best / 1e9;
  }
  {
    cl::Kernel kernel(program, "triad");
    const std::size_t items = std::size_t(32) << 20;  // 3 arrays of 512 MiB
    const std::size_t bytes = items * 4 * sizeof(float);
    cl::Buffer a(cl.context(), CL_MEM_READ_ONLY, bytes), b(cl.context(), CL_MEM_READ_ONLY, bytes),
        c(cl.context(), CL_MEM_WRITE_ONLY, bytes);
    cl.queue().enqueueFillBuffer(a, 1.0f, 0, bytes);
    cl.queue().enqueueFillBuffer(b, 2.0f, 0, bytes);
    cl.queue().enqueueFillBuffer(c, 0.0f, 0, bytes);
    kernel.setArg(0, a);
    kernel.setArg(1, b);
    kernel.setArg(2, c);
    kernel.setArg(3, 3.0f);
    double best = 1e30;
    for (int r = 0; r < 4; ++r) {
      cl::Event e;
      cl.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(items), cl::NullRange, nullptr, &e);
      e.wait();
      if (r > 0) best = std::min(best, event_seconds(e));
    }
    peaks.gbytes = 3.0 * double(bytes) / best / 1e9;
  }
  return peaks;
}

/// Mean neighbors within h (self excluded) and candidates examined (the 27 cells of side h) per
/// particle, on the host over a frame's positions.
void neighbor_counts(const ParticleFrame& frame, double h, double& neighbors, double& candidates) {
  const std::size_t n = frame.size();
  auto cell_of = [&](std::size_t i, int axis) { return static_cast<long>(std::floor(frame.positions[3 * i + axis] / h)); };
  auto key = [](long x, long y, long z) { return (x * 73856093L) ^ (y * 19349663L) ^ (z * 83492791L); };
  std::unordered_multimap<long, std::size_t> cells;
  cells.reserve(n);
  for (std::size_t i = 0; i < n; ++i) cells.emplace(key(cell_of(i, 0), cell_of(i, 1), cell_of(i, 2)), i);
  double within = 0, examined = 0;
  const std::size_t stride = std::max<std::size_t>(1, n / 20000);  // a sample is enough for a mean
  std::size_t sampled = 0;
  for (std::size_t i = 0; i < n; i += stride, ++sampled) {
    const long cx = cell_of(i, 0), cy = cell_of(i, 1), cz = cell_of(i, 2);
    for (long z = cz - 1; z <= cz + 1; ++z)
      for (long y = cy - 1; y <= cy + 1; ++y)
        for (long x = cx - 1; x <= cx + 1; ++x) {
          const auto range = cells.equal_range(key(x, y, z));
          for (auto it = range.first; it != range.second; ++it) {
            const std::size_t j = it->second;
            if (cell_of(j, 0) != x || cell_of(j, 1) != y || cell_of(j, 2) != z) continue;  // a hash collision
            ++examined;
            double r2 = 0;
            for (int a = 0; a < 3; ++a) {
              const double d = frame.positions[3 * i + a] - frame.positions[3 * j + a];
              r2 += d * d;
            }
            if (j != i && r2 < h * h) ++within;
          }
        }
  }
  neighbors = within / sampled;
  candidates = examined / sampled;
}

/// Flops and streamed bytes a particle costs in one launch, with n neighbors and c candidates.
struct Cost {
  double flops, bytes;
};
std::map<std::string, Cost> kernel_costs(double n, double c) {
  // Counted from kernels/solver.cl and grid.cl: + - * and compares as 1 flop, rsqrt, sqrt and
  // division as 1; float4 loads and stores as 16 bytes, indices and scalars as 4, a neighbor
  // list's header as 8 and each of its slots as 2.
  return {
      {"find_neighbors", {8 * c, 16 + 8 + 2 * n}},                               // r, r2, test; list written
      {"compute_lambda", {36 * n + 30, 16 + 8 + 2 * n + 4 + 4 + 16}},          // spiky and its gradient
      {"compute_delta_p", {41 * n + 15, 16 + 8 + 2 * n + 4 * n + 16 + 4 + 16}},  // spiky again, poly6, s_corr; lambda_j
      {"apply_delta_p", {12, 16 + 16 + 16}},
      {"apply_delta_p_accelerated", {18, 16 + 16 + 16 + 16 + 16}},
      {"predict_positions", {12, 16 + 16 + 16 + 16}},
      {"update_velocity", {7, 16 + 16 + 16 + 16}},
      {"compute_vorticity", {35 * n, 16 + 16 + 8 + 2 * n + 16}},
      {"apply_vorticity_and_viscosity", {45 * n + 30, 16 + 16 + 16 + 8 + 2 * n + 16}},
      {"reduce_solver_error", {8, 4 + 16}},
  };
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::size_t particles = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 100000;
    const int frames = argc > 2 ? std::atoi(argv[2]) : 6;
    if (particles < 1000 || frames < 1) {
      std::fprintf(stderr, "usage: pbf-bench-roofline [PARTICLES >= 1000] [FRAMES >= 1]\n");
      return 2;
    }
    ClContext cl("", true);
    const Peaks peaks = measure_peaks(cl);
    std::printf("%s: peak %.1f GFLOP/s fp32 (FMA chains on float8), %.1f GB/s streaming (triad)\n",
                cl.info().name.c_str(), peaks.gflops, peaks.gbytes);

    const Scene scene = block_in_tank(particles);  // pbf bench's, at the default solver
    Solver solver(scene, cl);
    solver.advance_frame();  // kernels compiled, the collapse under way
    solver.read_frame(1);
    solver.profile().clear();
    const SolverTotals before = solver.totals();
    for (int f = 0; f < frames; ++f) solver.advance_frame();
    const ParticleFrame frame = solver.read_frame(frames + 1);
    double n = 0, c = 0;
    neighbor_counts(frame, scene.solver.kernel_radius, n, c);
    const double count = static_cast<double>(solver.num_particles());
    const double steps = double(solver.totals().steps - before.steps);
    const double iterations = double(solver.totals().iterations - before.iterations);
    std::printf("%zu particles, %d frames profiled: %.0f steps, %.2f iterations a step; %.1f neighbors and %.0f "
                "candidates a particle\n\n",
                solver.num_particles(), frames, steps, iterations / std::max(1.0, steps), n, c);

    const auto costs = kernel_costs(n, c);
    double total = 0;
    for (const auto& [name, seconds] : solver.profile().seconds()) total += seconds;
    std::printf("%-30s %6s %9s %10s %9s %9s %7s %9s %7s\n", "kernel", "share", "launches", "ms/launch", "flop/p",
                "byte/p", "GFLOP/s", "of peak", "GB/s");
    for (const auto& [name, seconds] : solver.profile().seconds()) {
      const double launches = static_cast<double>(solver.profile().launches().at(name));
      const double per_launch = seconds / launches;
      const auto it = costs.find(name);
      if (it == costs.end()) {
        std::printf("%-30s %5.1f%% %9.0f %10.3f\n", name.c_str(), 100 * seconds / total, launches, 1e3 * per_launch);
        continue;
      }
      const double gflops = it->second.flops * count / per_launch / 1e9, gbytes = it->second.bytes * count / per_launch / 1e9;
      std::printf("%-30s %5.1f%% %9.0f %10.3f %9.0f %9.0f %7.2f %8.1f%% %7.2f  (%.1f%% of streaming)\n", name.c_str(),
                  100 * seconds / total, launches, 1e3 * per_launch, it->second.flops, it->second.bytes, gflops,
                  100 * gflops / peaks.gflops, gbytes, 100 * gbytes / peaks.gbytes);
    }
    std::printf("\ndevice time %.3f s over %.0f steps: %.2f ms a step, %.3g particle-steps/s of device time\n", total,
                steps, 1e3 * total / std::max(1.0, steps), count * steps / total);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pbf-bench-roofline: %s\n", e.what());
    return 1;
  }
}
