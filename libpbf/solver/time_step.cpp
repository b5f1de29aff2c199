// Time stepping: the frame's substeps (CFL or fixed), each step's dt, and the solids where a step ends.
#include <algorithm>
#include <cmath>

#include "solver_impl.hpp"

namespace pbf {

namespace {

double length(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// The CFL rule: the steps of a frame in which a particle at `speed`, plus what gravity adds over
// the frame, crosses at most `cfl` particle spacings per step.
double cfl_substeps(const SolverSettings& s, double frame_dt, double speed) {
  return std::ceil(frame_dt * (speed + length(s.gravity) * frame_dt) / (s.cfl * s.particle_spacing) - 1e-9);
}

// The steps of a frame that keep each below a quarter of the capillary limit (0 without surface
// tension). At the limit itself the 16 x 8 x 8 mm block of validation/drop_cases throws particles
// off within 10 ms; at half it keeps them but jitters with twice the kinetic energy the rounding
// releases, which hurries the rounding; a quarter and an eighth agree (its first quarter period
// within 2%) and the settled drop keeps under 5% of that energy.
double capillary_substeps(const Scene& scene, double frame_dt) {
  const double limit = capillary_time_step(scene);
  return std::isfinite(limit) ? std::ceil(frame_dt / (0.25 * limit) - 1e-9) : 0;
}

constexpr int kAutoLimitMin = 32, kAutoLimitMax = 1000;

}  // namespace

int substep_limit(const Scene& scene) {
  const SolverSettings& s = scene.solver;
  if (s.max_substeps > 0) return s.max_substeps;
  double launched = 0;
  for (const FluidVolume& v : scene.fluid) launched = std::max(launched, length(v.velocity));
  for (const Emitter& e : scene.emitters) launched = std::max(launched, length(e.velocity));
  // The domain's extent along gravity: the farthest any particle can fall.
  const double g = length(s.gravity);
  double fall = 0;
  for (int a = 0; a < 3; ++a)
    if (g > 0) fall += std::abs(s.gravity[a]) / g * (scene.domain.box.max[a] - scene.domain.box.min[a]);
  // sqrt(v0^2 + 2 g L) <= v0 + sqrt(2 g L): no fluid of the scene gets faster by falling.
  const double fastest = launched + std::sqrt(2 * g * fall);
  const double wanted = std::max(2 * cfl_substeps(s, 1 / scene.output.fps, fastest),
                                 capillary_substeps(scene, 1 / scene.output.fps));
  return static_cast<int>(std::clamp(wanted, double(kAutoLimitMin), double(kAutoLimitMax)));
}

// Substeps of the next frame, from the state at its start: the fastest particle (or emitter on
// during the frame) by the CFL rule, at most substep_limit. Emitters' speeds depend on time alone:
// runs stay reproducible. Records what the rule asked for, so a capped frame can be reported.
int Solver::Impl::choose_substeps() {
  const SolverSettings& s = scene.solver;
  if (s.substeps > 0) return substeps_wanted = s.substeps;
  // Emitters on during the frame inject at their own speed, whatever the flow does yet.
  double speed = reduce().max_speed;
  const double frame_start = frame * frame_dt, frame_end = frame_start + frame_dt;
  for (const EmitterPlan& plan : plans)
    if (!plan.points.empty() && plan.start < frame_end && plan.end > frame_start)
      speed = std::max(speed, length(plan.velocity));
  const double wanted = std::max({1.0, cfl_substeps(s, frame_dt, speed), capillary_substeps(scene, frame_dt)});
  substeps_wanted = static_cast<int>(std::min(wanted, 1e9));  // a diverged speed stays an int
  return std::min(substeps_wanted, max_substeps);
}

void Solver::Impl::set_dt(double step_dt) {
  const float dt = static_cast<float>(step_dt);
  if (dt == params.dt) return;
  params.dt = dt;
  params.inv_dt = static_cast<float>(1.0 / step_dt);
  params.mass_scaling_rate = static_cast<float>(mass_scaling_rate(scene, step_dt));
  // dt, inv_dt and mass_scaling_rate only: the device's live count must not be overwritten mid-frame.
  static_assert(offsetof(PbfParams, inv_dt) == offsetof(PbfParams, dt) + sizeof(float) &&
                    offsetof(PbfParams, mass_scaling_rate) == offsetof(PbfParams, inv_dt) + sizeof(float),
                "dt, inv_dt, mass_scaling_rate adjacent");
  cl.queue().enqueueWriteBuffer(params_buffer, CL_TRUE, offsetof(PbfParams, dt), 3 * sizeof(float), &params.dt);
}

// The frame's substeps, enqueued back to back; moving colliders' poses for every step are
// computed first, so each step's non-blocking write reads host memory that outlives it.
void Solver::Impl::run_frame(int substeps) {
  frame_stats = FrameSolveStats{};
  frame_stats.substeps = substeps;
  frame_stats.substeps_wanted = substeps_wanted;
  const double frame_start = frame * frame_dt, step_dt = frame_dt / substeps;
  // The previous frame ended on a blocking read, so no write still reads these.
  if (colliders_move) {
    step_poses.resize(static_cast<std::size_t>(substeps));
    for (int k = 1; k <= substeps; ++k) step_poses[k - 1] = collider_poses(scene, frame_start + k * step_dt);
  }
  for (int k = 1; k <= substeps; ++k) step(step_dt, frame_start + (k - 1) * step_dt, frame_start + k * step_dt, k - 1);
}

// The domain's walls and the colliders where they are at t_end, the end of the frame's step
// `step_in_frame`: the collision kernels place particles against the solids of the step's end.
Solids Solver::Impl::place_solids(double t_end, int step_in_frame) {
  const Box walls = domain_box_at(scene, t_end);
  if (colliders_move) {
    const std::vector<PbfPose>& at_end = step_poses[static_cast<std::size_t>(step_in_frame)];
    cl.queue().enqueueWriteBuffer(poses, CL_FALSE, 0, sizeof(PbfPose) * at_end.size(), at_end.data());
  }
  return Solids{to_float4(walls.min), to_float4(walls.max), poses, distance_grids};
}

}  // namespace pbf
