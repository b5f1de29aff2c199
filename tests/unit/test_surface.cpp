/// @file test_surface.cpp
/// @brief The OpenVDB surfacing stage, checked by reading its files back with OpenVDB itself:
/// grid layout, exact densities, the analytic ball and the resting pool, determinism, and the
/// `pbf surface` command on folders (good and bad) through the real binary.
#include <openvdb/io/File.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetMeasure.h>
#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/ValueTransformer.h>
#include <tbb/global_control.h>
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "pbf/io.hpp"
#include "pbf/surface.hpp"
#include "support/failing_writes.hpp"
#include "support/files.hpp"
#include "support/particles.hpp"
#include "support/run_pbf.hpp"
#include "support/temp_dir.hpp"

using namespace pbf::test;

namespace {

namespace fs = std::filesystem;
using openvdb::Vec3d;

constexpr double kSpacing = 0.02;
constexpr double kVoxel = kSpacing / 2;

/// support/particles.hpp's add_particle, for OpenVDB's vectors.
void add_particle(pbf::ParticleFrame& f, const Vec3d& p, const Vec3d& v = Vec3d(0)) {
  pbf::test::add_particle(f, {p[0], p[1], p[2]}, {v[0], v[1], v[2]});
}

/// Rest-lattice points s * (i + 1/2) inside the ball, as the scene's fluid filler places them.
pbf::ParticleFrame lattice_ball(const Vec3d& centre, double radius, double s = kSpacing) {
  pbf::ParticleFrame f;
  const int n = static_cast<int>(std::ceil((centre.length() + radius) / s)) + 1;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3d p(s * (i + 0.5), s * (j + 0.5), s * (k + 0.5));
        if ((p - centre).length() <= radius) add_particle(f, p);
      }
  return f;
}

/// Rest-lattice points filling [lo, hi], each moved by up to `jitter` x s per axis (fixed seed).
pbf::ParticleFrame lattice_box(const Vec3d& lo, const Vec3d& hi, double jitter = 0, const Vec3d& velocity = Vec3d(0),
                               double s = kSpacing) {
  pbf::ParticleFrame f;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> offset(-jitter * s, jitter * s);
  int n[3];
  for (int a = 0; a < 3; ++a) n[a] = static_cast<int>(std::floor((hi[a] - lo[a]) / s + 1e-9));
  for (int i = 0; i < n[0]; ++i)
    for (int j = 0; j < n[1]; ++j)
      for (int k = 0; k < n[2]; ++k) {
        const Vec3d p = lo + s * Vec3d(i + 0.5, j + 0.5, k + 0.5);
        add_particle(f, p + Vec3d(offset(rng), offset(rng), offset(rng)), velocity);
      }
  return f;
}

pbf::Scene surface_scene() {
  pbf::Scene scene;
  scene.name = "test";
  scene.solver.particle_spacing = kSpacing;
  scene.solver.kernel_radius = 2 * kSpacing;
  scene.solver.gravity = {0, 0, 0};
  scene.output.surface.enabled = true;
  scene.output.surface.voxel_size = kVoxel;
  return scene;
}

openvdb::GridPtrVecPtr read_all(const fs::path& path) {
  openvdb::initialize();
  openvdb::io::File file(path.string());
  file.open();
  openvdb::GridPtrVecPtr grids = file.getGrids();
  file.close();
  return grids;
}

template <typename GridT>
typename GridT::Ptr find_grid(const openvdb::GridPtrVecPtr& grids, const std::string& name) {
  for (const auto& g : *grids)
    if (g->getName() == name) return openvdb::gridPtrCast<GridT>(g);
  return nullptr;
}

/// Distance from `from` along unit `dir` to the first place where the trilinearly sampled level
/// set turns from negative to positive; -1 if it does not within max_distance.
double zero_crossing(const openvdb::FloatGrid& grid, const Vec3d& from, const Vec3d& dir, double max_distance) {
  openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sample(grid);
  const double step = grid.voxelSize()[0] / 8;
  double previous = sample.wsSample(from);
  for (double t = step; t <= max_distance; t += step) {
    const double value = sample.wsSample(from + t * dir);
    if (previous < 0 && value >= 0) return t - step * value / (value - previous);
    previous = value;
  }
  return -1;
}

/// Poly6 up to its constant, (1 - r^2/h^2)^3, summed brute force in double precision.
double sph_sum(const pbf::ParticleFrame& f, const Vec3d& x, double h) {
  double sum = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec3d p(f.positions[3 * i], f.positions[3 * i + 1], f.positions[3 * i + 2]);
    const double t = 1 - (x - p).lengthSqr() / (h * h);
    if (t > 0) sum += t * t * t;
  }
  return sum;
}

// ------------------------------------------------------------------------------------------
// Folders for the pbf binary

constexpr const char* kFolderScene = R"(name: pool
output:
  fps: 30
  frames: 2
  surface:
    enabled: true
solver:
  particle_spacing: 0.02
  gravity: [0, 0, 0]
domain:
  min: [0, 0, 0]
  max: [0.4, 0.4, 0.4]
fluid:
  - box: { min: [0.0, 0.0, 0.0], max: [0.4, 0.2, 0.4] }
)";

/// An output folder as `pbf run` leaves it: scene.yaml and particles/pool.<FFFF>.vtu for the
/// given frames (a pool whose top rises one millimetre per frame, moving sideways).
void make_output_folder(const fs::path& dir, const std::vector<int>& frames) {
  fs::create_directories(dir / "particles");
  std::ofstream(dir / "scene.yaml") << kFolderScene;
  for (int f : frames) {
    pbf::ParticleFrame frame = lattice_box(Vec3d(0), Vec3d(0.4, 0.2 + 0.001 * f, 0.4), 0.1, Vec3d(0.5, 0, 0));
    frame.frame = f;
    frame.time = f / 30.0;
    pbf::write_vtu(frame, dir / "particles" / pbf::frame_file_name("pool", f, "vtu"));
  }
}

fs::path vdb_of(const fs::path& dir, int frame) { return dir / "surface" / pbf::frame_file_name("pool", frame, "vdb"); }

}  // namespace

// ------------------------------------------------------------------------------------------

