#pragma once
/// @file poly6.hpp
/// @brief (internal) The rest-lattice normalisation shared by the density splat and the
/// per-particle kernels.

namespace pbf {

/// Sum of (1 - r^2/h^2)^3 over the rest lattice of `spacing` around one of its points: the
/// poly6 kernel up to its constant factor, which cancels in every normalised field.
double lattice_kernel_sum(double spacing, double kernel_radius);

}  // namespace pbf
