/// @file rasterize.cpp
/// @brief Particles -> normalised SPH density (and mean velocity) on a sparse OpenVDB grid.
///
/// The density at a voxel centre x is the solver's SPH sum with the poly6 kernel of radius h,
///   rho(x) / rho_rest = sum_j W(x - x_j) / sum_lattice W,
/// i.e. the particle mass is the one that makes the rest lattice exactly rho_rest (so a resting
/// pool is 1 inside and 1/2 on its real surface, half a spacing above the top layer).
///
/// Parallel and deterministic by gathering rather than scattering: particles are binned by the
/// leaf node (8^3 voxels) that holds them, sorted by (leaf, particle index); then every leaf
/// node that some kernel can reach is filled by one task, which sums the particles of the
/// neighboring bins in a fixed order into a dense 8^3 buffer. No locks, no per-thread trees to
/// merge, and the same sums in the same order whatever the thread count.
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/Interpolation.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "pbf/surface.hpp"
#include "grid_util.hpp"
#include "poly6.hpp"

namespace pbf {
namespace {

using namespace surface_detail;

using openvdb::Coord;
using FloatLeaf = openvdb::FloatTree::LeafNodeType;
using VecLeaf = openvdb::Vec3STree::LeafNodeType;

constexpr int kLeafLog2 = FloatLeaf::LOG2DIM;  // 3: leaf nodes are 8^3 voxels
constexpr int kLeafDim = FloatLeaf::DIM;
constexpr int kLeafVoxels = FloatLeaf::SIZE;

// Leaf coordinates are packed into one key for sorting (grid_util.hpp). Particles are accepted
// within half of its range (about 4 million voxels either side of the origin on each axis),
// which leaves room for the kernel's reach.
using LeafKey = std::uint64_t;

LeafKey pack_key(std::int64_t lx, std::int64_t ly, std::int64_t lz) { return pack_cell(lx, ly, lz); }

Coord leaf_origin(LeafKey key) {
  const std::array<std::int64_t, 3> l = unpack_cell(key);
  return Coord(static_cast<openvdb::Int32>(l[0] * kLeafDim), static_cast<openvdb::Int32>(l[1] * kLeafDim),
               static_cast<openvdb::Int32>(l[2] * kLeafDim));
}

/// The particles sorted into bins, one per leaf node they lie in, positions in index space.
struct Bins {
  std::vector<LeafKey> keys;           ///< distinct leaf keys, ascending
  std::vector<std::uint32_t> starts;   ///< bin b is particles [starts[b], starts[b+1])
  std::vector<float> positions;        ///< 3 per particle, in bin order, voxel units
  std::vector<float> velocities;       ///< 3 per particle, in bin order; empty unless asked
  std::vector<float> weights;          ///< 1 per particle, in bin order; empty: all 1
  std::vector<float> metrics;          ///< 6 per particle (voxel units), in bin order; empty: spheres
  std::vector<float> reach;            ///< per bin, the largest kernel half-size of its particles (voxels)
};

/// What is splatted, in particle (id) order: centres in metres, optional weights and metrics.
struct SplatInput {
  const std::vector<float>& centres;
  const std::vector<float>* weights = nullptr;
  const std::vector<float>* metrics = nullptr;
  bool max_combine = false;  ///< each voxel keeps its largest kernel value instead of the sum
};

[[noreturn]] void throw_bad_position(std::size_t i, const ParticleFrame& frame) {
  throw InputError("frame " + std::to_string(frame.frame) + ": particle " + std::to_string(i) +
                   " has a position that is not finite or too far from the origin for the voxel size");
}

Bins bin_particles(const ParticleFrame& frame, const SplatInput& input, double voxel_size, bool with_velocity) {
  const std::vector<float>& centres = input.centres;
  const std::size_t n = centres.size() / 3;
  const double limit = static_cast<double>(kKeyBias / 2) * kLeafDim;
  struct Tagged {
    LeafKey key;
    std::uint32_t index;
    bool operator<(const Tagged& o) const { return key < o.key || (key == o.key && index < o.index); }
  };
  std::vector<Tagged> tagged(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      std::int64_t leaf[3];
      for (int a = 0; a < 3; ++a) {
        const double q = centres[3 * i + a] / voxel_size;
        if (!(std::abs(q) < limit)) throw_bad_position(i, frame);
        leaf[a] = static_cast<std::int64_t>(std::floor(q)) >> kLeafLog2;
      }
      tagged[i] = {pack_key(leaf[0], leaf[1], leaf[2]), static_cast<std::uint32_t>(i)};
    }
  });
  tbb::parallel_sort(tagged.begin(), tagged.end());