TEST_CASE("surface file: float level set 'surface' with the voxel size and band asked for", "[surface]") {
  const fs::path tmp = fresh_dir("surface-layout");
  pbf::Scene scene = surface_scene();
  const Vec3d centre(0.51, 0.51, 0.51);
  const pbf::ParticleFrame ball = lattice_ball(centre, 0.2);
  const fs::path path = tmp / "ball.vdb";
  pbf::write_surface(scene, ball, path);

  const auto grids = read_all(path);
  REQUIRE(grids->size() == 1);  // no density or velocity unless asked
  const auto surface = find_grid<openvdb::FloatGrid>(grids, "surface");
  REQUIRE(surface);
  CHECK(surface->getGridClass() == openvdb::GRID_LEVEL_SET);
  CHECK(surface->transform().isLinear());
  CHECK(surface->voxelSize()[0] == Approx(kVoxel));
  CHECK(surface->voxelSize()[1] == Approx(kVoxel));
  CHECK(surface->voxelSize()[2] == Approx(kVoxel));
  CHECK(surface->background() == Approx(3 * kVoxel));

  // Along each axis through the centre, the active voxels around the crossing: at least three
  // on each side, every value within the band, and no hole in between.
  const openvdb::Coord c = surface->transform().worldToIndexCellCentered(centre);
  auto acc = surface->getConstAccessor();
  for (int axis = 0; axis < 3; ++axis) {
    int inside = 0, outside = 0, gaps = 0;
    bool started = false, ended = false;
    for (int i = 0; i < 40; ++i) {
      openvdb::Coord ijk = c;
      ijk[axis] += i;
      const bool on = acc.isValueOn(ijk);
      if (on) {
        if (ended) ++gaps;
        started = true;
        const float v = acc.getValue(ijk);
        CHECK(std::abs(v) < surface->background());
        (v < 0 ? inside : outside)++;
      } else if (started) {
        ended = true;
      }
    }
    CHECK(inside >= 3);
    CHECK(outside >= 3);
    CHECK(gaps == 0);
  }
}

TEST_CASE("surface file: density fog and velocity grids when asked, halves when asked", "[surface]") {
  const fs::path tmp = fresh_dir("surface-extras");
  pbf::Scene scene = surface_scene();
  scene.output.surface.density_grid = true;
  scene.output.surface.velocity_grid = true;
  const Vec3d velocity(1, -2, 0.5);
  const pbf::ParticleFrame block = lattice_box(Vec3d(0), Vec3d(0.3, 0.2, 0.3), 0, velocity);
  pbf::write_surface(scene, block, tmp / "full.vdb");

  const auto grids = read_all(tmp / "full.vdb");
  // Velocity named `vel`; `surface` stored first. OpenVDB's File API (and Blender) list grids by
  // name, so the file order is read from the bytes: each grid descriptor starts with its name as
  // a 32-bit length and the characters.
  REQUIRE(grids->size() == 3);
  const std::string bytes = read_file(tmp / "full.vdb");
  auto descriptor = [&](const std::string& name) {
    const char length[4] = {static_cast<char>(name.size()), 0, 0, 0};
    return bytes.find(std::string(length, 4) + name);
  };
  REQUIRE(descriptor("surface") != std::string::npos);
  CHECK(descriptor("surface") < descriptor("density"));
  CHECK(descriptor("density") < descriptor("vel"));
  const auto density = find_grid<openvdb::FloatGrid>(grids, "density");
  const auto vel = find_grid<openvdb::Vec3SGrid>(grids, "vel");
  REQUIRE(find_grid<openvdb::FloatGrid>(grids, "surface"));
  REQUIRE(density);
  REQUIRE(vel);
  CHECK(density->getGridClass() == openvdb::GRID_FOG_VOLUME);
  CHECK(density->voxelSize()[0] == Approx(kVoxel));
  CHECK(vel->getVectorType() == openvdb::VEC_CONTRAVARIANT_RELATIVE);
  CHECK(vel->activeVoxelCount() == density->activeVoxelCount());
  // Every particle moves alike, so the kernel-weighted mean velocity is that velocity everywhere.
  for (auto it = vel->cbeginValueOn(); it; ++it) {
    REQUIRE((*it)[0] == Approx(velocity[0]).margin(1e-5));
    REQUIRE((*it)[1] == Approx(velocity[1]).margin(1e-5));
    REQUIRE((*it)[2] == Approx(velocity[2]).margin(1e-5));
  }
  float max_density = 0;
  for (auto it = density->cbeginValueOn(); it; ++it) max_density = std::max(max_density, *it);
  CHECK(max_density == Approx(1).epsilon(0.02));  // rho / rho_rest: 1 in the bulk

  scene.output.surface.half_float = true;
  pbf::write_surface(scene, block, tmp / "half.vdb");
  CHECK(fs::file_size(tmp / "half.vdb") < 0.8 * fs::file_size(tmp / "full.vdb"));
  const auto halves = find_grid<openvdb::FloatGrid>(read_all(tmp / "half.vdb"), "surface");
  const auto fulls = find_grid<openvdb::FloatGrid>(grids, "surface");
  REQUIRE(halves);
  CHECK(halves->activeVoxelCount() == fulls->activeVoxelCount());
  auto half_acc = halves->getConstAccessor();
  for (auto it = fulls->cbeginValueOn(); it; ++it)
    REQUIRE(half_acc.getValue(it.getCoord()) == Approx(*it).margin(4e-3 * kVoxel));  // 11-bit mantissa
}

TEST_CASE("surface file: file metadata says frame, time, fps, scene, pbf version, units, up axis", "[surface]") {
  const fs::path tmp = fresh_dir("surface-metadata");
  pbf::Scene scene = surface_scene();
  scene.name = "meta_scene";
  scene.output.fps = 24;
  scene.solver.gravity = {0, -9.81, 0};
  pbf::ParticleFrame ball = lattice_ball(Vec3d(0.31, 0.31, 0.31), 0.1);
  ball.frame = 12;
  ball.time = 0.5;
  pbf::write_surface(scene, ball, tmp / "meta.vdb");

  openvdb::io::File file((tmp / "meta.vdb").string());
  file.open();
  const openvdb::MetaMap::Ptr meta = file.getMetadata();
  file.close();
  CHECK(meta->metaValue<openvdb::Int32>("frame") == 12);
  CHECK(meta->metaValue<double>("time") == 0.5);
  CHECK(meta->metaValue<double>("fps") == 24);
  CHECK(meta->metaValue<std::string>("scene") == "meta_scene");
  CHECK(meta->metaValue<std::string>("pbf_version") == PBF_VERSION);
  CHECK(meta->metaValue<std::string>("creator") == std::string("pbf ") + PBF_VERSION);
  CHECK(meta->metaValue<std::string>("units") == "m");
  CHECK(meta->metaValue<std::string>("velocity_units") == "m/s");
  CHECK(meta->metaValue<std::string>("up_axis") == "+y");

  CHECK(pbf::up_axis({0, -9.81, 0}) == "+y");
  CHECK(pbf::up_axis({0, 0, -9.81}) == "+z");
  CHECK(pbf::up_axis({9.81, 0.5, 0}) == "-x");
  CHECK(pbf::up_axis({0, 0, 0}) == "+y");
}

