/// @file particle_kernels.cpp
/// @brief Per-particle kernels of the anisotropic method (Yu & Turk 2013), and own densities.
///
/// Both need each particle's neighbors within the kernel radius h. A ParticleFrame carries no
/// neighbor structure (the solver's grid lives on the device and is rebuilt every substep), so
/// a uniform grid of h-sized cells is built here: particles sorted by (cell, index), each one
/// visiting the 27 cells around it in a fixed order. Every sum is then in the same order on any
/// thread count, so the kernels, and the files, are bitwise reproducible.
///
/// Anisotropic kernels (Yu & Turk 2013, section 5), with w_ij = 1 - (r_ij / h)^3 the weighted
/// mean xbar_i and covariance C_i of the neighbors: centre x_i moved lambda = 0.9 of the way to
/// xbar_i, the shift shortened by a flat surface's (so flat water keeps its height); C_i = R diag(s1 >= s2 >= s3) R^T with s2, s3 raised to s1 / kr (kr = 4); the
/// ellipsoid's semi-axes are h s_k / s_rest, where s_rest is the variance of a full rest
/// neighborhood, so a particle inside the fluid keeps the sphere of radius h (Yu & Turk's ks
/// with the scale taken out: their ks = 1400 is 1 / s_rest for their spacing). Particles with
/// fewer than a fifth of a full neighborhood (Yu & Turk: Neps = 25 of their larger one) get a
/// sphere of kn h (kn = 0.5). Each kernel is weighted h^3 / (a1 a2 a3) / L, so that it keeps the
/// integral of the density method's sphere: the field is a density, 1 in the resting bulk, and
/// its integral is the particles' rest volume whatever their shapes.
#include <openvdb/math/Mat3.h>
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

constexpr double kSmoothing = 0.9;       ///< Yu & Turk's lambda: centre moved 90% to the weighted mean
constexpr double kMaxStretch = 4.0;      ///< kr: largest over smallest semi-axis
constexpr double kFewNeighbors = 0.2;   ///< Neps as a fraction of a full rest neighborhood
constexpr double kLongestAxis = 2.0;     ///< semi-axes capped at 2 h (a lone filament)
constexpr double kIsolatedScale = 0.5;   ///< kn: sphere of kn h for particles with few neighbors

/// Particles sorted into cells of size h.
class NeighborGrid {
 public:
  NeighborGrid(const ParticleFrame& frame, double h) : positions_(frame.positions), inv_h_(1.0 / h) {
    const std::size_t n = positions_.size() / 3;
    const double limit = static_cast<double>(kKeyBias / 2);
    struct Tagged {
      std::uint64_t key;
      std::uint32_t index;
      bool operator<(const Tagged& o) const { return key < o.key || (key == o.key && index < o.index); }
    };
    std::vector<Tagged> tagged(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        std::int64_t c[3];
        for (int a = 0; a < 3; ++a) {
          const double q = positions_[3 * i + a] * inv_h_;
          if (!(std::abs(q) < limit))
            throw InputError("frame " + std::to_string(frame.frame) + ": particle " + std::to_string(i) +
                             " has a position that is not finite or too far from the origin for the kernel radius");
          c[a] = static_cast<std::int64_t>(std::floor(q));
        }
        tagged[i] = {pack_cell(c[0], c[1], c[2]), static_cast<std::uint32_t>(i)};
      }
    });
    tbb::parallel_sort(tagged.begin(), tagged.end());
    order_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      order_[k] = tagged[k].index;
      if (k == 0 || tagged[k].key != tagged[k - 1].key) {
        keys_.push_back(tagged[k].key);
        starts_.push_back(static_cast<std::uint32_t>(k));
      }
    }
    starts_.push_back(static_cast<std::uint32_t>(n));
    sorted_.resize(3 * n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t k = r.begin(); k != r.end(); ++k)
        for (int a = 0; a < 3; ++a) sorted_[3 * k + a] = positions_[3 * order_[k] + a];
    });
  }

  std::size_t cells() const { return keys_.size(); }

  /// Calls near(i, for_each_neighbor) for every particle i of cell `cell`, where
  /// for_each_neighbor(visit) calls visit(position of j) for every particle j in the 27 cells
  /// around it (i itself included) in a fixed order; the caller tests the distance. The 27
  /// cells are looked up once per cell, and the positions read in cell order (contiguous).
  template <class Near>
  void for_each_in_cell(std::size_t cell, Near&& near) const {
    const std::array<std::int64_t, 3> c = unpack_cell(keys_[cell]);
    std::uint32_t range[27][2];
    int ranges = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::uint64_t key = pack_cell(c[0] + dx, c[1] + dy, c[2] + dz);
          const auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
          if (it == keys_.end() || *it != key) continue;
          const std::size_t b = static_cast<std::size_t>(it - keys_.begin());
          range[ranges][0] = starts_[b];
          range[ranges][1] = starts_[b + 1];
          ++ranges;
        }
    for (std::uint32_t k = starts_[cell]; k < starts_[cell + 1]; ++k)
      near(static_cast<std::size_t>(order_[k]), [&](auto&& visit) {
        for (int r = 0; r < ranges; ++r)
          for (std::uint32_t m = range[r][0]; m < range[r][1]; ++m) visit(&sorted_[3 * std::size_t(m)]);
      });
  }

 private:
  const std::vector<float>& positions_;
  double inv_h_;
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> starts_;
  std::vector<std::uint32_t> order_;
  std::vector<float> sorted_;  ///< positions in cell order
};