  Bins bins;
  bins.positions.resize(3 * n);
  if (with_velocity) bins.velocities.resize(3 * n);
  if (input.weights) bins.weights.resize(n);
  if (input.metrics) bins.metrics.resize(6 * n);

  const float metric_scale = static_cast<float>(voxel_size * voxel_size);  // 1/m^2 -> 1/voxel^2
  const bool have_velocity = with_velocity && frame.velocities.size() == 3 * n;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const std::size_t i = tagged[k].index;
      for (int a = 0; a < 3; ++a) {
        bins.positions[3 * k + a] = static_cast<float>(centres[3 * i + a] / voxel_size);
        // A velocity that is not finite counts as 0: it would spoil every voxel of its rows.
        if (with_velocity)
          bins.velocities[3 * k + a] =
              have_velocity && std::isfinite(frame.velocities[3 * i + a]) ? frame.velocities[3 * i + a] : 0.f;
      }
      if (input.weights) bins.weights[k] = (*input.weights)[i];

      if (input.metrics)
        for (int m = 0; m < 6; ++m) bins.metrics[6 * k + m] = (*input.metrics)[6 * i + m] * metric_scale;
    }
  });
  for (std::size_t k = 0; k < n; ++k) {
    if (k == 0 || tagged[k].key != tagged[k - 1].key) {
      bins.keys.push_back(tagged[k].key);
      bins.starts.push_back(static_cast<std::uint32_t>(k));
    }
  }
  bins.starts.push_back(static_cast<std::uint32_t>(n));
  return bins;
}

/// Every leaf within `reach` leaves of a non-empty bin: the leaves some kernel may touch.
std::vector<LeafKey> target_leaves(const Bins& bins, int reach) {
  std::vector<LeafKey> targets;
  targets.reserve(bins.keys.size() * (2 * reach + 1) * (2 * reach + 1) * (2 * reach + 1));
  for (LeafKey key : bins.keys) {
    const Coord o = leaf_origin(key);
    const std::int64_t l[3] = {o.x() >> kLeafLog2, o.y() >> kLeafLog2, o.z() >> kLeafLog2};
    for (int dx = -reach; dx <= reach; ++dx)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dz = -reach; dz <= reach; ++dz) targets.push_back(pack_key(l[0] + dx, l[1] + dy, l[2] + dz));
  }
  tbb::parallel_sort(targets.begin(), targets.end());
  targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
  return targets;
}

/// The kernel in voxel units: support radius, its square and the inverse square.
struct VoxelKernel {
  float radius;
  float radius2;
  float inv_radius2;
};

static_assert(kLeafDim % 4 == 0, "rows split into 4-lane vectors");

/// floor and ceil to int without a libm call (the splat does several per particle and leaf).
inline int floor_to_int(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}
inline int ceil_to_int(float x) {
  const int i = static_cast<int>(x);
  return i + (x > static_cast<float>(i));
}

/// Adds weight x t^3 (t clamped at 0) to one 8-voxel row of the leaf, 4 lanes at a time with
/// GCC's vector extension (SSE, NEON or scalar code), and, with velocity, w v to the three
/// velocity planes. Every lane of the row is computed: past a kernel's support t = +0, which
/// adds +0 (or -0) and leaves a sum as it was, bit for bit, so the rows need no remainder loop.
/// `t_of(lane0)` gives the four t - before the clamp - of lanes lane0..lane0+3.
template <bool kWithVelocity, bool kMax, class T>
inline void splat_row(float weight, const float* v, float* out, float* vel, T&& t_of) {
  for (int lane = 0; lane < kLeafDim; lane += 4) {
    const Float4 d = t_of(lane);
    const Float4 t = d > 0.f ? d : Float4{};
    const Float4 w = weight * (t * t * t);
    const Float4 o = load4(out + lane);
    if constexpr (kMax) store4(out + lane, w > o ? w : o);
    else store4(out + lane, o + w);
    if constexpr (kWithVelocity)
      for (int c = 0; c < 3; ++c) {
        float* plane = vel + c * kLeafVoxels + lane;
        store4(plane, load4(plane) + w * v[c]);
      }
  }
}

/// The voxel range [first, last] of the leaf at `lo` within `extent` of q per axis; false when
/// the box misses the leaf.
inline bool leaf_range(const float* q, const float* extent, const int* lo, int* first, int* last) {
  for (int a = 0; a < 3; ++a) {
    first[a] = std::max(lo[a], ceil_to_int(q[a] - extent[a]));
    last[a] = std::min(lo[a] + kLeafDim - 1, floor_to_int(q[a] + extent[a]));
    if (first[a] > last[a]) return false;
  }
  return true;
}

