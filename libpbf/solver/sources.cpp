// Emitters and sinks: their device tables, the frame's injection bounds, and the batches injected each step.
#include <algorithm>
#include <string>

#include "solver_impl.hpp"

namespace pbf {

// Every emitter's batch (as float4, one buffer) and the sinks, uploaded once.
void Solver::Impl::upload_emitters_and_sinks() {
  std::vector<float> points;
  for (const EmitterPlan& plan : plans) {
    first_point.push_back(static_cast<std::uint32_t>(points.size() / 4));
    for (const Vec3& x : plan.points)
      points.insert(points.end(), {static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2]), 0.0f});
  }
  emitter_points = buffer(sizeof(float) * points.size());
  if (!points.empty()) cl.queue().enqueueWriteBuffer(emitter_points, CL_TRUE, 0, sizeof(float) * points.size(), points.data());
  std::vector<PbfSink> table;
  for (const Sink& k : scene.sinks) {
    PbfSink out{};
    if (k.shape == Sink::Shape::Sphere) {
      out.type = PBF_COLLIDER_SPHERE;
      for (int a = 0; a < 3; ++a) out.a[a] = static_cast<float>(k.sphere.center[a]);
      out.b[0] = static_cast<float>(k.sphere.radius);
    } else {
      out.type = PBF_COLLIDER_BOX;
      for (int a = 0; a < 3; ++a) {
        out.a[a] = static_cast<float>(k.box.min[a]);
        out.b[a] = static_cast<float>(k.box.max[a]);
      }
    }
    table.push_back(out);
  }
  num_sinks = static_cast<std::uint32_t>(table.size());
  sinks = buffer(sizeof(PbfSink) * table.size());
  if (!table.empty()) cl.queue().enqueueWriteBuffer(sinks, CL_TRUE, 0, sizeof(PbfSink) * table.size(), table.data());
}

// The next frame's injections are known before it runs; the count can only fall below this
// bound (sinks). Refuses a frame that would overfill the buffers or run out of particle ids.
std::uint64_t Solver::Impl::frame_injections() const {
  const double frame_end = (frame + 1) * frame_dt;
  std::uint64_t injected = 0;
  for (std::size_t e = 0; e < plans.size(); ++e)
    injected += (plans[e].batches_until(frame_end) - emitted[e]) * plans[e].points.size();
  return injected;
}

void Solver::Impl::check_frame_injections() const {
  const std::uint64_t injected = frame_injections();
  if (n_global + injected > max_particles)
    throw DivergenceError("frame " + std::to_string(frame + 1) + ": the emitters would bring the fluid to " +
                          std::to_string(n_global + injected) + " particles, more than solver.max_particles (" +
                          std::to_string(max_particles) + "): raise it, or leave it auto");
  if (next_id + injected > 0xffffffffull)
    throw DivergenceError("frame " + std::to_string(frame + 1) + ": the emitters have given out all 2^32 " +
                          "particle ids (ids are never reused); split the shot into shorter runs");
}

// Injects every batch born by simulated time t (the start of a step) into the slots after the
// live particles, each moved on from its emitter by velocity x its age, so that batches born
// within one step still lie a batch apart. The host knows the counts: no read back. Across
// ranks, rank 0 injects them (every rank counts the ids given out) and the grid's distribution
// sends them to their slabs.
void Solver::Impl::emit(double t) {
  const bool here = ranks.root();
  std::uint32_t added = 0;
  for (std::size_t e = 0; e < plans.size(); ++e) {
    const EmitterPlan& plan = plans[e];
    const std::uint64_t due = plan.batches_until(t);
    const auto count = static_cast<cl_uint>(plan.points.size());
    for (std::uint64_t j = emitted[e]; j < due; ++j) {
      const double age = t - plan.birth(j);
      const Vec3 shift{plan.velocity[0] * age, plan.velocity[1] * age, plan.velocity[2] * age};
      if (here)
        launch(count, kernels->emit_particles(params_buffer, emitter_points, static_cast<cl_uint>(first_point[e]),
                                              count, static_cast<cl_uint>(added), to_float4(shift),
                                              to_float4(plan.velocity), static_cast<cl_uint>(next_id), position,
                                              velocity, ids));
      next_id += count;
      added += count;
    }
    emitted[e] = std::max(emitted[e], due);
  }
  if (added == 0 || !here) return;
  launch(1, kernels->set_live_count(params_buffer, static_cast<cl_uint>(added), live_count));
  copy_count(live_count, 0);
  n_bound += added;
}

}  // namespace pbf
