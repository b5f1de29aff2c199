/// @file level_set.cpp
/// @brief Normalised density -> narrow-band signed distance whose zero crossing is density = iso.
///
/// A density is not a distance: its slope at the surface depends on the kernel and on how many
/// particles are near, so the level set is re-distanced. Two ways, same band and signs:
///
/// - Closest point (default): every voxel with a face neighbor across iso projects itself
///   onto the iso-surface with one Newton step along the density gradient; that gives a dense
///   set of surface points (about two per voxel of area), and each voxel's distance is the
///   distance to the nearest of them. Second-order accurate off the surface, exact min-sums, so
///   deterministic in any thread order, and about five times faster here than fast sweeping.
/// - Fast sweeping (tools::fogToSdf, Zhao 2004 / Museth 2017), on the crossing voxels dilated
///   by the band width: OpenVDB's own Eikonal solver, first order, kept as the reference.
///
/// Either way the band is |phi| < half_width voxels, the inside is filled with -background by
/// OpenVDB's signed flood fill, and OpenVDB's level-set filter smooths it when asked.
#include <openvdb/tools/FastSweeping.h>
#include <openvdb/tools/LevelSetFilter.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "grid_util.hpp"
#include "pbf/surface.hpp"

namespace pbf {
namespace {

using surface_detail::Float4;
using surface_detail::load4;
using surface_detail::store4;

using openvdb::Coord;
using openvdb::Vec3s;
using FloatLeaf = openvdb::FloatTree::LeafNodeType;
using MaskLeaf = openvdb::MaskTree::LeafNodeType;
using ConstAccessor = openvdb::tree::ValueAccessor<const openvdb::FloatTree>;

constexpr int kDim = FloatLeaf::DIM;

/// One leaf's density with a one-voxel apron on its six faces, read from the neighboring
/// leaves (absent leaves are outside: density 0), so face neighbors are fixed offsets.
class PaddedLeaf {
 public:
  static constexpr int kPad = kDim + 2;

  PaddedLeaf(const FloatLeaf& leaf, ConstAccessor& acc) {
    values_.fill(0.f);
    for (int x = 0; x < kDim; ++x)
      for (int y = 0; y < kDim; ++y)
        for (int z = 0; z < kDim; ++z) values_[index(x, y, z)] = leaf.getValue(FloatLeaf::coordToOffset(Coord(x, y, z)));
    for (int axis = 0; axis < 3; ++axis)
      for (int side : {-1, kDim}) read_face(leaf.origin(), axis, side, acc);
  }

  /// Local coordinates in [-1, 8]; only the leaf and its face aprons hold data.
  static int index(int x, int y, int z) { return ((x + 1) * kPad + (y + 1)) * kPad + (z + 1); }
  float at(int i) const { return values_[i]; }

 private:
  void read_face(const Coord& origin, int axis, int side, ConstAccessor& acc) {
    Coord neighbor_origin = origin;
    neighbor_origin[axis] += side < 0 ? -kDim : kDim;
    const FloatLeaf* neighbor = acc.probeConstLeaf(neighbor_origin);
    if (!neighbor) return;
    const int touching = side < 0 ? kDim - 1 : 0;  // the neighbor's layer next to this leaf
    for (int u = 0; u < kDim; ++u)
      for (int v = 0; v < kDim; ++v) {
        Coord local, apron;
        local[axis] = touching;
        apron[axis] = side;
        local[(axis + 1) % 3] = apron[(axis + 1) % 3] = u;
        local[(axis + 2) % 3] = apron[(axis + 2) % 3] = v;
        values_[index(apron[0], apron[1], apron[2])] = neighbor->getValue(FloatLeaf::coordToOffset(local));
      }
  }