/// Adds one particle's (1 - r^2/h^2)^3 to the voxels of the leaf at `origin` inside its support.
/// Buffer offsets follow OpenVDB's leaf layout (z fastest), so a row along z is contiguous.
/// With velocity, also adds w * v into vel (three planes of one leaf each: x, y, z).
template <bool kWithVelocity, bool kMax = false>
void splat_particle(const float* q, const float* v, float weight, const Coord& origin, const VoxelKernel& k, float* acc,
                    float* vel) {
  const int lo[3] = {origin.x(), origin.y(), origin.z()};
  const float extent[3] = {k.radius, k.radius, k.radius};
  int first[3], last[3];
  if (!leaf_range(q, extent, lo, first, last)) return;
  // r^2/h^2 split per axis: a row is then a subtraction, a clamp and a cube per voxel.
  alignas(16) float ez[kLeafDim];
  for (int i = 0; i < kLeafDim; ++i) {
    const float dz = lo[2] + i - q[2];
    ez[i] = dz * dz * k.inv_radius2;
  }
  for (int x = first[0]; x <= last[0]; ++x) {
    const float dx = x - q[0];
    for (int y = first[1]; y <= last[1]; ++y) {
      const float dy = y - q[1];
      const float exy = 1.f - (dx * dx + dy * dy) * k.inv_radius2;
      if (exy <= 0) continue;
      const int row = ((x - lo[0]) << (2 * kLeafLog2)) | ((y - lo[1]) << kLeafLog2);
      splat_row<kWithVelocity, kMax>(weight, v, acc + row, kWithVelocity ? vel + row : nullptr,
                                     [&](int lane) { return exy - load4(ez + lane); });
    }
  }
}

/// Adds one ellipsoid, weight (1 - d^T M d)^3 for d = x - q, to the voxels of the leaf at
/// `origin` inside its bounding box `extent` (per axis half-size, voxels). Same layout and
/// rows as splat_particle: along z, d^T M d is a quadratic in dz.
template <bool kWithVelocity>
void splat_ellipsoid(const float* q, const float* v, float weight, const float* m, const float* extent,
                     const Coord& origin, float* acc, float* vel) {
  const int lo[3] = {origin.x(), origin.y(), origin.z()};
  int first[3], last[3];
  if (!leaf_range(q, extent, lo, first, last)) return;
  const float mxx = m[0], mxy = m[1], mxz = m[2], myy = m[3], myz = m[4], mzz = m[5];
  const float inv_mzz = 1.f / mzz;
  alignas(16) float dz[kLeafDim];
  for (int i = 0; i < kLeafDim; ++i) dz[i] = lo[2] + i - q[2];
  for (int x = first[0]; x <= last[0]; ++x) {
    const float dx = x - q[0];
    for (int y = first[1]; y <= last[1]; ++y) {
      const float dy = y - q[1];
      const float base = mxx * dx * dx + 2 * mxy * dx * dy + myy * dy * dy;
      const float lin = 2 * (mxz * dx + myz * dy);
      if (base - 0.25f * lin * lin * inv_mzz >= 1.f) continue;  // the row misses the ellipsoid
      const int row = ((x - lo[0]) << (2 * kLeafLog2)) | ((y - lo[1]) << kLeafLog2);
      splat_row<kWithVelocity, false>(weight, v, acc + row, kWithVelocity ? vel + row : nullptr, [&](int lane) {
        const Float4 d = load4(dz + lane);
        return 1.f - (base + d * (lin + mzz * d));
      });
    }
  }
}

/// Half-sizes of the box around {d : d^T M d <= 1}: sqrt of the diagonal of M^-1.
std::array<float, 3> ellipsoid_extent(const float* m, float fallback) {
  const double a = m[0], b = m[1], c = m[2], d = m[3], e = m[4], f = m[5];  // xx xy xz yy yz zz
  const double cof[3] = {d * f - e * e, a * f - c * c, a * d - b * b};   // diagonal cofactors
  const double det = a * cof[0] - b * (b * f - c * e) + c * (b * e - c * d);
  std::array<float, 3> extent{fallback, fallback, fallback};
  if (!(det > 0)) return extent;
  for (int k = 0; k < 3; ++k) extent[k] = static_cast<float>(std::sqrt(std::max(0.0, cof[k] / det)));
  return extent;
}

