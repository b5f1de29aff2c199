#pragma once
/// @file drop_cases.hpp
/// @brief Surface tension against theory: a block of water in zero gravity pulls into a drop
/// that swings past round at Rayleigh's n = 2 frequency, omega^2 = 8 sigma / (rho R^3), and settles
/// as a sphere with its kinetic energy a small part of the surface energy the rounding released.
/// Used by pbf-physics (prints the figures) and tests/physics/test_surface_tension.cpp (asserts them).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pbf::validation {

struct DropCase {
  double length = 0.016, width = 0.008;  ///< the block: length along x, width along y and z, m
  double spacing = 0.0005;
  double sigma = 0.0728;  ///< N/m
  double seconds = 0.3;
  double fps = 500;
  double max_density_error = 0;  ///< 0: the default
  double viscosity = -1;         ///< negative: the default
};

struct DropResult {
  std::size_t particles = 0;
  double radius = 0;            ///< of the sphere of the block's volume, m
  double rayleigh_period = 0;   ///< 2 pi / omega, s
  /// 4 x the time the aspect ratio first crosses 1 (a quarter period from rest at full stretch), s;
  /// 0 where it never crosses. PBF's position projection damps the oscillation within about one
  /// period, so the later crossings do not measure it.
  double measured_period = 0;
  double min_aspect = 0;  ///< the overshoot past round (< 1: it oscillates, not creeps)
  std::vector<double> times, aspect;  ///< per frame: time, and the x extent over the y, z extents (RMS)
  std::vector<double> kinetic;        ///< per frame, J
  std::vector<double> released;       ///< per frame: the cohesion's pair potential energy released since frame 0, J
  double worst_energy_gain = 0;       ///< max over frames of kinetic energy - released, J (> 0: energy from nowhere)
  double final_aspect = 0;
  double peak_kinetic_energy = 0;  ///< J
  double settled_kinetic_energy = 0;  ///< the most over the last third of the run, J
  double released_surface_energy = 0;  ///< sigma (block area - sphere area), J
  std::size_t final_particles = 0;
  std::size_t detached = 0;  ///< particles farther than 1.5 R from the centre at the end
  std::uint64_t steps = 0;
  double wall_seconds = 0;
};

DropResult run_drop(const DropCase& c);

/// Wetting: a 4 x 2 x 4 mm block of water settles on the floor of a box whose walls have
/// `adhesion`, under gravity, into a cap whose contact angle follows from its height H and contact
/// radius a, tan(theta / 2) = H / a. Young-Dupre: cos theta = 2 adhesion - 1.
struct WettingCase {
  double adhesion = 0.5;
  double spacing = 0.0003;
  double sigma = 0.0728;
  double seconds = 0.1;
};

struct WettingResult {
  std::size_t particles = 0;
  double contact_radius = 0, height = 0;  ///< m
  double contact_angle = 0;               ///< degrees
};

WettingResult run_wetting(const WettingCase& c);

}  // namespace pbf::validation
