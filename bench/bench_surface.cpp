/// @file bench_surface.cpp
/// @brief pbf-bench-surface: seconds per frame and peak memory of pbf's surfacing, next to
/// OpenVDB's own tools on the same particles in the same run.
///
/// Methods, each run in its own forked child so that its peak resident memory (ru_maxrss from
/// wait4) is its own:
///   density     output.surface.method density: build_surface (+ mesh and write_vdb, timed apart)
///   spray       the same with method spray (the default)
///   anisotropic the same with method anisotropic
///   pbf-smooth  density with one smoothing pass
///   pbf-fsm     density re-distanced with OpenVDB's fast sweeping (tools::fogToSdf) instead
///   p2ls        tools::ParticlesToLevelSet, one sphere of radius = spacing per particle
///   rebuild     pbf's density splat + tools::levelSetRebuild at the same iso (mesh + re-scan)
/// The particles are a frame read from a VTU (--frame, e.g. a dam-break splash written by
/// `pbf run`) or synthetic but dam-break-like: a tall column and a shallow pool on the rest
/// lattice, plus 10% splash particles at random (fixed seed) positions above the pool.
/// The method rows also measure their level set (volume over N s^3, area) and mesh (pieces, handles).
/// Nothing here starts TBB before forking (children would inherit a dead thread pool).
#include <openvdb/tools/LevelSetMeasure.h>
#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/ParticlesToLevelSet.h>
#include <openvdb/tools/ValueTransformer.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "pbf/io.hpp"
#include "pbf/surface.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::size_t particles = 100000;
  int repeat = 3;
  int threads = 0;  ///< 0: TBB's default
  double spacing = 0.01;
  std::string frame;  ///< a VTU to surface instead of the synthetic frame
  std::string methods = "density,spray,anisotropic,pbf-smooth,pbf-fsm,p2ls,rebuild";
};

void usage() {
  std::fprintf(stderr,
               "usage: pbf-bench-surface [--particles N | --frame FILE.vtu] [--repeat R] [--threads T]\n"
               "                         [--spacing S] [--methods density,spray,anisotropic,pbf-smooth,\n"
               "                         pbf-fsm,p2ls,rebuild]\n"
               "Seconds per frame (median of R) and peak memory of each surfacing method on one\n"
               "frame (FILE.vtu, particle spacing S; or a synthetic dam-break-like frame of N\n"
               "particles), voxel = spacing / 2.\n");
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        usage();
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--particles") o.particles = std::stoul(value());
    else if (arg == "--repeat") o.repeat = std::max(1, std::stoi(value()));
    else if (arg == "--threads") o.threads = std::stoi(value());
    else if (arg == "--spacing") o.spacing = std::stod(value());
    else if (arg == "--methods") o.methods = value();
    else if (arg == "--frame") o.frame = value();
    else {
      usage();
      std::exit(arg == "--help" || arg == "-h" ? 0 : 2);
    }
  }
  return o;
}

/// Appends the rest-lattice points of the box [lo, lo + n * s) (n points per axis).
void add_block(pbf::ParticleFrame& f, const double lo[3], const std::size_t n[3], double s) {
  for (std::size_t i = 0; i < n[0]; ++i)
    for (std::size_t j = 0; j < n[1]; ++j)
      for (std::size_t k = 0; k < n[2]; ++k) {
        f.positions.insert(f.positions.end(), {static_cast<float>(lo[0] + s * (i + 0.5)),
                                               static_cast<float>(lo[1] + s * (j + 0.5)),
                                               static_cast<float>(lo[2] + s * (k + 0.5))});
        f.velocities.insert(f.velocities.end(), {0.f, 0.f, 0.f});
      }
}