TEST_CASE("density: the SPH sum normalised to the rest lattice, whatever the thread count", "[surface]") {
  pbf::SurfaceParams params;
  params.particle_spacing = kSpacing;
  params.kernel_radius = 2 * kSpacing;
  params.voxel_size = kVoxel;

  SECTION("interior lattice points have density 1") {
    const pbf::ParticleFrame block = lattice_box(Vec3d(0), Vec3d(0.3, 0.3, 0.3));
    const auto field = pbf::rasterize_density(block, params, false);
    auto acc = field.density->getConstAccessor();
    // lattice point (7.5, 7.5, 7.5) x s = voxel (15, 15, 15), 7 spacings from every face
    CHECK(acc.getValue(openvdb::Coord(15, 15, 15)) == Approx(1).epsilon(1e-5));
    CHECK(acc.getValue(openvdb::Coord(15, 17, 13)) == Approx(1).epsilon(1e-5));
  }

  SECTION("random particles: every voxel equals the brute-force sum") {
    pbf::ParticleFrame cloud;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 0.2);
    for (int i = 0; i < 300; ++i) add_particle(cloud, Vec3d(u(rng), u(rng), u(rng)));
    const auto field = pbf::rasterize_density(cloud, params, false);

    double lattice = 0;  // the rest-lattice sum around a lattice point, brute force
    for (int a = -3; a <= 3; ++a)
      for (int b = -3; b <= 3; ++b)
        for (int c = -3; c <= 3; ++c) {
          const double t = 1 - kSpacing * kSpacing * (a * a + b * b + c * c) / (4 * kSpacing * kSpacing);
          if (t > 0) lattice += t * t * t;
        }
    std::size_t checked = 0;
    for (auto it = field.density->cbeginValueOn(); it; ++it, ++checked) {
      if (checked % 37 != 0) continue;
      const double expected = sph_sum(cloud, field.density->indexToWorld(it.getCoord()), 2 * kSpacing) / lattice;
      REQUIRE(*it == Approx(expected).epsilon(1e-5).margin(1e-6));
    }
    CHECK(checked > 1000);

    // Off the particles' reach nothing is touched.
    CHECK_FALSE(field.density->getConstAccessor().isValueOn(openvdb::Coord(-10, -10, -10)));

    openvdb::FloatGrid::Ptr serial;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      serial = pbf::rasterize_density(cloud, params, false).density;
    }
    CHECK(serial->activeVoxelCount() == field.density->activeVoxelCount());
    auto serial_acc = serial->getConstAccessor();
    for (auto it = field.density->cbeginValueOn(); it; ++it) REQUIRE(serial_acc.getValue(it.getCoord()) == *it);
  }
}

TEST_CASE("ball of radius R: zero crossing at R on the axes, signs, enclosed volume N s^3", "[surface]") {
  const Vec3d centre(0.51, 0.51, 0.51);
  const double radius = 0.2;
  const pbf::ParticleFrame ball = lattice_ball(centre, radius);
  const double tolerance = std::max(kVoxel, kSpacing / 2);

  // The density method (the spray method gives the six lone pole particles of this lattice
  // ball their own drops; its radius is checked below, on a ball centred between lattice points).
  pbf::SurfaceParams params = pbf::surface_params(surface_scene());
  params.method = pbf::SurfaceMethod::Density;
  int smoothing = GENERATE(0, 2);
  params.smoothing = smoothing;
  INFO("smoothing " << smoothing);
  const auto surface = pbf::build_surface(ball, params).surface;

  const Vec3d axes[6] = {Vec3d(1, 0, 0), Vec3d(-1, 0, 0), Vec3d(0, 1, 0), Vec3d(0, -1, 0), Vec3d(0, 0, 1), Vec3d(0, 0, -1)};
  for (const Vec3d& dir : axes) {
    const double r = zero_crossing(*surface, centre, dir, 2 * radius);
    INFO("direction " << dir);
    CHECK(r == Approx(radius).margin(tolerance));
  }
  openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sample(*surface);
  CHECK(sample.wsSample(centre) < 0);
  CHECK(sample.wsSample(centre + Vec3d(0.5 * radius, 0, 0)) < 0);
  CHECK(sample.wsSample(centre + Vec3d(0, 1.5 * radius, 0)) > 0);
  CHECK(sample.wsSample(Vec3d(-1, -1, -1)) > 0);

  const double volume = openvdb::tools::levelSetVolume(*surface);
  const double expected = ball.size() * std::pow(kSpacing, 3);
  CHECK(volume == Approx(expected).epsilon(0.10));
}

TEST_CASE("ball: a true distance, close to OpenVDB's mesh-based and fast-sweeping answers", "[surface]") {
  const pbf::ParticleFrame ball = lattice_ball(Vec3d(0.51, 0.51, 0.51), 0.2);
  pbf::SurfaceParams params = pbf::surface_params(surface_scene());
  const auto field = pbf::rasterize_density(ball, params, false);
  const auto ours = pbf::density_to_level_set(*field.density, params);
  params.redistance = pbf::Redistance::FastSweeping;
  const auto sweeping = pbf::density_to_level_set(*field.density, params);

  // Independent answer: tools::levelSetRebuild meshes iso - density at 0 and computes exact
  // distances to the triangles.
  auto shifted = field.density->deepCopy();
  const float iso = static_cast<float>(params.iso);
  openvdb::tools::foreach(shifted->beginValueOn(), [iso](const openvdb::FloatGrid::ValueOnIter& it) { it.setValue(iso - *it); });
  shifted->tree().root().setBackground(iso, true);
  const auto exact = openvdb::tools::levelSetRebuild(*shifted, 0.f, 4.f, 4.f);
  auto exact_acc = exact->getConstAccessor();
  auto sweep_acc = sweeping->getConstAccessor();

  double error = 0, sweep_error = 0;
  std::size_t n = 0;
  for (auto it = ours->cbeginValueOn(); it; ++it, ++n) {
    error += std::abs(*it - exact_acc.getValue(it.getCoord()));
    sweep_error += std::abs(sweep_acc.getValue(it.getCoord()) - exact_acc.getValue(it.getCoord()));
    REQUIRE(std::abs(*it - exact_acc.getValue(it.getCoord())) < kVoxel);
  }
  REQUIRE(n > 10000);
  CHECK(error / n < 0.1 * kVoxel);
  CHECK(sweep_error / n < 0.1 * kVoxel);
}