  std::array<float, kPad * kPad * kPad> values_;
};

constexpr int kStep[3] = {PaddedLeaf::kPad * PaddedLeaf::kPad, PaddedLeaf::kPad, 1};

/// True when a face neighbor of voxel i lies across iso (FastSweeping's "boundary voxels").
bool is_crossing(const PaddedLeaf& p, int i, float iso) {
  const bool above = p.at(i) > iso;
  bool crossing = false;
  for (int step : kStep) crossing |= ((p.at(i - step) > iso) != above) | ((p.at(i + step) > iso) != above);
  return crossing;
}

/// Where the iso-surface is near crossing voxel i at local xyz (index space, relative to the
/// leaf origin): one Newton step along the central-difference gradient, or, if that leaves the
/// voxel's neighborhood (flat or noisy density), the linear crossing along the first axis.
Vec3s surface_point(const PaddedLeaf& p, int i, const Coord& xyz, float iso) {
  const float value = p.at(i);
  Vec3s gradient;
  for (int a = 0; a < 3; ++a) gradient[a] = 0.5f * (p.at(i + kStep[a]) - p.at(i - kStep[a]));
  const float g2 = gradient.lengthSqr();
  const Vec3s centre(float(xyz.x()), float(xyz.y()), float(xyz.z()));
  if (g2 > 0) {
    const Vec3s step = gradient * ((iso - value) / g2);
    if (std::abs(step[0]) <= 1 && std::abs(step[1]) <= 1 && std::abs(step[2]) <= 1) return centre + step;
  }
  for (int a = 0; a < 3; ++a)
    for (int sign : {-1, 1}) {
      const float other = p.at(i + sign * kStep[a]);
      if ((other > iso) == (value > iso)) continue;
      Vec3s point = centre;
      point[a] += sign * (value - iso) / (value - other);
      return point;
    }
  return centre;
}

/// The surface points of one density leaf, in index space.
struct LeafSamples {
  Coord origin;
  std::vector<Vec3s> points;
};

/// Surface points of all leaves that have crossing voxels, sorted by leaf origin.
std::vector<LeafSamples> surface_samples(const openvdb::FloatTree& density, float iso) {
  std::vector<const FloatLeaf*> leaves;
  leaves.reserve(density.leafCount());
  for (auto it = density.cbeginLeaf(); it; ++it) leaves.push_back(it.getLeaf());

  std::vector<LeafSamples> samples(leaves.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
    ConstAccessor acc(density);
    for (std::size_t l = r.begin(); l != r.end(); ++l) {
      const PaddedLeaf padded(*leaves[l], acc);
      const Coord origin = leaves[l]->origin();
      samples[l].origin = origin;
      for (int x = 0; x < kDim; ++x)
        for (int y = 0; y < kDim; ++y)
          for (int z = 0; z < kDim; ++z) {
            const int i = PaddedLeaf::index(x, y, z);
            if (!is_crossing(padded, i, iso)) continue;
            const Vec3s local = surface_point(padded, i, Coord(x, y, z), iso);
            samples[l].points.push_back(local + Vec3s(float(origin.x()), float(origin.y()), float(origin.z())));
          }
    }
  });
  samples.erase(std::remove_if(samples.begin(), samples.end(), [](const LeafSamples& s) { return s.points.empty(); }),
                samples.end());
  std::sort(samples.begin(), samples.end(), [](const LeafSamples& a, const LeafSamples& b) { return a.origin < b.origin; });
  return samples;
}

const LeafSamples* find_samples(const std::vector<LeafSamples>& samples, const Coord& origin) {
  const auto it = std::lower_bound(samples.begin(), samples.end(), origin,
                                   [](const LeafSamples& s, const Coord& o) { return s.origin < o; });
  return it != samples.end() && it->origin == origin ? &*it : nullptr;
}

/// Leaves that may hold band voxels: those within one leaf of a leaf with surface points.
std::vector<Coord> band_leaves(const std::vector<LeafSamples>& samples) {
  std::vector<Coord> origins;
  origins.reserve(samples.size() * 27);
  for (const LeafSamples& s : samples)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) origins.push_back(s.origin.offsetBy(dx * kDim, dy * kDim, dz * kDim));
  tbb::parallel_sort(origins.begin(), origins.end());
  origins.erase(std::unique(origins.begin(), origins.end()), origins.end());
  return origins;
}

