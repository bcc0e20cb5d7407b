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
/// step (with damping) until they are `factor` times larger, then relaxes for `relax` steps.
inline dem::World grown_assembly(dem::WorldDef def, std::vector<dem::SphereInit> cloud,
                                 const dem::WallBox& box, double factor, double growth_per_step = 2e-5,
                                 int relax = 500) {
  auto w = dem::World::create(def, cloud, box);
  if (!w) throw std::runtime_error(w.error().message);
  double grown = 1.0;
  while (grown < factor) {
    const double g = std::min(1.0 + growth_per_step, factor / grown);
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