TEST_CASE("resting pool: flat surface, half a spacing above the top layer", "[surface]") {
  // Lattice top layer at 0.19, so the real surface is at 0.20.
  const double jitter = GENERATE(0.0, 0.1);
  const pbf::ParticleFrame pool = lattice_box(Vec3d(0), Vec3d(0.6, 0.2, 0.4), jitter);
  pbf::SurfaceParams params = pbf::surface_params(surface_scene());
  const auto surface = pbf::build_surface(pool, params).surface;
  INFO("jitter " << jitter << " spacing");

  double lowest = 1e9, highest = -1e9, sum = 0;
  int n = 0;
  // Away from the side walls by two kernel radii; sample positions off the voxel grid.
  for (double x = 0.1; x <= 0.5; x += 0.0137)
    for (double z = 0.1; z <= 0.3; z += 0.0113) {
      const double height = zero_crossing(*surface, Vec3d(x, 0.1, z), Vec3d(0, 1, 0), 0.2) + 0.1;
      lowest = std::min(lowest, height);
      highest = std::max(highest, height);
      sum += height;
      ++n;
    }
  CHECK(highest - lowest < kVoxel);
  CHECK(sum / n == Approx(0.2).margin(0.5 * kVoxel));
}

TEST_CASE("surface files: bitwise identical for identical input, any thread count", "[surface]") {
  const fs::path tmp = fresh_dir("surface-determinism");
  pbf::Scene scene = surface_scene();
  scene.output.surface.density_grid = true;
  scene.output.surface.velocity_grid = true;
  scene.output.surface.smoothing = 1;
  const pbf::ParticleFrame pool = lattice_box(Vec3d(0), Vec3d(0.3, 0.2, 0.3), 0.1, Vec3d(0.1, 0, 0));
  pbf::write_surface(scene, pool, tmp / "a.vdb");
  pbf::write_surface(scene, pool, tmp / "b.vdb");
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    pbf::write_surface(scene, pool, tmp / "c.vdb");
  }
  const std::string a = read_file(tmp / "a.vdb");
  CHECK(a.size() > 1000);
  CHECK(a == read_file(tmp / "b.vdb"));
  CHECK(a == read_file(tmp / "c.vdb"));

  // A different frame gets a different file UUID (readers key their caches on it).
  pbf::ParticleFrame moved = pool;
  moved.positions[0] += 0.001f;
  pbf::write_surface(scene, moved, tmp / "d.vdb");
  openvdb::io::File fa((tmp / "a.vdb").string()), fd((tmp / "d.vdb").string());
  fa.open();
  fd.open();
  CHECK(fa.getUniqueTag() != fd.getUniqueTag());
}

TEST_CASE("surface files: written atomically, empty frames too, bad input and bad paths refused", "[surface]") {
  const fs::path tmp = fresh_dir("surface-atomic");
  const pbf::Scene scene = surface_scene();
  pbf::write_surface(scene, pbf::ParticleFrame{}, tmp / "sub" / "empty.vdb");
  CHECK(names_in(tmp / "sub") == std::vector<std::string>{"empty.vdb"});  // no temporary left behind
  const auto empty = find_grid<openvdb::FloatGrid>(read_all(tmp / "sub" / "empty.vdb"), "surface");
  REQUIRE(empty);
  CHECK(empty->activeVoxelCount() == 0);
  CHECK(empty->getGridClass() == openvdb::GRID_LEVEL_SET);

  pbf::ParticleFrame broken = lattice_ball(Vec3d(0.2, 0.2, 0.2), 0.1);
  broken.positions[4] = std::nanf("");
  CHECK_THROWS_AS(pbf::write_surface(scene, broken, tmp / "nan.vdb"), pbf::InputError);
  CHECK_FALSE(fs::exists(tmp / "nan.vdb"));

  std::ofstream(tmp / "a_file") << "not a folder";
  CHECK_THROWS_AS(pbf::write_surface(scene, lattice_ball(Vec3d(0.2, 0.2, 0.2), 0.1), tmp / "a_file" / "x.vdb"),
                  pbf::IoError);
}

TEST_CASE("a VDB write that fails part-way keeps the previous surface file intact", "[surface][atomic]") {
  const fs::path tmp = fresh_dir("surface-atomic-fail");
  const pbf::Scene scene = surface_scene();
  const fs::path path = tmp / "pool.0003.vdb";
  pbf::write_surface(scene, lattice_ball(Vec3d(0.2, 0.2, 0.2), 0.06), path);
  pbf::test::check_failed_write_keeps_previous(
      path, [&] { pbf::write_surface(scene, lattice_ball(Vec3d(0.2, 0.2, 0.2), 0.1), path); });
  CHECK(find_grid<openvdb::FloatGrid>(read_all(path), "surface"));  // still the whole earlier file
}

// ------------------------------------------------------------------------------------------
// `pbf surface DIR` through the binary

TEST_CASE("pbf surface DIR: the same files as surfacing the frames inline", "[surface][cli]") {
  const fs::path tmp = fresh_dir("surface-folder");
  const fs::path dir = tmp / "out";
  make_output_folder(dir, {0, 1, 2});

  const CommandResult run = run_pbf("surface " + shell_arg(dir));
  INFO(run.output);
  REQUIRE(run.status == 0);
  CHECK(run.output.find("frame 2") != std::string::npos);  // one progress line per frame

  const pbf::Scene scene = pbf::load_scene((dir / "scene.yaml").string());
  for (int f : {0, 1, 2}) {
    const fs::path inline_vdb = tmp / "inline" / pbf::frame_file_name("pool", f, "vdb");
    pbf::write_surface(scene, pbf::read_vtu(dir / "particles" / pbf::frame_file_name("pool", f, "vtu")), inline_vdb);
    INFO("frame " << f);
    REQUIRE(fs::exists(vdb_of(dir, f)));
    CHECK(read_file(vdb_of(dir, f)) == read_file(inline_vdb));
    CHECK(find_grid<openvdb::FloatGrid>(read_all(vdb_of(dir, f)), "surface"));
  }

  SECTION("--frames A:B writes just those frames, quietly with --quiet") {
    fs::remove_all(dir / "surface");
    const CommandResult some = run_pbf("surface " + shell_arg(dir) + " --frames 1:2 --quiet");
    INFO(some.output);
    CHECK(some.status == 0);
    CHECK(some.output.empty());
    CHECK_FALSE(fs::exists(vdb_of(dir, 0)));
    CHECK(fs::exists(vdb_of(dir, 1)));
    CHECK(fs::exists(vdb_of(dir, 2)));
  }
}

