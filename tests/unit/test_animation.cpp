/// @file test_animation.cpp
/// @brief The animated wall: domain_box_at against the README's travel formulas, for every type
/// and wall name as a scene file spells them. Expected travels are worked out by hand at chosen
/// times (not by the same formula), so a wrong phase, a ramp that stops early or a swapped wall fails.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "pbf/scene.hpp"

namespace {

const pbf::Box kDomain{{0, 0, 0}, {1.0, 0.5, 0.8}};

pbf::Scene animated(const std::string& type, const std::string& wall) {
  return pbf::load_scene_from_string("domain:\n"
                                     "  min: [0, 0, 0]\n"
                                     "  max: [1.0, 0.5, 0.8]\n"
                                     "  animation: { type: " + type + ", wall: " + wall +
                                         ", amplitude: 0.2, period: 2.0 }\n"
                                         "fluid:\n"
                                         "  - box: { min: [0.4, 0, 0.3], max: [0.6, 0.2, 0.5] }\n",
                                     "animated.yaml");
}

struct Sample {
  double t;
  double travel;
};

// README: sine A (1 - cos(2 pi t / T)) / 2; ramp A min(t / T, 1); compress a triangle wave, in
// over half a period and out over the other. A = 0.2 m, T = 2 s.
const std::vector<Sample> kSine = {{0, 0},     {0.5, 0.1}, {1.0, 0.2}, {1.5, 0.1}, {2.0, 0},
                                   {2.5, 0.1}, {3.0, 0.2}, {4.0, 0},   {1.0 / 3, 0.05}};  // cos(pi/3) = 1/2
const std::vector<Sample> kRamp = {{0, 0},      {0.5, 0.05}, {1.0, 0.1}, {1.5, 0.15},
                                   {2.0, 0.2},  {3.0, 0.2},  {7.5, 0.2}, {1.9, 0.19}};
const std::vector<Sample> kCompress = {{0, 0},      {0.5, 0.1}, {1.0, 0.2},   {1.5, 0.1},  {2.0, 0},
                                       {2.25, 0.05}, {3.0, 0.2}, {3.5, 0.1}, {0.2, 0.04}, {1.8, 0.04}};

/// The domain with `wall` moved inward by d, as the README's wall names mean it.
pbf::Box moved(const std::string& wall, double d) {
  pbf::Box b = kDomain;
  if (wall == "min_x" || wall == "both_x") b.min[0] += d;
  if (wall == "max_x" || wall == "both_x") b.max[0] -= d;
  if (wall == "min_z" || wall == "both_z") b.min[2] += d;
  if (wall == "max_z" || wall == "both_z") b.max[2] -= d;
  return b;
}

}  // namespace

TEST_CASE("domain_box_at moves the animated wall inward by the README's travel at every time", "[scene][animation]") {
  const std::pair<const char*, const std::vector<Sample>*> types[] = {
      {"sine", &kSine}, {"ramp", &kRamp}, {"compress", &kCompress}};
  for (const auto& [type, samples] : types) {
    for (const char* wall : {"min_x", "max_x", "min_z", "max_z", "both_x", "both_z"}) {
      const pbf::Scene scene = animated(type, wall);
      for (const Sample& s : *samples) {
        INFO(type << " " << wall << " at t = " << s.t << " s: travel " << s.travel << " m");
        const pbf::Box want = moved(wall, s.travel);
        const pbf::Box got = pbf::domain_box_at(scene, s.t);
        for (int a = 0; a < 3; ++a) {
          CHECK(got.min[a] == Approx(want.min[a]).margin(1e-12));
          CHECK(got.max[a] == Approx(want.max[a]).margin(1e-12));
        }
      }
    }
  }
}

TEST_CASE("domain_box_at of a scene without animation is the domain at any time", "[scene][animation]") {
  const pbf::Scene scene = pbf::load_scene_from_string(
      "domain: { min: [0, 0, 0], max: [1.0, 0.5, 0.8] }\nfluid:\n  - box: { min: [0, 0, 0], max: [0.2, 0.2, 0.2] }\n",
      "still.yaml");
  for (double t : {0.0, 0.3, 1.0, 100.0}) {
    const pbf::Box b = pbf::domain_box_at(scene, t);
    for (int a = 0; a < 3; ++a) {
      CHECK(b.min[a] == kDomain.min[a]);
      CHECK(b.max[a] == kDomain.max[a]);
    }
  }
}
