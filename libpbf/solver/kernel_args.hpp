#pragma once
/// @file kernel_args.hpp
/// @brief The solver's kernels and their argument lists, bound in one place for the solver and
/// the unit tests.
///
/// Each member function is named after a kernel in kernels/*.cl, takes that kernel's arguments
/// by name in the kernel's order, sets them and returns the kernel ready to enqueue. The solver
/// and tests/unit/test_kernels.cpp both launch through these functions, so an argument order
/// typed once cannot differ between what is tested and what runs.
#include <vector>

#include "pbf/cl.hpp"

namespace pbf {

/// What particles collide with, as the collision kernels take it (kernels/solver.cl's Solids):
/// the domain's walls, the colliders' poses (PbfPose[]) and the SDF colliders' distance grids.
struct Solids {
  cl_float4 box_min, box_max;
  cl::Buffer poses, distance_grids;
};

/// The solver's kernels, made once from the program; the functions bind arguments and return the kernel.
class SolverKernels {
 public:
  explicit SolverKernels(const cl::Program& program);

  /// The kernels whose own work-group limits bound the solver's work-group size.
  std::vector<cl::Kernel> sizing_work_group() const;

  // kernels/solver.cl: the step of Algorithm 1.
  cl::Kernel& predict_positions(const cl::Buffer& params, const cl::Buffer& position, const cl::Buffer& velocity,
                                const cl::Buffer& predicted, const Solids& solids);
  cl::Kernel& compute_lambda(const cl::Buffer& params, const cl::Buffer& predicted, const cl::Buffer& neighbor_header,
                             const cl::Buffer& neighbors, const cl::Buffer& ids, const cl::Buffer& density,
                             const cl::Buffer& lambda, const cl::Buffer& boundary_gradient, const Solids& solids);
  cl::Kernel& compute_delta_p(const cl::Buffer& params, const cl::Buffer& predicted, const cl::Buffer& neighbor_header,
                              const cl::Buffer& neighbors, const cl::Buffer& ids,
                              const cl::Buffer& boundary_gradient, const cl::Buffer& lambda, const cl::Buffer& delta);
  cl::Kernel& apply_delta_p(const cl::Buffer& params, const cl::Buffer& predicted, const cl::Buffer& delta,
                            const Solids& solids);
  cl::Kernel& apply_delta_p_accelerated(const cl::Buffer& params, const cl::Buffer& predicted, const cl::Buffer& delta,
                                        const cl::Buffer& previous, float omega, const Solids& solids);
  cl::Kernel& update_velocity(const cl::Buffer& params, const cl::Buffer& position, const cl::Buffer& predicted,
                              const cl::Buffer& velocity);
  cl::Kernel& compute_vorticity(const cl::Buffer& params, const cl::Buffer& position, const cl::Buffer& velocity,
                                const cl::Buffer& neighbor_header, const cl::Buffer& neighbors,
                                const cl::Buffer& density, const cl::Buffer& vorticity);
  cl::Kernel& apply_vorticity_and_viscosity(const cl::Buffer& params, const cl::Buffer& position,
                                            const cl::Buffer& velocity, const cl::Buffer& vorticity,
                                            const cl::Buffer& neighbor_header, const cl::Buffer& neighbors,
                                            const cl::Buffer& density, const cl::Buffer& velocity_out,
                                            const Solids& solids);
  // kernels/surface_tension.cl: surface tension and adhesion.
  cl::Kernel& compute_surface_normals(const cl::Buffer& params, const cl::Buffer& predicted,
                                      const cl::Buffer& neighbor_header, const cl::Buffer& neighbors,
                                      const cl::Buffer& normal, const Solids& solids);
  cl::Kernel& apply_surface_tension(const cl::Buffer& params, const cl::Buffer& predicted,
                                    const cl::Buffer& neighbor_header, const cl::Buffer& neighbors,
                                    const cl::Buffer& normal, const cl::Buffer& velocity,
                                    const cl::Buffer& predicted_out, const Solids& solids);
  /// `work_group` sizes the local scratch: a uint and a float2 per work-item (at most 256).
  cl::Kernel& reduce_solver_error(const cl::Buffer& params, const cl::Buffer& density, const cl::Buffer& velocity,
                                  const cl::Buffer& partial, std::size_t work_group);

