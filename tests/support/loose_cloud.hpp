#pragma once
// A small loose cloud of spheres in a wall box, as a World: the tests of the growth, the
// expansion and the preparation start from it (study parameters, damping 0.628; radii 0.405–0.495
// mm in seven sizes; solid fraction 0.25; placed by packing::place_randomly, seeded).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <utility>
#include <vector>

#include "dem/world.hpp"
#include "packing/random_placement.hpp"

namespace grainlab::test {

inline dem::World loose_cloud_world(std::size_t n, std::uint64_t seed) {
  std::vector<double> radii(n);
  for (std::size_t k = 0; k < n; ++k) radii[k] = 0.45e-3 * (0.9 + 0.2 * static_cast<double>(k % 7) / 6.0);
  double vs = 0;
  for (double r : radii) vs += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double L = std::cbrt(vs / 0.25);
  dem::WallBox box;
  box.lo = {0, 0, 0};
  box.hi = {L, L, L};
  auto c = packing::place_randomly(radii, box, {.seed = seed});
  EXPECT_TRUE(c);
  std::vector<dem::SphereInit> s(n);
  for (std::size_t k = 0; k < n; ++k) s[k] = {(*c)[k], radii[k], 2500.0};
  dem::WorldDef def;
  def.local_damping = 0.628;
  auto w = dem::World::create(def, s, box);
  EXPECT_TRUE(w) << (w ? "" : w.error().message);
  return std::move(w).value();
}

}  // namespace grainlab::test