/// Yu & Turk's PCA weight 1 - (r/h)^3 summed over a full rest neighborhood: the variance per
/// axis (m^2) and the neighbor count.
struct RestNeighborhood {
  double variance = 0;
  double count = 0;
  double surface_pull = 0;  ///< |weighted mean offset| of a flat surface's top particle, in units of h
};

RestNeighborhood rest_neighborhood(double spacing, double h) {
  const int reach = static_cast<int>(std::ceil(h / spacing));
  double w_sum = 0, wx2 = 0, top_w_sum = 0, top_wy = 0;
  RestNeighborhood rest;
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b)
      for (int c = -reach; c <= reach; ++c) {
        const double r = spacing * std::sqrt(double(a * a + b * b + c * c));
        if (r >= h) continue;
        const double w = 1 - std::pow(r / h, 3);
        w_sum += w;
        wx2 += w * spacing * spacing * a * a;
        rest.count += 1;
        if (b <= 0) top_w_sum += w, top_wy += w * spacing * b;  // the half-space below a top particle
      }
  rest.variance = wx2 / w_sum;
  rest.surface_pull = std::abs(top_wy / top_w_sum) / h;
  return rest;
}

}  // namespace

SplatKernels particle_kernels(const ParticleFrame& frame, const SurfaceParams& params) {
  const std::size_t n = frame.positions.size() / 3;
  const double h = params.kernel_radius;
  const double lattice = lattice_kernel_sum(params.particle_spacing, h);
  SplatKernels k;
  k.radius = h;
  k.centres = frame.positions;
  k.weights.assign(n, static_cast<float>(1.0 / lattice));
  if (n == 0 || params.method != SurfaceMethod::Anisotropic) return k;  // the density method's spheres

  const RestNeighborhood rest = rest_neighborhood(params.particle_spacing, h);
  const double few = kFewNeighbors * rest.count;
  const double rest_variance = rest.variance / (h * h);
  const double inv_h = 1.0 / h;
  const NeighborGrid grid(frame, h);
  const std::vector<float>& x = frame.positions;
  k.metrics.resize(6 * n);
  std::vector<float> longest(n);
  // One particle's kernel, from its neighbors (for_each_neighbor visits their positions).
  const auto kernel_of = [&](std::size_t i, auto&& for_each_neighbor) {
    const openvdb::Vec3d xi(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    double w_sum = 0, count = 0;
    openvdb::Vec3d w_x(0.0);
    double w_xx[6] = {0, 0, 0, 0, 0, 0};  // the symmetric sum of w d d^T: xx xy xz yy yz zz
    for_each_neighbor([&](const float* xj) {
      // Offsets in units of h: no cancellation, and the Jacobi tolerances see numbers near 1.
      const openvdb::Vec3d d = (openvdb::Vec3d(xj[0], xj[1], xj[2]) - xi) * inv_h;
      const double r2 = d.lengthSqr();
      if (r2 >= 1) return;
      const double w = 1 - r2 * std::sqrt(r2);
      w_sum += w;
      w_x += w * d;
      w_xx[0] += w * (d[0] * d[0]);
      w_xx[1] += w * (d[0] * d[1]);
      w_xx[2] += w * (d[0] * d[2]);
      w_xx[3] += w * (d[1] * d[1]);
      w_xx[4] += w * (d[1] * d[2]);
      w_xx[5] += w * (d[2] * d[2]);
      count += 1;
    });
    const openvdb::Vec3d mean = w_x * (1.0 / w_sum);
    // Yu & Turk move the centre lambda of the way to the weighted mean, which pulls every
    // surface particle inward, a flat surface's by lambda x surface_pull (a third of a
    // spacing): the water loses that layer's volume. The shift is shortened by a flat
    // surface's: a flat surface stays where the particles put it, a bump still moves in by
    // what it stands out, and inside the water (mean ~ 0) nothing moves.
    const double pull = mean.length();
    const openvdb::Vec3d shift = pull > rest.surface_pull ? mean * ((pull - rest.surface_pull) / pull) : openvdb::Vec3d(0.0);
    const openvdb::Vec3d centre = xi + (kSmoothing * h) * shift;
    openvdb::Vec3d axes(kIsolatedScale * h);
    openvdb::Mat3d rotation = openvdb::Mat3d::identity();
    if (count >= few) {
      const openvdb::Mat3d sum(w_xx[0], w_xx[1], w_xx[2], w_xx[1], w_xx[3], w_xx[4], w_xx[2], w_xx[4], w_xx[5]);
      const openvdb::Mat3d cov = sum * (1.0 / w_sum) - openvdb::math::outerProduct(mean, mean);
      openvdb::Vec3d sigma;
      openvdb::math::diagonalizeSymmetricMatrix(cov, rotation, sigma);
      const double s1 = std::max({sigma[0], sigma[1], sigma[2]});
      for (int a = 0; a < 3; ++a)
        axes[a] = h * std::min(kLongestAxis, std::max(sigma[a], s1 / kMaxStretch) / rest_variance);
    }
    // h^3 / (a1 a2 a3) / L: the ellipsoid keeps the integral of the sphere of radius h.
    const double weight = h * h * h / (axes[0] * axes[1] * axes[2] * lattice);
    // M = R diag(1 / a^2) R^T, R's columns the eigenvectors.
    openvdb::Mat3d m = openvdb::Mat3d::zero();
    for (int a = 0; a < 3; ++a) {
      const openvdb::Vec3d col(rotation(0, a), rotation(1, a), rotation(2, a));
      m += openvdb::math::outerProduct(col, col) * (1.0 / (axes[a] * axes[a]));
    }
    const double packed[6] = {m(0, 0), m(0, 1), m(0, 2), m(1, 1), m(1, 2), m(2, 2)};
    for (int c = 0; c < 6; ++c) k.metrics[6 * i + c] = static_cast<float>(packed[c]);
    for (int a = 0; a < 3; ++a) k.centres[3 * i + a] = static_cast<float>(centre[a]);
    k.weights[i] = static_cast<float>(weight);
    longest[i] = static_cast<float>(std::max({axes[0], axes[1], axes[2]}));
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, grid.cells(), 64), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t cell = r.begin(); cell != r.end(); ++cell) grid.for_each_in_cell(cell, kernel_of);
  });
  k.radius = *std::max_element(longest.begin(), longest.end());
  return k;
}

}  // namespace pbf