/// Splats every particle of the bins around one target leaf into dense buffers.
template <bool kWithVelocity>
void gather_leaf(const Bins& bins, const std::vector<float>& extents, bool max_combine, LeafKey target, int reach,
                 const VoxelKernel& k, float* acc, float* vel) {
  const Coord origin = leaf_origin(target);
  const std::int64_t l[3] = {origin.x() >> kLeafLog2, origin.y() >> kLeafLog2, origin.z() >> kLeafLog2};
  for (int dx = -reach; dx <= reach; ++dx)
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dz = -reach; dz <= reach; ++dz) {
        const LeafKey key = pack_key(l[0] + dx, l[1] + dy, l[2] + dz);
        const auto it = std::lower_bound(bins.keys.begin(), bins.keys.end(), key);
        if (it == bins.keys.end() || *it != key) continue;
        const std::size_t b = static_cast<std::size_t>(it - bins.keys.begin());
        // Particles of a bin |d| leaves away are more than 8 (|d| - 1) voxels from this leaf.
        const float gap = static_cast<float>(kLeafDim * (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) - 1));
        if (gap >= bins.reach[b]) continue;
        for (std::uint32_t p = bins.starts[b]; p < bins.starts[b + 1]; ++p) {
          const float* v = kWithVelocity ? &bins.velocities[3 * p] : nullptr;
          const float weight = bins.weights.empty() ? 1.f : bins.weights[p];
          if (max_combine)
            splat_particle<false, true>(&bins.positions[3 * p], v, weight, origin, k, acc, vel);
          else if (bins.metrics.empty())
            splat_particle<kWithVelocity>(&bins.positions[3 * p], v, weight, origin, k, acc, vel);
          else
            splat_ellipsoid<kWithVelocity>(&bins.positions[3 * p], v, weight, &bins.metrics[6 * p], &extents[3 * p],
                                           origin, acc, vel);
        }
      }
}

/// The filled leaves of one target: null when no kernel reached it.
struct LeafPair {
  FloatLeaf* density = nullptr;
  VecLeaf* velocity = nullptr;
};

template <bool kWithVelocity>
LeafPair fill_leaf(const Bins& bins, const std::vector<float>& extents, bool max_combine, LeafKey target, int reach,
                   const VoxelKernel& k, float norm) {
  std::array<float, kLeafVoxels> acc{};
  std::vector<float> vel(kWithVelocity ? 3 * kLeafVoxels : 0, 0.f);
  gather_leaf<kWithVelocity>(bins, extents, max_combine, target, reach, k, acc.data(), vel.data());
  if (std::all_of(acc.begin(), acc.end(), [](float w) { return w <= 0; })) return {};

  const Coord origin = leaf_origin(target);
  LeafPair out;
  out.density = new FloatLeaf(origin, 0.f, false);
  if (kWithVelocity) out.velocity = new VecLeaf(origin, openvdb::Vec3s(0.f), false);
  for (int n = 0; n < kLeafVoxels; ++n) {
    if (acc[n] <= 0) continue;
    out.density->setValueOn(n, acc[n] * norm);
    if (kWithVelocity) {
      const float inv = 1.f / acc[n];
      out.velocity->setValueOn(n, openvdb::Vec3s(vel[n] * inv, vel[kLeafVoxels + n] * inv, vel[2 * kLeafVoxels + n] * inv));
    }
  }
  return out;
}

}  // namespace

namespace {

/// The leaf gather of any splat input: kernels of `radius` metres (spheres) or of their own
/// extents (metrics), scaled by norm.
DensityField rasterize(const ParticleFrame& frame, const SplatInput& input, double radius_m, float norm,
                       const SurfaceParams& params, bool with_velocity) {
  const double vs = params.voxel_size;
  const auto transform = openvdb::math::Transform::createLinearTransform(vs);
  DensityField field;
  field.density = openvdb::FloatGrid::create(0.f);
  field.density->setTransform(transform);
  field.density->setGridClass(openvdb::GRID_FOG_VOLUME);
  field.density->setName("density");
  if (with_velocity) {
    field.velocity = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.f));
    field.velocity->setTransform(transform->copy());
    field.velocity->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    field.velocity->setName("velocity");
  }
  if (input.centres.size() < 3) return field;

  Bins bins = bin_particles(frame, input, vs, with_velocity);
  double radius = radius_m / vs;
  std::vector<float> extents;
  if (!bins.metrics.empty()) {
    const std::size_t n = bins.positions.size() / 3;
    extents.resize(3 * n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t p = r.begin(); p != r.end(); ++p) {
        const std::array<float, 3> e = ellipsoid_extent(&bins.metrics[6 * p], static_cast<float>(radius));
        for (int a = 0; a < 3; ++a) extents[3 * p + a] = e[a];
      }
    });
  }
  bins.reach.assign(bins.keys.size(), static_cast<float>(radius));
  if (!extents.empty()) {  // each bin's own largest ellipsoid; the gather reaches the largest of all
    radius = 0;
    for (std::size_t b = 0; b < bins.keys.size(); ++b) {
      const auto first = extents.begin() + 3 * bins.starts[b], last = extents.begin() + 3 * bins.starts[b + 1];
      bins.reach[b] = *std::max_element(first, last);
      radius = std::max(radius, static_cast<double>(bins.reach[b]));
    }
  }
  const VoxelKernel kernel{static_cast<float>(radius), static_cast<float>(radius * radius),
                           static_cast<float>(1.0 / (radius * radius))};
  const int reach = static_cast<int>(std::ceil((radius + 1.0) / kLeafDim));
  const std::vector<LeafKey> targets = target_leaves(bins, reach);
  std::vector<LeafPair> leaves(targets.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, targets.size(), 8), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      leaves[t] = with_velocity ? fill_leaf<true>(bins, extents, input.max_combine, targets[t], reach, kernel, norm)
                                : fill_leaf<false>(bins, extents, input.max_combine, targets[t], reach, kernel, norm);
    }
  });

  // The trees take ownership of the leaves.
  for (const LeafPair& pair : leaves) {
    if (pair.density) field.density->tree().addLeaf(pair.density);
    if (pair.velocity) field.velocity->tree().addLeaf(pair.velocity);
  }
  return field;
}

}  // namespace