/// Lowers d2 (squared voxel distances, 8^3, leaf layout) to the squared distance to point,
/// for the voxels of the leaf at origin within `reach` voxels of it. Whole 8-voxel rows along
/// z, 4 lanes at a time: a lane past the reach has d2 >= reach^2, which is where d2 starts (the
/// band's limit), so it changes nothing.
void min_distance2(const Vec3s& point, const Coord& origin, float reach, float* d2) {
  const Vec3s local = point - Vec3s(float(origin.x()), float(origin.y()), float(origin.z()));
  int first[2], last[2];
  for (int a = 0; a < 3; ++a)
    if (local[a] < -reach || local[a] > kDim - 1 + reach) return;  // too far from this leaf
  for (int a = 0; a < 2; ++a) {
    first[a] = std::max(0, static_cast<int>(std::ceil(local[a] - reach)));
    last[a] = std::min(kDim - 1, static_cast<int>(std::floor(local[a] + reach)));
    if (first[a] > last[a]) return;
  }
  alignas(16) float dz2[kDim];
  for (int z = 0; z < kDim; ++z) dz2[z] = (z - local[2]) * (z - local[2]);
  const float reach2 = reach * reach;
  for (int x = first[0]; x <= last[0]; ++x) {
    const float dx = x - local[0];
    for (int y = first[1]; y <= last[1]; ++y) {
      const float dy = y - local[1];
      const float dxy2 = dx * dx + dy * dy;
      if (dxy2 >= reach2) continue;
      float* row = d2 + ((x << 6) | (y << 3));
      for (int lane = 0; lane < kDim; lane += 4) {
        const Float4 current = load4(row + lane), candidate = dxy2 + load4(dz2 + lane);
        store4(row + lane, candidate < current ? candidate : current);
      }
    }
  }
}

/// The level-set leaf at origin: distance to the nearest surface point where below half_width
/// voxels (active), +-background elsewhere; inside where the density is above iso.
/// Null when no voxel of it is in the band.
FloatLeaf* distance_leaf(const Coord& origin, const std::vector<LeafSamples>& samples, ConstAccessor& density,
                         float iso, float half_width, float voxel_size) {
  std::array<float, FloatLeaf::SIZE> d2;
  d2.fill(half_width * half_width);
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz)
        if (const LeafSamples* s = find_samples(samples, origin.offsetBy(dx * kDim, dy * kDim, dz * kDim)))
          for (const Vec3s& point : s->points) min_distance2(point, origin, half_width, d2.data());

  const float limit = half_width * half_width;
  if (std::all_of(d2.begin(), d2.end(), [limit](float v) { return v >= limit; })) return nullptr;
  const float background = half_width * voxel_size;
  const FloatLeaf* rho = density.probeConstLeaf(origin);
  auto* leaf = new FloatLeaf(origin, background, false);
  for (openvdb::Index n = 0; n < FloatLeaf::SIZE; ++n) {
    const float sign = rho && rho->getValue(n) > iso ? -1.f : 1.f;
    if (d2[n] < limit) leaf->setValueOn(n, sign * std::sqrt(d2[n]) * voxel_size);
    else leaf->setValueOff(n, sign * background);
  }
  return leaf;
}

/// Distances to the iso-surface's sample points on every band voxel, as an unfilled tree.
openvdb::FloatTree::Ptr closest_point_distance(const openvdb::FloatTree& density, const SurfaceParams& params) {
  const float iso = static_cast<float>(params.iso);
  const float half_width = static_cast<float>(params.half_width);
  const float voxel_size = static_cast<float>(params.voxel_size);
  const std::vector<LeafSamples> samples = surface_samples(density, iso);
  const std::vector<Coord> origins = band_leaves(samples);

  std::vector<FloatLeaf*> leaves(origins.size(), nullptr);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, origins.size(), 8), [&](const tbb::blocked_range<std::size_t>& r) {
    ConstAccessor acc(density);
    for (std::size_t l = r.begin(); l != r.end(); ++l)
      leaves[l] = distance_leaf(origins[l], samples, acc, iso, half_width, voxel_size);
  });
  auto tree = std::make_shared<openvdb::FloatTree>(half_width * voxel_size);
  for (FloatLeaf* leaf : leaves)
    if (leaf) tree->addLeaf(leaf);
  return tree;
}