TEST_CASE("pbf surface: bad folders and frames give a clear message and a non-zero exit", "[surface][cli]") {
  const fs::path tmp = fresh_dir("surface-bad");
  const fs::path dir = tmp / "out";

  SECTION("no such folder") {
    const CommandResult run = run_pbf("surface " + shell_arg(tmp / "nowhere"));
    CHECK(run.status == 2);
    CHECK(run.output.find("nowhere") != std::string::npos);
  }
  SECTION("a folder with no frames") {
    make_output_folder(dir, {});
    const CommandResult run = run_pbf("surface " + shell_arg(dir));
    INFO(run.output);
    CHECK(run.status == 2);
    CHECK(run.output.find("no particle frames") != std::string::npos);
  }
  SECTION("a missing frame in the range: the others are still done") {
    make_output_folder(dir, {0, 2});
    const CommandResult run = run_pbf("surface " + shell_arg(dir) + " --frames 0:2");
    INFO(run.output);
    CHECK(run.status == 1);
    CHECK(run.output.find("frame 1 failed") != std::string::npos);
    CHECK(run.output.find("pool.0001.vtu") != std::string::npos);
    CHECK(fs::exists(vdb_of(dir, 0)));
    CHECK(fs::exists(vdb_of(dir, 2)));
  }
  SECTION("an unreadable VTU: the others are still done") {
    make_output_folder(dir, {0, 1, 2});
    std::ofstream(dir / "particles" / "pool.0001.vtu", std::ios::trunc) << "<VTKFile> truncated";
    const CommandResult run = run_pbf("surface " + shell_arg(dir));
    INFO(run.output);
    CHECK(run.status == 1);
    CHECK(run.output.find("frame 1 failed") != std::string::npos);
    CHECK(run.output.find("pool.0001.vtu") != std::string::npos);
    CHECK(fs::exists(vdb_of(dir, 0)));
    CHECK_FALSE(fs::exists(vdb_of(dir, 1)));
    CHECK(fs::exists(vdb_of(dir, 2)));
  }
  SECTION("a bad --frames range") {
    make_output_folder(dir, {0});
    const CommandResult run = run_pbf("surface " + shell_arg(dir) + " --frames 3:1");
    CHECK(run.status == 2);
    CHECK(run.output.find("--frames") != std::string::npos);
  }
}

TEST_CASE("pbf run with output.surface and output.mesh, then pbf surface --mesh and pbf mesh: the same files",
          "[surface][cli][run]") {
  const fs::path tmp = fresh_dir("surface-inline");
  const fs::path scene_file = tmp / "drop.yaml";
  std::ofstream(scene_file) << R"(name: drop
output:
  fps: 30
  frames: 2
  surface:
    enabled: true
  mesh:
    enabled: true
    formats: [ply, vtp, obj]
solver:
  particle_spacing: 0.04
domain:
  min: [0, 0, 0]
  max: [0.4, 0.4, 0.4]
fluid:
  - box: { min: [0.0, 0.0, 0.0], max: [0.4, 0.12, 0.4] }
  - sphere: { center: [0.2, 0.3, 0.2], radius: 0.06 }
)";
  const fs::path dir = tmp / "out";
  const CommandResult sim = run_pbf("run " + shell_arg(scene_file) + " -o " + shell_arg(dir) + " --quiet");
  INFO(sim.output);
  REQUIRE(sim.status == 0);
  fs::rename(dir / "surface", tmp / "inline_surface");
  fs::rename(dir / "mesh", tmp / "inline_mesh");

  const CommandResult post = run_pbf("surface " + shell_arg(dir) + " --quiet --mesh");
  INFO(post.output);
  REQUIRE(post.status == 0);
  for (int f = 0; f <= 2; ++f) {
    const std::string name = pbf::frame_file_name("drop", f, "vdb");
    INFO(name);
    REQUIRE(fs::exists(tmp / "inline_surface" / name));
    CHECK(read_file(dir / "surface" / name) == read_file(tmp / "inline_surface" / name));
    for (const char* ext : {"ply", "vtp", "obj"}) {
      const std::string mesh = pbf::frame_file_name("drop", f, ext);
      INFO(mesh);
      REQUIRE(fs::exists(tmp / "inline_mesh" / mesh));
      CHECK(read_file(dir / "mesh" / mesh) == read_file(tmp / "inline_mesh" / mesh));
    }
  }
  CHECK(read_file(dir / "mesh" / "drop.pvd") == read_file(tmp / "inline_mesh" / "drop.pvd"));

  // `pbf mesh` writes the same meshes and no VDB.
  fs::remove_all(dir / "surface");
  fs::remove_all(dir / "mesh");
  const CommandResult mesh = run_pbf("mesh " + shell_arg(dir) + " --frames 1");
  INFO(mesh.output);
  REQUIRE(mesh.status == 0);
  CHECK(mesh.output.find("frame 1") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "surface"));
  CHECK(read_file(dir / "mesh" / "drop.0001.ply") == read_file(tmp / "inline_mesh" / "drop.0001.ply"));

  // --method overrides the scene's method (and so changes the file).
  const CommandResult density = run_pbf("surface " + shell_arg(dir) + " --frames 1 --quiet --method density");
  INFO(density.output);
  REQUIRE(density.status == 0);
  CHECK(read_file(dir / "surface" / "drop.0001.vdb") != read_file(tmp / "inline_surface" / "drop.0001.vdb"));
  CHECK(run_pbf("surface " + shell_arg(dir) + " --method splash").status == 2);
}

// ------------------------------------------------------------------------------------------
// Surface methods (density, spray, anisotropic) and meshes

namespace {

const pbf::SurfaceMethod kMethods[] = {pbf::SurfaceMethod::Density, pbf::SurfaceMethod::Spray,
                                       pbf::SurfaceMethod::Anisotropic};
const char* const kMethodNames[] = {"density", "spray", "anisotropic"};

pbf::Scene method_scene(pbf::SurfaceMethod method) {
  pbf::Scene scene = surface_scene();
  scene.output.surface.method = method;
  scene.output.surface.iso = pbf::surface_default_iso(method);
  return scene;
}

/// The level set of `frame` as written to a .vdb by the method and read back with OpenVDB.
openvdb::FloatGrid::Ptr surface_via_file(const pbf::Scene& scene, const pbf::ParticleFrame& frame, const fs::path& dir) {
  const fs::path path = dir / "s.vdb";
  pbf::write_surface(scene, frame, path);
  auto grid = find_grid<openvdb::FloatGrid>(read_all(path), "surface");
  REQUIRE(grid);
  return grid;
}

double volume_of(const openvdb::FloatGrid& grid) {
  return grid.activeVoxelCount() ? openvdb::tools::levelSetVolume(grid) : 0.0;
}

/// Drops of one particle each, 5 spacings apart (beyond every kernel), jittered.
pbf::ParticleFrame spray_cloud(int per_axis) {
  pbf::ParticleFrame f;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> offset(-kSpacing, kSpacing);
  for (int i = 0; i < per_axis; ++i)
    for (int j = 0; j < per_axis; ++j)
      for (int k = 0; k < per_axis; ++k)
        add_particle(f, Vec3d(0.1 + 5 * kSpacing * i + offset(rng), 0.1 + 5 * kSpacing * j + offset(rng),
                              0.1 + 5 * kSpacing * k + offset(rng)));
  return f;
}

/// A sheet one particle thick in the plane y = 0.2, jittered by 5% of a spacing.
pbf::ParticleFrame thin_sheet() {
  pbf::ParticleFrame f;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> offset(-0.05 * kSpacing, 0.05 * kSpacing);
  for (int i = 0; i < 25; ++i)
    for (int k = 0; k < 25; ++k)
      add_particle(f, Vec3d(kSpacing * (i + 0.5) + offset(rng), 0.2 + offset(rng), kSpacing * (k + 0.5) + offset(rng)));
  return f;
}

/// rms deviation from their mean of the pool's surface heights (voxels), and that mean (metres).
std::pair<double, double> pool_flatness(const openvdb::FloatGrid& surface) {
  double sum = 0, sum2 = 0;
  int n = 0;
  for (double x = 0.1; x <= 0.5; x += 0.0137)
    for (double z = 0.1; z <= 0.3; z += 0.0113) {
      const double height = zero_crossing(surface, Vec3d(x, 0.1, z), Vec3d(0, 1, 0), 0.2) + 0.1;
      sum += height;
      sum2 += height * height;
      ++n;
    }
  const double mean = sum / n;
  return {std::sqrt(std::max(0.0, sum2 / n - mean * mean)) / kVoxel, mean};
}

}  // namespace