  // kernels/grid.cl: the neighbor grid.
  cl::Kernel& count_particles_per_cell(const cl::Buffer& params, const cl::Buffer& predicted, const cl::Buffer& sinks,
                                       cl_uint num_sinks, const cl::Buffer& particle_cell,
                                       const cl::Buffer& cell_start);
  /// Runs across ranks: each particle's z layer (or the sinks' bucket) and the count per layer.
  cl::Kernel& count_particles_per_layer(const cl::Buffer& params, const cl::Buffer& predicted, const cl::Buffer& sinks,
                                        cl_uint num_sinks, const cl::Buffer& bucket, const cl::Buffer& layer_count);
  cl::Kernel& scatter_particles_to_cells(const cl::Buffer& params, const cl::Buffer& particle_cell,
                                         const cl::Buffer& cell_start, const cl::Buffer& cell_fill,
                                         const cl::Buffer& sorted_index);
  cl::Kernel& sort_cells_by_id(const cl::Buffer& params, const cl::Buffer& cell_start, const cl::Buffer& ids,
                               const cl::Buffer& sorted_index);
  cl::Kernel& reorder_particles(const cl::Buffer& params, const cl::Buffer& sorted_index, const cl::Buffer& position,
                                const cl::Buffer& velocity, const cl::Buffer& predicted, const cl::Buffer& ids,
                                const cl::Buffer& position_out, const cl::Buffer& velocity_out,
                                const cl::Buffer& predicted_out, const cl::Buffer& ids_out);
  cl::Kernel& find_neighbors(const cl::Buffer& params, const cl::Buffer& cell_start, const cl::Buffer& predicted,
                             const cl::Buffer& neighbor_header, const cl::Buffer& neighbors,
                             const cl::Buffer& counters);

  // kernels/emit.cl: emitters.
  cl::Kernel& emit_particles(const cl::Buffer& params, const cl::Buffer& points, cl_uint first_point, cl_uint count,
                             cl_uint offset, cl_float4 shift, cl_float4 velocity, cl_uint first_id,
                             const cl::Buffer& position, const cl::Buffer& velocities, const cl::Buffer& ids);
  cl::Kernel& set_live_count(const cl::Buffer& params, cl_uint added, const cl::Buffer& live);

 private:
  cl::Kernel predict_positions_, compute_lambda_, compute_delta_p_, apply_delta_p_, apply_delta_p_accelerated_,
      update_velocity_, compute_vorticity_, apply_vorticity_and_viscosity_, compute_surface_normals_,
      apply_surface_tension_, reduce_solver_error_,
      count_particles_per_cell_, count_particles_per_layer_, scatter_particles_to_cells_, sort_cells_by_id_,
      reorder_particles_, find_neighbors_,
      emit_particles_, set_live_count_;
};

/// The whitewater kernels (kernels/whitewater.cl), bound as SolverKernels binds its own.
class WhitewaterKernels {
 public:
  explicit WhitewaterKernels(const cl::Program& program);

  cl::Kernel& whitewater_emission_counts(const cl::Buffer& params, const cl::Buffer& whitewater,
                                         const cl::Buffer& position, const cl::Buffer& velocity, const cl::Buffer& ids,
                                         const cl::Buffer& neighbor_header, const cl::Buffer& neighbors,
                                         const cl::Buffer& normal, cl_uint step, cl_uint length,
                                         const cl::Buffer& counts);
  cl::Kernel& emit_whitewater(const cl::Buffer& params, const cl::Buffer& whitewater, const cl::Buffer& position,
                              const cl::Buffer& velocity, const cl::Buffer& ids, const cl::Buffer& neighbor_header,
                              const cl::Buffer& offsets, cl_uint step, const cl::Buffer& state,
                              const cl::Buffer& white_position, const cl::Buffer& white_velocity,
                              const cl::Buffer& white_ids);
  cl::Kernel& finish_whitewater_emission(const cl::Buffer& whitewater, const cl::Buffer& offsets, cl_uint length,
                                         const cl::Buffer& state);
  cl::Kernel& advect_whitewater(const cl::Buffer& params, const cl::Buffer& whitewater, const cl::Buffer& cell_start,
                                const cl::Buffer& position, const cl::Buffer& velocity, const cl::Buffer& state,
                                const cl::Buffer& white_position, const cl::Buffer& white_velocity,
                                const cl::Buffer& white_ids, cl_uint length, const cl::Buffer& alive,
                                const Solids& solids);
  cl::Kernel& compact_whitewater(const cl::Buffer& state, const cl::Buffer& offsets, const cl::Buffer& white_position,
                                 const cl::Buffer& white_velocity, const cl::Buffer& white_ids,
                                 const cl::Buffer& position_out, const cl::Buffer& velocity_out,
                                 const cl::Buffer& ids_out);
  cl::Kernel& set_whitewater_count(const cl::Buffer& offsets, cl_uint length, const cl::Buffer& state);

 private:
  cl::Kernel whitewater_emission_counts_, emit_whitewater_, finish_whitewater_emission_, advect_whitewater_,
      compact_whitewater_, set_whitewater_count_;
};

}  // namespace pbf