/// 60% in a column (1 x 2 x 1), 30% in a pool four columns wide, 10% splash: about n particles.
pbf::ParticleFrame dam_break_frame(std::size_t n, double s) {
  pbf::ParticleFrame f;
  const auto column = static_cast<std::size_t>(std::cbrt(0.6 * n / 2.0));
  const std::size_t column_dims[3] = {column, 2 * column, column};
  const double column_lo[3] = {0, 0, 0};
  add_block(f, column_lo, column_dims, s);

  const std::size_t pool_x = 4 * column, pool_z = column;
  const auto pool_y = std::max<std::size_t>(1, static_cast<std::size_t>(0.3 * n / double(pool_x * pool_z)));
  const std::size_t pool_dims[3] = {pool_x, pool_y, pool_z};
  const double pool_lo[3] = {s * column, 0, 0};
  add_block(f, pool_lo, pool_dims, s);

  std::mt19937_64 rng(20240613);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::size_t splash = n > f.positions.size() / 3 ? n - f.positions.size() / 3 : 0;
  for (std::size_t i = 0; i < splash; ++i) {
    const double x = s * column * (1 + 4 * unit(rng)), y = s * pool_y * (1 + 3 * unit(rng)), z = s * column * unit(rng);
    f.positions.insert(f.positions.end(), {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
    f.velocities.insert(f.velocities.end(), {static_cast<float>(2 * unit(rng)), static_cast<float>(3 * unit(rng)), 0.f});
  }
  const std::size_t count = f.positions.size() / 3;
  f.densities.assign(count, 1000.f);
  f.ids.resize(count);
  for (std::size_t i = 0; i < count; ++i) f.ids[i] = static_cast<std::uint32_t>(i);
  return f;
}

/// OpenVDB's ParticleList interface over a ParticleFrame, one radius for all.
struct ParticleList {
  using PosType = openvdb::Vec3R;
  const pbf::ParticleFrame* frame;
  double radius;
  std::size_t size() const { return frame->positions.size() / 3; }
  void getPos(std::size_t n, openvdb::Vec3R& p) const {
    p = openvdb::Vec3R(frame->positions[3 * n], frame->positions[3 * n + 1], frame->positions[3 * n + 2]);
  }
  void getPosRad(std::size_t n, openvdb::Vec3R& p, openvdb::Real& r) const {
    getPos(n, p);
    r = radius;
  }
};

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// One timing sample of a method: the total and its named parts.
struct Sample {
  double total = 0;
  double part[3] = {0, 0, 0};
  double active_voxels = 0;
  double volume = 0;  ///< level set volume over N s^3 (method rows)
  double area = 0;    ///< m^2
  double pieces = 0;
  double triangles = 0;
  double euler = 0;   ///< V - E + F of the mesh (mesh rows)
};

/// The methods. Each returns its timing; the grid is dropped at the end of the call.
/// part 0: build_surface as `pbf surface` writes a VDB (no velocity); 2: writing the VDB.
/// With `measure`, also the level set's volume and area.
Sample run_pbf(const pbf::ParticleFrame& f, const pbf::SurfaceParams& p, const std::string& vdb_path, bool measure) {
  Sample s;
  auto t0 = Clock::now();
  pbf::SurfaceGrids grids = pbf::build_surface(f, p, false);
  s.part[0] = seconds_since(t0);
  auto t2 = Clock::now();
  pbf::write_vdb(grids, p, vdb_path);
  s.part[2] = seconds_since(t2);
  s.total = s.part[0];
  s.active_voxels = static_cast<double>(grids.surface->activeVoxelCount());
  if (measure && s.active_voxels > 0) {
    s.volume = openvdb::tools::levelSetVolume(*grids.surface) / (f.size() * std::pow(p.particle_spacing, 3));
    s.area = openvdb::tools::levelSetArea(*grids.surface);
  }
  return s;
}

/// The mesh as `pbf mesh` makes it: the build with the velocity splat, then volumeToMesh.
Sample run_pbf_mesh(const pbf::ParticleFrame& f, const pbf::SurfaceParams& p) {
  Sample s;
  auto t0 = Clock::now();
  const pbf::SurfaceGrids grids = pbf::build_surface(f, p, true);
  const pbf::SurfaceMesh mesh = pbf::level_set_to_mesh(*grids.surface, grids.velocity.get(), 0);
  s.total = seconds_since(t0);
  s.triangles = static_cast<double>(mesh.triangles.size());
  // Pieces: connected sets of triangles (union-find on shared vertices). A closed mesh has
  // E = 3F/2, so its Euler characteristic V - E + F = V - F/2 = 2 (pieces - handles).
  std::vector<std::uint32_t> parent(mesh.points.size());
  std::iota(parent.begin(), parent.end(), 0u);
  const auto root = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto& t : mesh.triangles) {
    parent[root(t[1])] = root(t[0]);
    parent[root(t[2])] = root(t[0]);
  }
  double pieces = 0;
  for (std::uint32_t v = 0; v < parent.size(); ++v) pieces += root(v) == v;
  s.pieces = pieces;
  s.euler = static_cast<double>(mesh.points.size()) - 0.5 * s.triangles;
  return s;
}

Sample run_p2ls(const pbf::ParticleFrame& f, const pbf::SurfaceParams& p) {
  Sample s;
  auto t0 = Clock::now();
  auto grid = openvdb::createLevelSet<openvdb::FloatGrid>(p.voxel_size, p.half_width);
  openvdb::tools::ParticlesToLevelSet<openvdb::FloatGrid> raster(*grid);
  raster.rasterizeSpheres(ParticleList{&f, p.particle_spacing});
  raster.finalize(true);
  s.total = seconds_since(t0);
  s.active_voxels = static_cast<double>(grid->activeVoxelCount());
  return s;
}

Sample run_rebuild(const pbf::ParticleFrame& f, const pbf::SurfaceParams& p) {
  Sample s;
  auto t0 = Clock::now();
  pbf::DensityField field = pbf::rasterize_density(f, p, false);
  s.part[0] = seconds_since(t0);
  auto t1 = Clock::now();
  // levelSetRebuild takes values below the iso value as inside: hand it iso - density.
  openvdb::tools::foreach(field.density->beginValueOn(),
                          [iso = static_cast<float>(p.iso)](const openvdb::FloatGrid::ValueOnIter& it) {
                            it.setValue(iso - *it);
                          });
  field.density->tree().root().setBackground(static_cast<float>(p.iso), true);
  auto grid = openvdb::tools::levelSetRebuild(*field.density, 0.f, float(p.half_width), float(p.half_width));
  s.part[1] = seconds_since(t1);
  s.total = s.part[0] + s.part[1];
  s.active_voxels = static_cast<double>(grid->activeVoxelCount());
  return s;
}

/// Result of one method, as the child reports it to the parent.
struct Report {
  Sample median;
  double peak_mb = 0;
  double cpu_per_frame = 0;  ///< user + system seconds of the child, per repetition
  bool ok = false;
};

Sample median_of(std::vector<Sample> samples) {
  std::sort(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) { return a.total < b.total; });
  return samples[samples.size() / 2];
}