TEST_CASE("spray method: volume within 5% of N s^3 on a resting block, a ball and a spray cloud", "[surface][methods]") {
  const fs::path tmp = fresh_dir("surface-volume");
  const double s3 = std::pow(kSpacing, 3);
  const pbf::ParticleFrame block = lattice_box(Vec3d(0), Vec3d(0.4, 0.3, 0.4), 0.1);
  const pbf::ParticleFrame ball = lattice_ball(Vec3d(0.51, 0.51, 0.51), 0.15);
  const pbf::ParticleFrame cloud = spray_cloud(5);

  const pbf::Scene spray = method_scene(pbf::SurfaceMethod::Spray);
  CHECK(volume_of(*surface_via_file(spray, block, tmp)) == Approx(block.size() * s3).epsilon(0.05));
  CHECK(volume_of(*surface_via_file(spray, ball, tmp)) == Approx(ball.size() * s3).epsilon(0.05));

  // Lone drops are 2.5 voxels across at the default resolution, too few for any level set to
  // hold their volume (docs/surface.md); at 8 voxels per spacing the file holds it.
  pbf::Scene fine = spray;
  fine.output.surface.voxel_size = kSpacing / 8;
  const auto drops = surface_via_file(fine, cloud, tmp);
  CHECK(volume_of(*drops) == Approx(cloud.size() * s3).epsilon(0.05));
  std::vector<openvdb::FloatGrid::Ptr> pieces;
  openvdb::tools::segmentSDF(*drops, pieces);
  CHECK(pieces.size() == cloud.size());  // one drop per particle, none merged, none lost

  // The density method loses every lone drop: what the spray method is for.
  pbf::Scene density = method_scene(pbf::SurfaceMethod::Density);
  density.output.surface.voxel_size = kSpacing / 8;
  CHECK(volume_of(*surface_via_file(density, cloud, tmp)) < 0.01 * cloud.size() * s3);
}

TEST_CASE("surface methods: resting block and ball keep their volume", "[surface][methods]") {
  const fs::path tmp = fresh_dir("surface-volume-methods");
  const double s3 = std::pow(kSpacing, 3);
  const int m = GENERATE(0, 1, 2);
  INFO("method " << kMethodNames[m]);
  // The anisotropic method's smoothing, unshortened, pulls the surface layer in by ~0.3 spacing
  // (9% of this 20 x 15 x 20 block): the shortened shift must keep it within 5% too.
  const double tolerance = 0.05;
  const pbf::ParticleFrame block = lattice_box(Vec3d(0), Vec3d(0.4, 0.3, 0.4), 0.1);
  const pbf::ParticleFrame ball = lattice_ball(Vec3d(0.51, 0.51, 0.51), 0.15);
  const pbf::Scene scene = method_scene(kMethods[m]);
  CHECK(volume_of(*surface_via_file(scene, block, tmp)) == Approx(block.size() * s3).epsilon(tolerance));
  CHECK(volume_of(*surface_via_file(scene, ball, tmp)) == Approx(ball.size() * s3).epsilon(tolerance));
}

TEST_CASE("ball: radius within half a voxel on every axis (density and spray)", "[surface][methods]") {
  const fs::path tmp = fresh_dir("surface-radius");
  // Centred between lattice points: no single particle sits on a pole at exactly R (centred on
  // a lattice point, six lone particles would; the spray method gives each its drop).
  const Vec3d centre(0.5, 0.5, 0.5);
  const double radius = 0.2;
  const pbf::ParticleFrame ball = lattice_ball(centre, radius);
  const int m = GENERATE(0, 1);
  INFO("method " << kMethodNames[m]);
  const auto surface = surface_via_file(method_scene(kMethods[m]), ball, tmp);
  const Vec3d axes[6] = {Vec3d(1, 0, 0), Vec3d(-1, 0, 0), Vec3d(0, 1, 0), Vec3d(0, -1, 0), Vec3d(0, 0, 1), Vec3d(0, 0, -1)};
  for (const Vec3d& dir : axes) {
    INFO("direction " << dir);
    CHECK(zero_crossing(*surface, centre, dir, 2 * radius) == Approx(radius).margin(0.5 * kVoxel));
  }
}

TEST_CASE("flat pool comes out flat with every method", "[surface][methods]") {
  const fs::path tmp = fresh_dir("surface-flat");
  const pbf::ParticleFrame pool = lattice_box(Vec3d(0), Vec3d(0.6, 0.2, 0.4), 0.1);  // true surface at 0.2
  const int m = GENERATE(0, 1, 2);
  INFO("method " << kMethodNames[m]);
  const auto [rms, height] = pool_flatness(*surface_via_file(method_scene(kMethods[m]), pool, tmp));
  INFO("rms " << rms << " voxels, mean height " << height);
  CHECK(rms < 0.15);
  CHECK(height == Approx(0.2).margin(0.5 * kVoxel));
}

TEST_CASE("thin sheet, one particle thick: one connected piece (spray, anisotropic)", "[surface][methods]") {
  const fs::path tmp = fresh_dir("surface-sheet");
  const pbf::ParticleFrame sheet = thin_sheet();
  const int m = GENERATE(1, 2);
  INFO("method " << kMethodNames[m]);
  const auto surface = surface_via_file(method_scene(kMethods[m]), sheet, tmp);
  std::vector<openvdb::FloatGrid::Ptr> pieces;
  openvdb::tools::segmentSDF(*surface, pieces);
  CHECK(pieces.size() == 1);
}

