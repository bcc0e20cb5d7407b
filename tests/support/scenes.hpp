#pragma once
// Small scenes shared by the engine tests.
#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/rng.hpp"
#include "dem/world.hpp"

namespace grainlab::test {

/// A cube box [0, L]³.
inline dem::WallBox cube_box(double L) {
  dem::WallBox b;
  b.lo = {0, 0, 0};
  b.hi = {L, L, L};
  return b;
}

/// Random non-overlapping spheres (radii uniform in [r_min, r_max]) in the box, by rejection.
inline std::vector<dem::SphereInit> random_cloud(std::size_t n, double r_min, double r_max,
                                                 const dem::WallBox& box, std::uint64_t seed,
                                                 double density = 2500.0, double v_scale = 0.0) {
  Rng rng(seed);
  std::vector<dem::SphereInit> s;
  s.reserve(n);
  int tries = 0;
  while (s.size() < n && tries < 2000000) {
    ++tries;
    const double r = rng.uniform(r_min, r_max);
    Vec3 x;
    for (int a = 0; a < 3; ++a) x[a] = rng.uniform(box.lo[a] + r, box.hi[a] - r);
    bool ok = true;
    for (const auto& o : s)
      if (norm2(o.x - x) < (o.r + r) * (o.r + r)) {
        ok = false;
        break;
      }
    if (!ok) continue;
    dem::SphereInit si{x, r, density};
    for (int a = 0; a < 3; ++a) si.v[a] = v_scale * (rng.uniform() - 0.5);
    s.push_back(si);
  }
  return s;
}

/// A dense, contact-rich assembly: a random cloud whose radii grow by `growth_per_step` each
/// step (with damping) until the solid fraction is `solid_fraction`, then relaxes `relax` steps.
inline dem::World grown_assembly(dem::WorldDef def, std::vector<dem::SphereInit> cloud,
                                 const dem::WallBox& box, double solid_fraction,
                                 double growth_per_step = 2e-5, int relax = 500,
                                 double stop_mean_force = 0.0) {
  auto w = dem::World::create(def, cloud, box);
  if (!w) throw std::runtime_error(w.error().message);
  const dem::Measures m0 = w->measure();
  const double factor = std::cbrt(solid_fraction * m0.box_volume / m0.solid_volume);
  double grown = 1.0;
  // Optionally stop earlier, once the mean contact force reaches `stop_mean_force` [N] in a
  // connected network (Z > 4): a jammed state at a chosen stress level. Growth slows 25-fold
  // once contacts appear, so that the stop is not overshot.
  double rate = growth_per_step;
  for (std::uint64_t k = 0; grown < factor; ++k) {
    if (stop_mean_force > 0 && k % 10 == 0) {
      const dem::Measures m = w->measure();
      if (m.mean_contact_force > stop_mean_force && m.coordination > 4) break;
      if (m.coordination > 1) rate = growth_per_step / 25;
    }
    const double g = std::min(1.0 + rate, factor / grown);
    (void)w->scale_radii(g);
    grown *= g;
    if (!w->step()) throw std::runtime_error("growth failed");
  }
  if (!w->step(static_cast<std::uint64_t>(relax))) throw std::runtime_error("relax failed");
  return std::move(w.value());
}

/// Hash of a world state after moving all of it through a checkpoint-free path.
inline std::uint64_t run_and_hash(dem::World& w, std::uint64_t steps) {
  auto r = w.step(steps);
  return r ? w.state_hash() : 0;
}

}  // namespace grainlab::test
