#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "pbf/cl.hpp"
#include "pbf/emission.hpp"
#include "pbf/key_location.hpp"
#include "pbf/memory.hpp"
#include "pbf/geometry.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"

namespace pbf::app {

namespace {

std::string substeps_text(const Scene& scene) {
  const SolverSettings& s = scene.solver;
  if (s.substeps > 0) return std::to_string(s.substeps) + " substeps per frame (fixed)";
  std::ostringstream t;
  t << "substeps per frame from the flow: max speed x dt <= " << s.cfl << " x spacing, at most " << substep_limit(scene);
  if (s.max_substeps == 0) t << " (auto: from the spacing, fps and the fastest speed the scene can reach)";
  return t.str();
}

std::string iterations_text(const SolverSettings& s) {
  if (s.iterations > 0) return std::to_string(s.iterations) + " iterations per step (fixed)";
  std::ostringstream t;
  t << "iterate until the mean compression is <= " << 100 * s.max_density_error << "% (" << s.min_iterations << " to "
    << s.max_iterations << " iterations)";
  return t.str();
}

int validate(const std::string& path, const std::string& device_id) {
  const Scene scene = resolve_solver_defaults(load_scene(path));
  for (const std::string& w : scene.warnings) std::cerr << "pbf: warning: " << w << "\n";
  const DeviceInfo device = choose_device(device_id);
  std::size_t particles = 0, capacity = 0;
  const std::vector<EmitterPlan> plans = plan_emitters(scene);
  try {
    particles = fill_lattice_for_device(scene, device).positions.size();
    capacity = static_cast<std::size_t>(device_capacity(scene, plans, particles, device));  // as the solver sizes it
  } catch (const SceneError& e) {
    throw with_location(scene, e);  // the memory estimate names the key; the file says where it is
  }
  check_enabled_outputs_fit_memory(scene, static_cast<double>(capacity));  // as `pbf run` does
  const SolverConstants c = derive_constants(scene);
  const std::uint64_t memory = estimate_device_memory(scene, capacity);
  std::cout << path << ": valid scene \"" << scene.name << "\"\n"
            << "  particles:   " << particles << (plans.empty() ? "" : " initially") << "\n";
  if (!plans.empty() || scene.solver.max_particles > 0 || !scene.sinks.empty()) {
    double rate = 0;
    for (const EmitterPlan& p : plans) rate += p.volume_rate(scene.solver.particle_spacing);
    std::cout << "  capacity:    " << capacity << " particles ("
              << (scene.solver.max_particles > 0 ? "solver.max_particles" : "auto: the initial fluid plus the emitters' injections")
              << ")\n"
              << "  emitters:    " << plans.size() << " injecting " << rate << " m^3/s while on; " << scene.sinks.size()
              << " sinks\n";
  }
  std::cout
            << "  grid:        " << c.grid_dims[0] << " x " << c.grid_dims[1] << " x " << c.grid_dims[2]
            << " cells of " << scene.solver.kernel_radius << " m\n"
            << "  frames:      0.." << scene.output.frames << " at " << scene.output.fps << " fps\n"
            << "  time step:   " << substeps_text(scene) << "\n"
            << "  solve:       " << iterations_text(scene.solver) << "\n"
            << "  memory:      about " << ((memory + (1u << 20) - 1) >> 20) << " MiB of device memory\n";
  for (std::size_t i = 0; i < scene.colliders.size(); ++i) {
    const ShapeFile& f = scene.colliders[i].file;
    if (!f.shape) continue;
    const SolidShape& g = *f.shape;
    std::cout << "  collider " << i << ":  " << f.file << ": " << g.triangles.size() << " triangles, "
              << (g.closed() ? "closed" : "not closed (unsigned distance)") << "; distance grid " << g.dims[0] << " x "
              << g.dims[1] << " x " << g.dims[2] << " voxels of " << g.voxel << " m ("
              << format_bytes(4.0 * static_cast<double>(g.distance.size())) << ")\n";
  }
  if (scene.output.surface.enabled)
    std::cout << "  surface:     at least " << format_bytes(static_cast<double>(estimate_surface_memory(scene, particles)))
              << " of host memory per frame (voxels of " << scene.output.surface.voxel_size << " m)\n";
  std::cout << "  device:      " << device.id << " " << device.name << " (" << (device.global_memory >> 20)
            << " MiB): fits\n";
  return 0;
}

}  // namespace

void add_validate_command(CLI::App& app, Commands& commands) {
  auto path = std::make_shared<std::string>();
  auto device = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("validate", "Check a scene without running it: particle count, grid, memory");
  sub->footer("Exit status 0 when the scene is valid and fits the device, 2 with one file:line:col message otherwise.");
  sub->add_option("scene", *path, "Scene file (YAML)")->required()->check(CLI::ExistingFile);
  sub->add_option("--device", *device, "OpenCL device id as `pbf devices` lists it");
  commands.push_back({sub, [path, device] { return validate(*path, *device); }});
}

}  // namespace pbf::app