TEST_CASE("anisotropic kernels: spheres inside, flat discs at the surface, small spheres alone", "[surface][methods]") {
  pbf::SurfaceParams params = pbf::surface_params(method_scene(pbf::SurfaceMethod::Anisotropic));
  pbf::ParticleFrame pool = lattice_box(Vec3d(0), Vec3d(0.4, 0.2, 0.4));
  add_particle(pool, Vec3d(0.11, 0.21, 0.11));  // a bump on the surface
  add_particle(pool, Vec3d(1, 1, 1));  // alone
  const pbf::SplatKernels k = pbf::particle_kernels(pool, params);
  REQUIRE(k.metrics.size() == 6 * pool.size());
  const double h = params.kernel_radius;
  auto index_of = [&](const Vec3d& p) {
    for (std::size_t i = 0; i < pool.size(); ++i)
      if ((Vec3d(pool.positions[3 * i], pool.positions[3 * i + 1], pool.positions[3 * i + 2]) - p).length() < 1e-6) return i;
    FAIL("no particle at " << p.x() << " " << p.y() << " " << p.z());
    return std::size_t(0);
  };
  auto metric = [&](std::size_t i) {
    const float* m = &k.metrics[6 * i];
    return openvdb::Mat3d(m[0], m[1], m[2], m[1], m[3], m[4], m[2], m[4], m[5]);
  };
  // Inside (5 spacings from every face): the sphere of radius h, centre unmoved.
  const std::size_t inner = index_of(Vec3d(0.21, 0.11, 0.21));
  const openvdb::Mat3d mi = metric(inner);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) CHECK(mi(a, b) * h * h == Approx(a == b ? 1.0 : 0.0).margin(0.03));
  CHECK(k.centres[3 * inner + 1] == Approx(0.11).margin(1e-5));
  // Top layer: thinner along y (the normal) than along x and z; a flat surface stays in place
  // (the smoothing's shift is shortened by a flat surface's), a bump moves in.
  const std::size_t top = index_of(Vec3d(0.21, 0.19, 0.21));
  const openvdb::Mat3d mt = metric(top);
  const double ay = 1 / std::sqrt(mt(1, 1)), ax = 1 / std::sqrt(mt(0, 0)), az = 1 / std::sqrt(mt(2, 2));
  CHECK(ay < 0.7 * ax);
  CHECK(ax == Approx(az).epsilon(0.02));
  CHECK(std::abs(mt(0, 1)) * h * h < 0.01);
  CHECK(k.centres[3 * top + 1] == Approx(0.19).margin(1e-5));
  const std::size_t bump = pool.size() - 2;
  CHECK(k.centres[3 * bump + 1] < 0.21 - 0.1 * kSpacing);
  CHECK(k.centres[3 * bump + 0] == Approx(0.11).margin(1e-5));
  // Alone: a sphere of half the kernel radius (Yu & Turk's kn = 0.5), weighted to keep the integral.
  const std::size_t lone = pool.size() - 1;
  const openvdb::Mat3d ml = metric(lone);
  CHECK(ml(0, 0) * h * h == Approx(4.0).epsilon(1e-4));
  CHECK(ml(1, 1) == Approx(ml(0, 0)));
  CHECK(k.weights[lone] == Approx(8 * k.weights[inner]).epsilon(0.1));
}

namespace {

/// Edges of a triangle mesh read back with VTK: closed, manifold and consistently oriented when
/// every directed edge appears exactly once and its reverse exactly once.
struct MeshCheck {
  std::size_t triangles = 0;
  std::size_t bad_edges = 0;  ///< directed edges seen twice, or without their reverse
  double volume = 0;          ///< signed (divergence theorem): > 0 when faces wind outward
  double normals_agree = 0;   ///< fraction of triangles whose winding normal agrees with the vertex normals
};

MeshCheck check_mesh(vtkPolyData* data) {
  MeshCheck c;
  std::map<std::pair<vtkIdType, vtkIdType>, int> directed;
  vtkCellArray* polys = data->GetPolys();
  vtkDataArray* normals = data->GetPointData()->GetNormals();
  auto point = [&](vtkIdType i) {
    double p[3];
    data->GetPoint(i, p);
    return Vec3d(p[0], p[1], p[2]);
  };
  std::size_t agree = 0;
  const vtkIdType* ids = nullptr;
  vtkIdType count = 0;
  for (polys->InitTraversal(); polys->GetNextCell(count, ids);) {
    REQUIRE(count == 3);
    ++c.triangles;
    for (int a = 0; a < 3; ++a) ++directed[{ids[a], ids[(a + 1) % 3]}];
    const Vec3d p0 = point(ids[0]), p1 = point(ids[1]), p2 = point(ids[2]);
    c.volume += p0.dot(p1.cross(p2)) / 6;
    if (normals) {
      Vec3d n(0.0);
      for (int a = 0; a < 3; ++a) n += Vec3d(normals->GetTuple3(ids[a]));
      agree += n.dot((p1 - p0).cross(p2 - p0)) > 0;
    }
  }
  for (const auto& [edge, seen] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (seen != 1 || reverse == directed.end() || reverse->second != 1) ++c.bad_edges;
  }
  c.normals_agree = c.triangles ? double(agree) / c.triangles : 0;
  return c;
}

template <class Reader>
vtkSmartPointer<vtkPolyData> read_poly(const fs::path& path) {
  vtkNew<Reader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkSmartPointer<vtkPolyData> data = reader->GetOutput();
  REQUIRE(data);
  return data;
}

pbf::Scene mesh_scene(const std::vector<pbf::MeshOutput::Format>& formats) {
  pbf::Scene scene = surface_scene();
  scene.output.mesh.enabled = true;
  scene.output.mesh.formats = formats;
  return scene;
}

}  // namespace

