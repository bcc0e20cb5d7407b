// Energy conservation of the leapfrog scheme with damping and friction off.
//
// Leapfrog stores v at half steps. The energy at time t_n is taken as
//   E_n = ½ m |v̄_n|² + U(x_n),  v̄_n = ½(v_{n−½} + v_{n+½}),
// i.e. the kinetic energy of the velocity interpolated to the time of the positions.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <optional>

#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;

TEST(Energy, ConservedWithoutDampingOrFriction) {
  // A small confined assembly: grown (with damping) until the mean contact force is 0.05 N
  // (about 400 kPa·d²), relaxed, then damping off and random velocities added whose kinetic
  // energy is 5 % of the elastic energy. The frictionless packing is fragile: it releases its
  // elastic energy into motion and becomes a dense, colliding, confined gas (contacts open and
  // close all the time), the hardest case for energy conservation.
  // Δt = 0.1 × the two-body critical step (≈ T_contact/30). Measured (docs/dem.md): max
  // deviation 1.6e-4 at 0.1, 1.7e-3 at 0.2, 0.4 at the default 0.6 (quasi-static runs are damped).
  const double L = 4e-3;
  auto box = test::cube_box(L);
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.0};
  def.wall_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.0};
  def.local_damping = 0.7;
  def.time_step_safety = 0.1;
  auto grown = std::optional<World>(
      test::grown_assembly(def, test::random_cloud(200, 0.25e-3, 0.4e-3, box, 7), box, 0.7, 5e-5, 5000, 0.05));
  ASSERT_TRUE(grown->set_local_damping(0.0));
  // Random velocities with a kinetic energy of 5 % of the elastic energy.
  double mass = 0;
  for (double im : grown->particles().inv_m) mass += 1.0 / im;
  const double v_rms = std::sqrt(2.0 * 0.05 * grown->measure().elastic_energy / mass);
  Rng rng(8);
  for (auto& v : grown->particles_mutable().v)
    for (int a = 0; a < 3; ++a) v[a] = v_rms * rng.normal() / std::sqrt(3.0);
  World* w = &*grown;
  const std::size_t n = w->particles().size();
  auto energy_now = [&](World& world) {
    // U(x_n) and v_{n-1/2} now; one step gives v_{n+1/2}.
    const double U = world.measure().elastic_energy;
    std::vector<Vec3> v_before(n);  // by id: a step may re-sort the slots
    for (std::size_t k = 0; k < n; ++k) v_before[world.particles().id[k]] = world.particles().v[k];
    EXPECT_TRUE(world.step());
    double K = 0;
    const auto& p = world.particles();
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 vm = 0.5 * (v_before[p.id[k]] + p.v[k]);
      K += 0.5 * norm2(vm) / p.inv_m[k];
    }
    return K + U;
  };
  std::vector<double> e;
  int samples_with_contacts = 0;
  const int samples = 1000, steps = 100000;
  for (int s_ = 0; s_ < samples; ++s_) {
    samples_with_contacts += w->measure().contacts > 10;
    e.push_back(energy_now(*w));
    ASSERT_TRUE(w->step(steps / samples - 1));
  }
  EXPECT_GE(w->step_count(), 100000u);
  if (std::getenv("GRAINLAB_ENERGY_TRACE"))
    for (std::size_t k = 0; k < e.size(); k += 50) std::printf("energy trace %zu %.10e\n", k, e[k]);
  const double e0 = e.front();
  double worst = 0;
  for (double x : e) worst = std::max(worst, std::abs(x - e0) / e0);
  std::printf("energy: kinetic/elastic at end %.3g\n", w->measure().kinetic_translational / w->measure().elastic_energy);
  std::printf("energy: max relative deviation %.3g, drift first/last tenth %.3g\n", worst,
              std::abs(std::accumulate(e.end() - samples / 10, e.end(), 0.0) -
                       std::accumulate(e.begin(), e.begin() + samples / 10, 0.0)) / (samples / 10) / e0);
  EXPECT_LT(worst, 1e-3);
  // No systematic drift: means of the first and last tenths agree far better than the bound.
  const double first = std::accumulate(e.begin(), e.begin() + samples / 10, 0.0) / (samples / 10);
  const double last = std::accumulate(e.end() - samples / 10, e.end(), 0.0) / (samples / 10);
  EXPECT_LT(std::abs(last - first) / e0, 5e-4);
  // The assembly really is confined and colliding: many samples have > 10 contacts, and spheres
  // moved enough to rebuild the neighbour list.
  EXPECT_GT(samples_with_contacts, samples / 10);
  EXPECT_GT(w->profile().pair_rebuilds, 0u);
}