/// Crossing voxels dilated by half_width (max norm), with the density on them; every other
/// density voxel kept but inactive, because fast sweeping reads band-edge neighbors and the
/// background (0, outside) would fake a crossing deep inside the fluid.
openvdb::FloatGrid::Ptr density_on_band(const openvdb::FloatGrid& density, float iso, int half_width) {
  auto band = std::make_shared<openvdb::MaskTree>(false);
  for (const LeafSamples& s : surface_samples(density.tree(), iso))
    for (const Vec3s& p : s.points) band->setValueOn(Coord::round(p));
  openvdb::tools::dilateActiveValues(*band, half_width + 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                     openvdb::tools::IGNORE_TILES);
  openvdb::FloatGrid::Ptr fog = density.deepCopy();
  fog->tree().topologyUnion(*band);
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(fog->tree());
  leaves.foreach([&band](FloatLeaf& leaf, std::size_t) {
    const MaskLeaf* on = band->probeConstLeaf(leaf.origin());
    leaf.setValueMask(on ? on->getValueMask() : FloatLeaf::NodeMaskType());
  });
  return fog;
}

/// OpenVDB's fast sweeping on the band, trimmed to |phi| < background like the default path.
openvdb::FloatTree::Ptr fast_sweeping_distance(const openvdb::FloatGrid& density, const SurfaceParams& params) {
  const float background = static_cast<float>(params.half_width * params.voxel_size);
  openvdb::FloatGrid::Ptr sdf =
      openvdb::tools::fogToSdf(*density_on_band(density, static_cast<float>(params.iso), params.half_width),
                               static_cast<float>(params.iso), 1);
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(sdf->tree());
  leaves.foreach([background](FloatLeaf& leaf, std::size_t) {
    for (openvdb::Index n = 0; n < FloatLeaf::SIZE; ++n) {
      const float v = leaf.getValue(n);
      if (!leaf.isValueOn(n) || !(std::abs(v) < background)) leaf.setValueOff(n, v < 0 ? -background : background);
    }
  });
  sdf->tree().root().setBackground(background, /*updateChildNodes=*/false);
  return sdf->treePtr();
}

bool has_crossing(const openvdb::FloatTree& density, float iso) {
  for (auto it = density.cbeginValueOn(); it; ++it)
    if (*it > iso) return true;
  return false;
}

}  // namespace

openvdb::FloatGrid::Ptr density_to_level_set(const openvdb::FloatGrid& density, const SurfaceParams& params) {
  const float iso = static_cast<float>(params.iso);
  openvdb::FloatGrid::Ptr sdf = openvdb::createLevelSet<openvdb::FloatGrid>(params.voxel_size, params.half_width);
  sdf->setTransform(density.transform().copy());
  sdf->setName("surface");
  if (!has_crossing(density.tree(), iso)) return sdf;  // no particle, or none dense enough for iso

  sdf->setTree(params.redistance == Redistance::FastSweeping ? fast_sweeping_distance(density, params)
                                                             : closest_point_distance(density.tree(), params));
  openvdb::tools::signedFloodFill(sdf->tree());
  openvdb::tools::pruneLevelSet(sdf->tree());

  if (params.smoothing > 0) {
    // One pass of the 3^3 mean-value flow per iteration (Houdini's VDB Smooth SDF default);
    // the filter re-normalises and keeps the band width after each pass. The input is already
    // a distance, so a first-order re-normalisation suffices (three times cheaper than WENO5).
    openvdb::tools::LevelSetFilter<openvdb::FloatGrid> filter(*sdf);
    filter.setSpatialScheme(openvdb::math::FIRST_BIAS);
    for (int i = 0; i < params.smoothing; ++i) filter.mean(1);
  }
  return sdf;
}

}  // namespace pbf
