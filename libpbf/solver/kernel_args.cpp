// The solver's kernels with their arguments set in the order kernels/*.cl declares them.
#include "kernel_args.hpp"

namespace pbf {

namespace {

// Sets `args` as the kernel's arguments 0, 1, 2, ... and returns the kernel.
template <class... Args>
cl::Kernel& bind(cl::Kernel& k, const Args&... args) {
  cl_uint index = 0;
  (k.setArg(index++, args), ...);
  return k;
}

}  // namespace

SolverKernels::SolverKernels(const cl::Program& program)
    : predict_positions_(program, "predict_positions"),
      compute_lambda_(program, "compute_lambda"),
      compute_delta_p_(program, "compute_delta_p"),
      apply_delta_p_(program, "apply_delta_p"),
      apply_delta_p_accelerated_(program, "apply_delta_p_accelerated"),
      update_velocity_(program, "update_velocity"),
      compute_vorticity_(program, "compute_vorticity"),
      apply_vorticity_and_viscosity_(program, "apply_vorticity_and_viscosity"),
      compute_surface_normals_(program, "compute_surface_normals"),
      apply_surface_tension_(program, "apply_surface_tension"),
      reduce_solver_error_(program, "reduce_solver_error"),
      count_particles_per_cell_(program, "count_particles_per_cell"),
      count_particles_per_layer_(program, "count_particles_per_layer"),
      scatter_particles_to_cells_(program, "scatter_particles_to_cells"),
      sort_cells_by_id_(program, "sort_cells_by_id"),
      reorder_particles_(program, "reorder_particles"),
      find_neighbors_(program, "find_neighbors"),
      emit_particles_(program, "emit_particles"),
      set_live_count_(program, "set_live_count") {}

std::vector<cl::Kernel> SolverKernels::sizing_work_group() const {
  return {predict_positions_, count_particles_per_cell_, scatter_particles_to_cells_, sort_cells_by_id_,
          reorder_particles_, find_neighbors_, compute_lambda_, compute_delta_p_, apply_delta_p_, update_velocity_,
          compute_vorticity_, apply_vorticity_and_viscosity_, compute_surface_normals_, apply_surface_tension_};
}

cl::Kernel& SolverKernels::predict_positions(const cl::Buffer& params, const cl::Buffer& position,
                                             const cl::Buffer& velocity, const cl::Buffer& predicted,
                                             const Solids& solids) {
  return bind(predict_positions_, params, position, velocity, predicted, solids.box_min, solids.box_max, solids.poses,
              solids.distance_grids);
}

cl::Kernel& SolverKernels::compute_lambda(const cl::Buffer& params, const cl::Buffer& predicted,
                                          const cl::Buffer& neighbor_header, const cl::Buffer& neighbors,
                                          const cl::Buffer& ids, const cl::Buffer& density, const cl::Buffer& lambda,
                                          const cl::Buffer& boundary_gradient, const Solids& solids) {
  return bind(compute_lambda_, params, predicted, neighbor_header, neighbors, ids, density, lambda, boundary_gradient,
              solids.box_min, solids.box_max, solids.poses, solids.distance_grids);
}

cl::Kernel& SolverKernels::compute_delta_p(const cl::Buffer& params, const cl::Buffer& predicted,
                                           const cl::Buffer& neighbor_header, const cl::Buffer& neighbors,
                                           const cl::Buffer& ids, const cl::Buffer& boundary_gradient,
                                           const cl::Buffer& lambda, const cl::Buffer& delta) {
  return bind(compute_delta_p_, params, predicted, neighbor_header, neighbors, ids, boundary_gradient, lambda, delta);
}

cl::Kernel& SolverKernels::apply_delta_p(const cl::Buffer& params, const cl::Buffer& predicted,
                                         const cl::Buffer& delta, const Solids& solids) {
  return bind(apply_delta_p_, params, predicted, delta, solids.box_min, solids.box_max, solids.poses,
              solids.distance_grids);
}

cl::Kernel& SolverKernels::apply_delta_p_accelerated(const cl::Buffer& params, const cl::Buffer& predicted,
                                                     const cl::Buffer& delta, const cl::Buffer& previous, float omega,
                                                     const Solids& solids) {
  return bind(apply_delta_p_accelerated_, params, predicted, delta, previous, omega, solids.box_min, solids.box_max,
              solids.poses, solids.distance_grids);
}

cl::Kernel& SolverKernels::update_velocity(const cl::Buffer& params, const cl::Buffer& position,
                                           const cl::Buffer& predicted, const cl::Buffer& velocity) {
  return bind(update_velocity_, params, position, predicted, velocity);
}

cl::Kernel& SolverKernels::compute_vorticity(const cl::Buffer& params, const cl::Buffer& position,
                                             const cl::Buffer& velocity, const cl::Buffer& neighbor_header,
                                             const cl::Buffer& neighbors, const cl::Buffer& density,
                                             const cl::Buffer& vorticity) {
  return bind(compute_vorticity_, params, position, velocity, neighbor_header, neighbors, density, vorticity);
}

cl::Kernel& SolverKernels::apply_vorticity_and_viscosity(const cl::Buffer& params, const cl::Buffer& position,
                                                         const cl::Buffer& velocity, const cl::Buffer& vorticity,
                                                         const cl::Buffer& neighbor_header, const cl::Buffer& neighbors,
                                                         const cl::Buffer& density, const cl::Buffer& velocity_out,
                                                         const Solids& solids) {
  return bind(apply_vorticity_and_viscosity_, params, position, velocity, vorticity, neighbor_header, neighbors, density,
              velocity_out, solids.box_min, solids.box_max, solids.poses, solids.distance_grids);
}

cl::Kernel& SolverKernels::compute_surface_normals(const cl::Buffer& params, const cl::Buffer& predicted,
                                                   const cl::Buffer& neighbor_header, const cl::Buffer& neighbors,
                                                   const cl::Buffer& normal, const Solids& solids) {
  return bind(compute_surface_normals_, params, predicted, neighbor_header, neighbors, normal, solids.box_min,
              solids.box_max, solids.poses, solids.distance_grids);
}

cl::Kernel& SolverKernels::apply_surface_tension(const cl::Buffer& params, const cl::Buffer& predicted,
                                                 const cl::Buffer& neighbor_header, const cl::Buffer& neighbors,
                                                 const cl::Buffer& normal, const cl::Buffer& velocity,
                                                 const cl::Buffer& predicted_out, const Solids& solids) {
  return bind(apply_surface_tension_, params, predicted, neighbor_header, neighbors, normal, velocity, predicted_out,
              solids.box_min, solids.box_max, solids.poses, solids.distance_grids);
}

cl::Kernel& SolverKernels::reduce_solver_error(const cl::Buffer& params, const cl::Buffer& density,
                                               const cl::Buffer& velocity, const cl::Buffer& partial,
                                               std::size_t work_group) {
  return bind(reduce_solver_error_, params, density, velocity, partial, cl::Local(sizeof(cl_uint) * work_group),
              cl::Local(sizeof(cl_float2) * work_group));
}

cl::Kernel& SolverKernels::count_particles_per_layer(const cl::Buffer& params, const cl::Buffer& predicted,
                                                     const cl::Buffer& sinks, cl_uint num_sinks,
                                                     const cl::Buffer& bucket, const cl::Buffer& layer_count) {
  return bind(count_particles_per_layer_, params, predicted, sinks, num_sinks, bucket, layer_count);
}

cl::Kernel& SolverKernels::count_particles_per_cell(const cl::Buffer& params, const cl::Buffer& predicted,
                                                    const cl::Buffer& sinks, cl_uint num_sinks,
                                                    const cl::Buffer& particle_cell, const cl::Buffer& cell_start) {
  return bind(count_particles_per_cell_, params, predicted, sinks, num_sinks, particle_cell, cell_start);
}

cl::Kernel& SolverKernels::scatter_particles_to_cells(const cl::Buffer& params, const cl::Buffer& particle_cell,
                                                      const cl::Buffer& cell_start, const cl::Buffer& cell_fill,
                                                      const cl::Buffer& sorted_index) {
  return bind(scatter_particles_to_cells_, params, particle_cell, cell_start, cell_fill, sorted_index);
}

cl::Kernel& SolverKernels::sort_cells_by_id(const cl::Buffer& params, const cl::Buffer& cell_start,
                                            const cl::Buffer& ids, const cl::Buffer& sorted_index) {
  return bind(sort_cells_by_id_, params, cell_start, ids, sorted_index);
}

cl::Kernel& SolverKernels::reorder_particles(const cl::Buffer& params, const cl::Buffer& sorted_index,
                                             const cl::Buffer& position, const cl::Buffer& velocity,
                                             const cl::Buffer& predicted, const cl::Buffer& ids,
                                             const cl::Buffer& position_out, const cl::Buffer& velocity_out,
                                             const cl::Buffer& predicted_out, const cl::Buffer& ids_out) {
  return bind(reorder_particles_, params, sorted_index, position, velocity, predicted, ids, position_out, velocity_out,
              predicted_out, ids_out);
}

cl::Kernel& SolverKernels::find_neighbors(const cl::Buffer& params, const cl::Buffer& cell_start,
                                          const cl::Buffer& predicted, const cl::Buffer& neighbor_header,
                                          const cl::Buffer& neighbors, const cl::Buffer& counters) {
  return bind(find_neighbors_, params, cell_start, predicted, neighbor_header, neighbors, counters);
}

cl::Kernel& SolverKernels::emit_particles(const cl::Buffer& params, const cl::Buffer& points, cl_uint first_point,
                                          cl_uint count, cl_uint offset, cl_float4 shift, cl_float4 velocity,
                                          cl_uint first_id, const cl::Buffer& position, const cl::Buffer& velocities,
                                          const cl::Buffer& ids) {
  return bind(emit_particles_, params, points, first_point, count, offset, shift, velocity, first_id, position,
              velocities, ids);
}

cl::Kernel& SolverKernels::set_live_count(const cl::Buffer& params, cl_uint added, const cl::Buffer& live) {
  return bind(set_live_count_, params, added, live);
}

WhitewaterKernels::WhitewaterKernels(const cl::Program& program)
    : whitewater_emission_counts_(program, "whitewater_emission_counts"),
      emit_whitewater_(program, "emit_whitewater"),
      finish_whitewater_emission_(program, "finish_whitewater_emission"),
      advect_whitewater_(program, "advect_whitewater"),
      compact_whitewater_(program, "compact_whitewater"),
      set_whitewater_count_(program, "set_whitewater_count") {}

cl::Kernel& WhitewaterKernels::whitewater_emission_counts(const cl::Buffer& params, const cl::Buffer& whitewater,
                                                          const cl::Buffer& position, const cl::Buffer& velocity,
                                                          const cl::Buffer& ids, const cl::Buffer& neighbor_header,
                                                          const cl::Buffer& neighbors, const cl::Buffer& normal,
                                                          cl_uint step, cl_uint length, const cl::Buffer& counts) {
  return bind(whitewater_emission_counts_, params, whitewater, position, velocity, ids, neighbor_header, neighbors,
              normal, step, length, counts);
}

cl::Kernel& WhitewaterKernels::emit_whitewater(const cl::Buffer& params, const cl::Buffer& whitewater,
                                               const cl::Buffer& position, const cl::Buffer& velocity,
                                               const cl::Buffer& ids, const cl::Buffer& neighbor_header,
                                               const cl::Buffer& offsets, cl_uint step, const cl::Buffer& state,
                                               const cl::Buffer& white_position, const cl::Buffer& white_velocity,
                                               const cl::Buffer& white_ids) {
  return bind(emit_whitewater_, params, whitewater, position, velocity, ids, neighbor_header, offsets, step, state,
              white_position, white_velocity, white_ids);
}

cl::Kernel& WhitewaterKernels::finish_whitewater_emission(const cl::Buffer& whitewater, const cl::Buffer& offsets,
                                                          cl_uint length, const cl::Buffer& state) {
  return bind(finish_whitewater_emission_, whitewater, offsets, length, state);
}

cl::Kernel& WhitewaterKernels::advect_whitewater(const cl::Buffer& params, const cl::Buffer& whitewater,
                                                 const cl::Buffer& cell_start, const cl::Buffer& position,
                                                 const cl::Buffer& velocity, const cl::Buffer& state,
                                                 const cl::Buffer& white_position, const cl::Buffer& white_velocity,
                                                 const cl::Buffer& white_ids, cl_uint length, const cl::Buffer& alive,
                                                 const Solids& solids) {
  return bind(advect_whitewater_, params, whitewater, cell_start, position, velocity, state, white_position,
              white_velocity, white_ids, length, alive, solids.box_min, solids.box_max, solids.poses,
              solids.distance_grids);
}

cl::Kernel& WhitewaterKernels::compact_whitewater(const cl::Buffer& state, const cl::Buffer& offsets,
                                                  const cl::Buffer& white_position, const cl::Buffer& white_velocity,
                                                  const cl::Buffer& white_ids, const cl::Buffer& position_out,
                                                  const cl::Buffer& velocity_out, const cl::Buffer& ids_out) {
  return bind(compact_whitewater_, state, offsets, white_position, white_velocity, white_ids, position_out,
              velocity_out, ids_out);
}

cl::Kernel& WhitewaterKernels::set_whitewater_count(const cl::Buffer& offsets, cl_uint length,
                                                    const cl::Buffer& state) {
  return bind(set_whitewater_count_, offsets, length, state);
}

}  // namespace pbf
