// The notes and warnings `pbf run` gives about the scene and the solve, apart from the folder's and the resume's.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "run_internal.hpp"

namespace pbf::run_detail {

namespace {

// A fixed count at a step too large for it holds the fluid by mass scaling, which changes the
// flow: the user hears it once, with what to do for the paper's flow. Deeper than about
// kLayersPerIteration layers of fluid per iteration it still erupts (at dt = 1/60 s, 40 layers
// with 4 iterations and 80 with 12 rest; 50 with 4, 60 with 6 and 80 with 8 erupt).
constexpr double kLayersPerIteration = 8;

}  // namespace

void note_mass_scaling(const Scene& scene, Solver& solver, const Note& note, const Note& warn) {
  const SolverSettings& settings = scene.solver;
  if (settings.iterations <= 0) return;
  // With CFL substeps the largest step is the frame's (one substep).
  const double dt = 1.0 / (scene.output.fps * std::max(settings.substeps, 1));
  if (mass_scaling_rate(scene, dt) <= 0) return;
  const std::array<double, 3> up = up_direction(scene);
  const std::vector<float> x = solver.read_frame(0).positions;
  std::vector<double> heights;
  for (std::size_t i = 0; i < x.size(); i += 3) heights.push_back(up[0] * x[i] + up[1] * x[i + 1] + up[2] * x[i + 2]);
  const auto [low, high] = std::minmax_element(heights.begin(), heights.end());
  const int layers = heights.empty() ? 0 : static_cast<int>(std::lround((*high - *low) / settings.particle_spacing)) + 1;
  char what[200];
  std::snprintf(what, sizeof what, " iterations at dt = 1/%.0f s cannot carry this domain's depth (load %.2f, above the %.2f they hold)",
                1 / dt, mass_scaling_load(scene, dt), kMassScalingLoadHeld);
  const std::string head = "solver.iterations: " + std::to_string(settings.iterations) + what;
  const std::string instead = "; for water, use solver.iterations: auto or more substeps";
  if (layers > kLayersPerIteration * settings.iterations)
    say(warn, head + ", and the fluid is " + std::to_string(layers) + " layers deep, more than the about " +
                  std::to_string(static_cast<int>(kLayersPerIteration * settings.iterations)) +
                  " they hold even with masses scaled by height: expect it to erupt" + instead);
  else
    say(note, head + ": the solve scales masses with height, stable but slower than water" + instead);
}

void note_substep_cap(const Scene& scene, const FrameStats& row, bool& noted, const Note& note) {
  if (noted || row.substeps_wanted <= row.substeps) return;
  noted = true;
  const SolverSettings& s = scene.solver;
  char what[320];
  std::snprintf(what, sizeof what,
                "frame %d: the CFL rule (solver.cfl %g) asks for %d substeps, more than the limit of %d%s: its steps run "
                "at a CFL number of %.2f, and particles may move past neighbors the lists do not hold; raise "
                "solver.max_substeps%s (this run's summary counts the capped frames)",
                row.frame, s.cfl, row.substeps_wanted, row.substeps,
                s.max_substeps > 0 ? " (solver.max_substeps)" : " (solver.max_substeps: auto)",
                s.cfl * row.substeps_wanted / row.substeps, s.max_substeps > 0 ? " or set it to auto" : "");
  say(note, what);
}

void note_neighbor_growth(const Solver& solver, int frame, std::uint32_t& noted, const Note& note) {
  if (solver.neighbor_capacity() <= noted) return;
  noted = solver.neighbor_capacity();
  say(note, "frame " + std::to_string(frame) + ": neighbor lists grew to " + std::to_string(noted) +
                " slots per particle (the frame was redone; nothing was truncated)");
}

// Across MPI ranks: the slabs at the start, and again each time the cuts move.
void note_partition(const Solver& solver, int frame, std::uint32_t& noted, const Note& note) {
  const PartitionStats p = solver.partition();
  if (p.ranks <= 1 || (frame >= 0 && p.rebalances == noted)) return;
  noted = p.rebalances;
  std::string slabs;
  for (std::size_t r = 0; r + 1 < p.first_layer.size(); ++r)
    slabs += (r ? " | " : "") + std::to_string(p.first_layer[r]) + "-" + std::to_string(p.first_layer[r + 1]);
  char balance[64];
  std::snprintf(balance, sizeof balance, "%.2f", p.imbalance);
  if (frame < 0)
    say(note, "running on " + std::to_string(p.ranks) + " MPI ranks, slabs of the grid's z layers " + slabs);
  else
    say(note, "frame " + std::to_string(frame) + ": the ranks' slabs moved to z layers " + slabs +
                  " (the busiest rank held " + balance + "x the mean)");
}

}  // namespace pbf::run_detail
