#pragma once
/// @file physics_cases.hpp
/// @brief The solver's physics at the resolutions users run: resting pools and dam breaks, with
/// the figures that say whether the flow is water (density error, speed, surface height, energy
/// budget, coincident particles, the Martin & Moyce 1952 surge front). Used by pbf-physics
/// (prints them, big cases) and by tests/physics/test_physics.cpp (asserts them, small cases).
#include <cstdint>
#include <utility>
#include <vector>

#include "pbf/scene.hpp"

namespace pbf::validation {

/// Overrides of the scene defaults; 0 / negative keeps the default.
struct SolverChoice {
  int substeps = 0, iterations = 0;
  double max_density_error = 0, cfl = 0, fps = 0;
  double chebyshev = -1;  ///< negative keeps the default; 0 turns the acceleration off
};

struct PoolCase {
  int layers = 20;
  double spacing = 0.015;
  double width = 8;  ///< in spacings, along x and z
  double seconds = 3;
  SolverChoice solver;
};

struct PoolResult {
  std::size_t particles = 0;
  double lower_density_error = 0;  ///< mean |rho / rho_0 - 1| in the lower 60% of the initial depth
  double max_speed = 0;            ///< m/s, at the end
  double surface_offset = 0;       ///< mean height of the top layer's particles against the start, in spacings
  double highest_offset = 0;       ///< the highest particle against the initial surface, in spacings
  double peak_kinetic_energy = 0;  ///< J
  double potential_energy = 0;     ///< J above the floor, initially
  std::uint64_t steps = 0;
  double iterations_per_step = 0;
  double wall_seconds = 0;
};

PoolResult run_pool(const PoolCase& c);

/// The pool's first step of 1 / 60 s, solved with a fixed 1, 2, ... `corrections` + 1 iterations:
/// the largest compression max(rho / rho_0 - 1) after 0, 1, ... `corrections` Jacobi corrections
/// (a fixed count's reported density is the last iteration's, before its correction).
std::vector<double> first_step_peak_compression(const PoolCase& c, int corrections);

/// A column `width` wide and 2 x `width` high (Martin & Moyce's n^2 = 2) at x = 0 of a long tank.
struct DamCase {
  double width = 0.1;   ///< a, m
  double spacing = 0.01;
  double depth = 0.05;  ///< along z, m
  double seconds = 0;   ///< 0: until T = t sqrt(2 g / a) = 3.4
  double front_quantile = 0.95;  ///< the front: this quantile of x over the water near the floor
  SolverChoice solver;
};

struct DamResult {
  std::size_t particles = 0;
  double worst_energy_gain = 0;  ///< max over frames of (E - E_0) / (potential energy released), E = KE + PE
  double peak_speed = 0;         ///< m/s
  double peak_compression = 0;   ///< max over frames of the mean compression
  std::size_t peak_coincident = 0;  ///< particles closer than 0.05 spacing to another, worst frame
  std::uint32_t lists_grown = 0;
  std::vector<std::pair<double, double>> front;  ///< (T, Z = x_front / a) per frame
  std::uint64_t steps = 0;
  double iterations_per_step = 0;
  double wall_seconds = 0;
};

DamResult run_dam(const DamCase& c);

/// Martin & Moyce (1952), n^2 = 2: measured (T, Z).
extern const double kMartinMoyce[14][2];

/// Largest |Z_sim / Z_measured - 1| over the measured points (front interpolated in T).
double worst_front_deviation(const std::vector<std::pair<double, double>>& front);
double front_at(const std::vector<std::pair<double, double>>& front, double T);

}  // namespace pbf::validation