/// Runs body repeat times in a forked child; returns the median sample and the child's peak RSS.
Report in_child(const Options& o, const std::function<Sample()>& body) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    std::unique_ptr<tbb::global_control> limit;
    if (o.threads > 0)
      limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);
    openvdb::initialize();
    std::vector<Sample> samples;
    for (int r = 0; r < o.repeat; ++r) samples.push_back(body());
    const Sample m = median_of(samples);
    const bool written = write(fds[1], &m, sizeof m) == static_cast<ssize_t>(sizeof m);
    close(fds[1]);
    _exit(written ? 0 : 1);
  }
  close(fds[1]);
  Report report;
  report.ok = read(fds[0], &report.median, sizeof report.median) == static_cast<ssize_t>(sizeof report.median);
  close(fds[0]);
  int status = 0;
  struct rusage usage {};
  wait4(pid, &status, 0, &usage);
  report.ok = report.ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  report.peak_mb = usage.ru_maxrss / 1024.0;  // Linux: kilobytes
  const double cpu = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  report.cpu_per_frame = cpu / o.repeat;
  return report;
}

bool wanted(const Options& o, const std::string& method) {
  return ("," + o.methods + ",").find("," + method + ",") != std::string::npos;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  pbf::ParticleFrame frame;
  if (o.frame.empty()) {
    frame = dam_break_frame(o.particles, o.spacing);
  } else {
    try {
      frame = pbf::read_vtu(o.frame);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pbf-bench-surface: %s\n", e.what());
      return 2;
    }
  }
  pbf::SurfaceParams params;
  params.particle_spacing = o.spacing;
  params.kernel_radius = 2 * o.spacing;
  params.voxel_size = o.spacing / 2;
  const std::string vdb_path =
      (std::filesystem::temp_directory_path() / ("pbf-bench-surface-" + std::to_string(getpid()) + ".vdb")).string();

  std::printf("%s: particles %zu, spacing %g, voxel %g (spacing/2), kernel radius %g, threads %s, median of %d\n",
              o.frame.empty() ? "synthetic" : o.frame.c_str(), frame.positions.size() / 3, o.spacing, params.voxel_size, params.kernel_radius,
              o.threads > 0 ? std::to_string(o.threads).c_str() : "default", o.repeat);
  std::printf("%-12s %9s %9s %9s %12s %s\n", "method", "s/frame", "cpu s", "peak MB", "band voxels", "notes");
  auto with_method = [&params](pbf::SurfaceMethod m) {
    pbf::SurfaceParams q = params;
    q.method = m;
    q.iso = pbf::surface_default_iso(m);
    return q;
  };
  const pbf::SurfaceParams density = with_method(pbf::SurfaceMethod::Density);
  const pbf::SurfaceParams spray = with_method(pbf::SurfaceMethod::Spray);
  const pbf::SurfaceParams anisotropic = with_method(pbf::SurfaceMethod::Anisotropic);

  pbf::SurfaceParams smooth = density;
  smooth.smoothing = 1;
  pbf::SurfaceParams sweeping = density;
  sweeping.redistance = pbf::Redistance::FastSweeping;
  struct Row {
    std::string name;
    std::function<Sample()> body;
    Report report;
    std::function<Sample()> measure;  ///< method rows: one run that also measures the level set
    std::function<Sample()> mesh;     ///< method rows: the mesh, timed in a child of its own
  };
  std::vector<Row> rows = {
      {"density", [&] { return run_pbf(frame, density, vdb_path, false); }, {},
       [&] { return run_pbf(frame, density, vdb_path, true); }, [&] { return run_pbf_mesh(frame, density); }},
      {"spray", [&] { return run_pbf(frame, spray, vdb_path, false); }, {},
       [&] { return run_pbf(frame, spray, vdb_path, true); }, [&] { return run_pbf_mesh(frame, spray); }},
      {"anisotropic", [&] { return run_pbf(frame, anisotropic, vdb_path, false); }, {},
       [&] { return run_pbf(frame, anisotropic, vdb_path, true); }, [&] { return run_pbf_mesh(frame, anisotropic); }},
      {"pbf-smooth", [&] { return run_pbf(frame, smooth, vdb_path, false); }, {}, {}},
      {"pbf-fsm", [&] { return run_pbf(frame, sweeping, vdb_path, false); }, {}, {}},
      {"p2ls", [&] { return run_p2ls(frame, params); }, {}, {}},
      {"rebuild", [&] { return run_rebuild(frame, params); }, {}, {}},
  };
  for (Row& row : rows) {
    if (!wanted(o, row.name)) continue;
    row.report = in_child(o, row.body);
    if (row.measure) {  // volume and area: in a child of their own, outside the timing and peak memory
      Options once = o;
      once.repeat = 1;
      const Report measured = in_child(once, row.measure);
      row.report.median.volume = measured.median.volume;
      row.report.median.area = measured.median.area;
    }
    Report mesh;
    if (row.mesh) mesh = in_child(o, row.mesh);
    const Sample& m = row.report.median;
    if (!row.report.ok) {
      std::printf("%-12s failed\n", row.name.c_str());
      continue;
    }
    char notes[400] = "";
    if (row.name != "p2ls" && row.name != "rebuild" && m.volume > 0)
      std::snprintf(notes, sizeof notes,
                    "write %.3f s more; volume %.3f N s^3, area %.2f m^2; mesh %.3f s, %.0f MB, %.0f tris, %.0f pieces, "
                    "%.0f handles",
                    m.part[2], m.volume, m.area, mesh.median.total, mesh.peak_mb, mesh.median.triangles,
                    mesh.median.pieces, mesh.median.pieces - 0.5 * mesh.median.euler);
    else if (row.name != "p2ls" && row.name != "rebuild")
      std::snprintf(notes, sizeof notes, "write %.3f s more", m.part[2]);
    else if (row.name == "rebuild")
      std::snprintf(notes, sizeof notes, "splat %.3f + levelSetRebuild %.3f", m.part[0], m.part[1]);
    std::printf("%-12s %9.3f %9.3f %9.0f %12.0f %s\n", row.name.c_str(), m.total, row.report.cpu_per_frame,
                row.report.peak_mb, m.active_voxels, notes);
    std::fflush(stdout);
  }
  std::remove(vdb_path.c_str());
  std::printf("s/frame: wall seconds to build the level set (median); cpu s: user + system seconds per frame of\n"
              "the method's process (pbf rows: building and writing the VDB); peak MB: its ru_maxrss. The mesh\n"
              "(with the velocity per vertex) is timed in a process of its own.\n");

  // Ratios: how many times faster (time) and leaner (memory) pbf is than each OpenVDB tool.
  const Report& ours = rows[0].report;
  if (ours.ok) {
    for (const Row& row : rows) {
      if ((row.name != "p2ls" && row.name != "rebuild") || !row.report.ok) continue;
      std::printf("ratio density/%-8s time %.2f (%.1fx faster), cpu %.2f, peak memory %.2f\n", row.name.c_str(),
                  ours.median.total / row.report.median.total, row.report.median.total / ours.median.total,
                  ours.cpu_per_frame / row.report.cpu_per_frame, ours.peak_mb / row.report.peak_mb);
    }
  }
  return 0;
}