double lattice_kernel_sum(double spacing, double kernel_radius) {
  const double ratio = spacing / kernel_radius;
  const int reach = static_cast<int>(std::ceil(kernel_radius / spacing));
  double sum = 0;
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b)
      for (int c = -reach; c <= reach; ++c) {
        const double t = 1.0 - ratio * ratio * (a * a + b * b + c * c);
        if (t > 0) sum += t * t * t;
      }
  return sum;
}

DensityField rasterize_density(const ParticleFrame& frame, const SurfaceParams& params, bool with_velocity) {
  const float norm = static_cast<float>(1.0 / lattice_kernel_sum(params.particle_spacing, params.kernel_radius));
  return rasterize(frame, SplatInput{frame.positions}, params.kernel_radius, norm, params, with_velocity);
}

DensityField rasterize_kernels(const SplatKernels& kernels, const ParticleFrame& frame, const SurfaceParams& params,
                               bool with_velocity) {
  SplatInput input{kernels.centres, &kernels.weights, kernels.metrics.empty() ? nullptr : &kernels.metrics};
  return rasterize(frame, input, kernels.radius, 1.f, params, with_velocity);
}

std::size_t add_spray_drops(openvdb::FloatGrid& field, const ParticleFrame& frame, const SurfaceParams& params) {
  const std::size_t n = frame.positions.size() / 3;
  if (n == 0) return 0;
  // How much of each particle the field leaves out: 0 where the field at the particle is at
  // least iso, 1 where it is only the particle's own kernel (1 / L), linear between.
  const double iso = params.iso;
  const double own = 1.0 / lattice_kernel_sum(params.particle_spacing, params.kernel_radius);
  std::vector<float> missing(n, 0.f);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    openvdb::tools::GridSampler<openvdb::FloatTree, openvdb::tools::BoxSampler> sample(field.tree(), field.transform());
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const openvdb::Vec3d p(frame.positions[3 * i], frame.positions[3 * i + 1], frame.positions[3 * i + 2]);
      missing[i] = static_cast<float>(std::clamp((iso - sample.wsSample(p)) / std::max(iso - own, 1e-6), 0.0, 1.0));
    }
  });
  // A drop of the missing volume m s^3: a bump w (1 - r^2/h^2)^3 crossing iso at
  // r = (3 m / 4 pi)^(1/3) s. Drops grow from nothing as a particle leaves the water, so a
  // sequence does not pop.
  const double h = params.kernel_radius;
  std::vector<float> centres, weights;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(missing[i] > 0)) continue;
    const double r = std::cbrt(3.0 * std::sqrt(missing[i]) / (4.0 * M_PI)) * params.particle_spacing;
    const double t = 1 - (r * r) / (h * h);
    centres.insert(centres.end(), &frame.positions[3 * i], &frame.positions[3 * i] + 3);
    weights.push_back(static_cast<float>(iso / (t * t * t)));
  }
  if (centres.empty()) return 0;
  SplatInput input{centres, &weights, nullptr, true};
  DensityField drops = rasterize(frame, input, h, 1.f, params, false);
  openvdb::tools::compMax(field, *drops.density);  // field = max(field, drops), voxel by voxel
  return weights.size();
}

}  // namespace pbf