TEST_CASE("meshes: closed, manifold, outward, with fluid velocity, PLY, VTP and OBJ read back with VTK", "[surface][mesh]") {
  const fs::path tmp = fresh_dir("surface-mesh");
  using F = pbf::MeshOutput::Format;
  const pbf::Scene scene = mesh_scene({F::Ply, F::Vtp, F::Obj});
  const Vec3d velocity(0.5, -1, 0.25);
  pbf::ParticleFrame frame = lattice_box(Vec3d(0), Vec3d(0.3, 0.2, 0.3), 0.1, velocity);
  add_particle(frame, Vec3d(0.15, 0.4, 0.15), velocity);  // a lone drop above: its own closed piece
  frame.frame = 3;
  frame.time = 0.1;
  const auto written = pbf::write_surface_outputs(scene, frame, tmp, true, true);
  CHECK(written == std::vector<fs::path>{tmp / "surface/test.0003.vdb", tmp / "mesh/test.0003.ply",
                                         tmp / "mesh/test.0003.vtp", tmp / "mesh/test.0003.obj", tmp / "mesh/test.pvd"});
  for (const fs::path& file : written) CHECK(fs::is_regular_file(file));
  const fs::path mesh_dir = tmp / "mesh";
  const double expected = frame.size() * std::pow(kSpacing, 3);
  const auto level_set = find_grid<openvdb::FloatGrid>(read_all(tmp / "surface" / "test.0003.vdb"), "surface");
  REQUIRE(level_set);

  for (const char* ext : {"ply", "vtp", "obj"}) {
    INFO(ext);
    const fs::path path = mesh_dir / pbf::frame_file_name("test", 3, ext);
    REQUIRE(fs::exists(path));
    vtkSmartPointer<vtkPolyData> data = std::string(ext) == "ply"   ? read_poly<vtkPLYReader>(path)
                                        : std::string(ext) == "vtp" ? read_poly<vtkXMLPolyDataReader>(path)
                                                                    : read_poly<vtkOBJReader>(path);
    const MeshCheck c = check_mesh(data);
    CHECK(c.triangles > 1000);
    CHECK(c.bad_edges == 0);
    CHECK(c.volume > 0);  // outward
    CHECK(c.volume == Approx(volume_of(*level_set)).epsilon(0.02));
    CHECK(c.normals_agree > 0.99);
  }

  // The VTP carries the velocity and the time; every particle moves alike, so every vertex does.
  vtkSmartPointer<vtkPolyData> vtp = read_poly<vtkXMLPolyDataReader>(mesh_dir / "test.0003.vtp");
  vtkDataArray* v = vtp->GetPointData()->GetArray("velocity");
  REQUIRE(v);
  REQUIRE(v->GetNumberOfTuples() == vtp->GetNumberOfPoints());
  for (vtkIdType i = 0; i < v->GetNumberOfTuples(); ++i) {
    const double* t = v->GetTuple3(i);
    REQUIRE(Vec3d(t[0], t[1], t[2]).length() > 0.5 * velocity.length());  // no vertex outside the field
    REQUIRE((Vec3d(t[0], t[1], t[2]) - velocity).length() < 1e-4);
  }
  vtkDataArray* time = vtp->GetFieldData()->GetArray("TimeValue");
  REQUIRE(time);
  CHECK(time->GetTuple1(0) == 0.1);
  // The series index lists the frame.
  const std::string pvd = read_file(mesh_dir / "test.pvd");
  CHECK(pvd.find("file=\"test.0003.vtp\"") != std::string::npos);
  CHECK(expected > 0);
}

TEST_CASE("mesh adaptivity: fewer triangles, still closed and outward", "[surface][mesh]") {
  const fs::path tmp = fresh_dir("surface-adaptive");
  pbf::Scene scene = mesh_scene({pbf::MeshOutput::Format::Vtp});
  const pbf::ParticleFrame ball = lattice_ball(Vec3d(0.51, 0.51, 0.51), 0.2);
  pbf::write_surface_outputs(scene, ball, tmp / "uniform", false, true);
  scene.output.mesh.adaptivity = 0.25;
  pbf::write_surface_outputs(scene, ball, tmp / "adaptive", false, true);
  const MeshCheck uniform = check_mesh(read_poly<vtkXMLPolyDataReader>(tmp / "uniform" / "mesh" / "test.0000.vtp"));
  const MeshCheck adaptive = check_mesh(read_poly<vtkXMLPolyDataReader>(tmp / "adaptive" / "mesh" / "test.0000.vtp"));
  CHECK(adaptive.triangles < 0.8 * uniform.triangles);
  CHECK(adaptive.bad_edges == 0);
  CHECK(adaptive.volume == Approx(uniform.volume).epsilon(0.03));
  CHECK_FALSE(fs::exists(tmp / "uniform" / "surface"));  // meshes only: no VDB asked for
}

TEST_CASE("meshes and VDBs of every method: bitwise identical on rerun and with one thread", "[surface][mesh]") {
  const fs::path tmp = fresh_dir("surface-mesh-determinism");
  using F = pbf::MeshOutput::Format;
  pbf::Scene scene = mesh_scene({F::Ply, F::Vtp, F::Obj});
  const int m = GENERATE(0, 1, 2);
  INFO("method " << kMethodNames[m]);
  scene.output.surface.method = kMethods[m];
  scene.output.surface.iso = pbf::surface_default_iso(kMethods[m]);
  pbf::ParticleFrame frame = lattice_box(Vec3d(0), Vec3d(0.3, 0.2, 0.3), 0.2, Vec3d(0.1, 0, 0));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 0.3);
  for (int i = 0; i < 200; ++i) add_particle(frame, Vec3d(u(rng), 0.25 + u(rng), u(rng)), Vec3d(0, 1, 0));
  pbf::write_surface_outputs(scene, frame, tmp / "a", true, true);
  pbf::write_surface_outputs(scene, frame, tmp / "b", true, true);
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    pbf::write_surface_outputs(scene, frame, tmp / "c", true, true);
  }
  for (const std::string rel : {"surface/test.0000.vdb", "mesh/test.0000.ply", "mesh/test.0000.vtp", "mesh/test.0000.obj"}) {
    INFO(rel);
    const std::string a = read_file(tmp / "a" / rel);
    CHECK(a.size() > 1000);
    CHECK(a == read_file(tmp / "b" / rel));
    CHECK(a == read_file(tmp / "c" / rel));
  }
}

TEST_CASE("a surface write that fails names the final file and its reason, and leaves no truncated .vdb",
          "[surface][limits]") {
  const fs::path tmp = fresh_dir("surface-full");
  const pbf::Scene scene = surface_scene();
  const pbf::ParticleFrame ball = lattice_ball(Vec3d(0.2, 0.2, 0.2), 0.1);
  const fs::path path = tmp / "surface.0001.vdb";
  pbf::write_surface(scene, ball, path);
  const std::uintmax_t size = fs::file_size(path);
  fs::remove(path);
  std::string message;
  {
    // Writes past half the file fail as on a full disk: io::File used to ignore that and leave
    // the truncated half under the final name.
    pbf::test::FileSizeLimit limit(size / 2);
    try {
      pbf::write_surface(scene, ball, path);
    } catch (const pbf::IoError& e) {
      message = e.what();
    }
  }
  CHECK(message == path.string() + ": cannot write (File too large)");
  CHECK_FALSE(fs::exists(path));
  CHECK(fs::is_empty(tmp));
}
