// Surface tension against theory: an 11 x 8 x 8 mm block of water in zero gravity pulls round in a
// quarter of Rayleigh's n = 2 period, swings past round, and settles as a sphere that keeps its
// particles and little of the surface energy it released (validation/drop_cases.hpp; pbf-physics
// drop prints the figures), at two spacings. Without surface tension the block stays a block; with
// the cohesion or curvature force wrong it rounds at another pace or stops short of round; with too
// long a time step it jitters.
#include <algorithm>
#include <catch2/catch.hpp>

#include "drop_cases.hpp"

using namespace pbf::validation;

TEST_CASE("a block of water in zero gravity rounds into a drop in a quarter of Rayleigh's period",
          "[physics][surface_tension]") {
  DropCase c;  // scaled down from pbf-physics drop's 16 mm block: 5,632 particles at 0.5 mm, nearer round
  c.length = 0.011;
  c.seconds = 0.15;
  const DropResult r = run_drop(c);
  // Round at the end: the aspect over the run's last third (about half a period of what is left
  // of the swing, a few percent either way) averages to 1 and swings little.
  const std::size_t last_third = r.aspect.size() * 2 / 3;
  double mean = 0, least = 1e9, most = 0;
  for (std::size_t k = last_third; k < r.aspect.size(); ++k) {
    mean += r.aspect[k] / double(r.aspect.size() - last_third);
    least = std::min(least, r.aspect[k]);
    most = std::max(most, r.aspect[k]);
  }
  INFO("period " << r.measured_period << " s (Rayleigh " << r.rayleigh_period << " s); aspect " << r.aspect.front()
                 << " -> least " << r.min_aspect << " -> " << r.final_aspect << " (last third: mean " << mean
                 << ", " << least << " to " << most << "); kinetic energy: peak "
                 << r.peak_kinetic_energy << " J, last third " << r.settled_kinetic_energy << " J, of "
                 << r.released_surface_energy << " J released; detached " << r.detached << "; " << r.steps
                 << " steps");
  CHECK(r.measured_period == Approx(r.rayleigh_period).epsilon(0.12));
  CHECK(r.min_aspect < 0.98);                       // it overshoots: inertia, not creep
  CHECK(mean == Approx(1).margin(0.02));  // and ends round
  CHECK(most - least < 0.1);
  CHECK(r.peak_kinetic_energy < 1.5 * r.released_surface_energy);
  CHECK(r.settled_kinetic_energy < 0.15 * r.released_surface_energy);
  CHECK(r.final_particles == r.particles);
  CHECK(r.detached == 0);
}

TEST_CASE("the drop keeps its pace at a finer spacing", "[physics][surface_tension]") {
  // The same block at 0.35 mm (16,928 particles), to the swing's turn: the surface forces' strength
  // follows sigma at any spacing (a cohesion at sigma's full work of cohesion stiffened the fluid
  // here and the block crept to aspect 1.06 and stopped).
  DropCase c;
  c.length = 0.011;
  c.spacing = 0.00035;
  c.seconds = 0.07;
  const DropResult r = run_drop(c);
  INFO("period " << r.measured_period << " s (Rayleigh " << r.rayleigh_period << " s); aspect " << r.aspect.front()
                 << " -> least " << r.min_aspect << "; detached " << r.detached << "; " << r.steps << " steps");
  CHECK(r.measured_period == Approx(r.rayleigh_period).epsilon(0.15));
  CHECK(r.min_aspect < 0.95);
  CHECK(r.final_particles == r.particles);
  CHECK(r.detached == 0);
}

TEST_CASE("water on a wall: adhesion 1 spreads, 0.5 stands at 90 degrees, none beads up", "[physics][surface_tension]") {
  // A 4 x 2 x 4 mm block settling on a floor at 0.3 mm (1,183 particles): the contact angle of its
  // cap against Young-Dupre's cos theta = 2 adhesion - 1 (with none, PBF's walls hold a cap of
  // about 130 degrees rather than a ball).
  WettingCase c;
  c.adhesion = 1.0;
  const WettingResult full = run_wetting(c);
  c.adhesion = 0.5;
  const WettingResult half = run_wetting(c);
  c.adhesion = 0.0;
  const WettingResult none = run_wetting(c);
  INFO("contact angles " << full.contact_angle << ", " << half.contact_angle << ", " << none.contact_angle
                         << " degrees; contact radii " << full.contact_radius << ", " << half.contact_radius << ", "
                         << none.contact_radius << " m");
  CHECK(full.contact_angle < 40);
  CHECK(half.contact_angle == Approx(90).margin(10));
  CHECK(none.contact_angle > 115);
  CHECK(full.particles == half.particles);
}
