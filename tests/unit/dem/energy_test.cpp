// Energy conservation of the leapfrog scheme with damping and friction off.
//
// Leapfrog stores v at half steps. The energy at time t_n is taken as
//   E_n = ½ m |v̄_n|² + U(x_n),  v̄_n = ½(v_{n−½} + v_{n+½}),
// i.e. the kinetic energy of the velocity interpolated to the time of the positions.
#include <gtest/gtest.h>

#include <cstdio>
#include <numeric>
#include <optional>

#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;

TEST(Energy, ConservedWithoutDampingOrFriction) {
  // A small confined assembly: grown to a jammed state (with damping), then damping off and
  // random velocities added, so it vibrates with persistent contacts and some make and break.
  const double L = 4e-3;
  auto box = test::cube_box(L);
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.0};
  def.wall_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.0};
  def.local_damping = 0.5;
  auto grown = std::optional<World>(
      test::grown_assembly(def, test::random_cloud(200, 0.25e-3, 0.4e-3, box, 7), box, 1.38, 5e-5, 300));
  ASSERT_TRUE(grown->set_local_damping(0.0));
  Rng rng(8);
  for (auto& v : grown->particles_mutable().v)
    for (int a = 0; a < 3; ++a) v[a] = rng.uniform(-0.02, 0.02);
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
    samples_with_contacts += w->measure().contacts > 100;
    e.push_back(energy_now(*w));
    ASSERT_TRUE(w->step(steps / samples - 1));
  }
  EXPECT_GE(w->step_count(), 100000u);
  const double e0 = e.front();
  double worst = 0;
  for (double x : e) worst = std::max(worst, std::abs(x - e0) / e0);
  std::printf("energy: max relative deviation %.3g, drift first/last tenth %.3g\n", worst,
              std::abs(std::accumulate(e.end() - samples / 10, e.end(), 0.0) -
                       std::accumulate(e.begin(), e.begin() + samples / 10, 0.0)) / (samples / 10) / e0);
  EXPECT_LT(worst, 1e-3);
  // No systematic drift: means of the first and last tenths agree far better than the bound.
  const double first = std::accumulate(e.begin(), e.begin() + samples / 10, 0.0) / (samples / 10);
  const double last = std::accumulate(e.end() - samples / 10, e.end(), 0.0) / (samples / 10);
  EXPECT_LT(std::abs(last - first) / e0, 2e-4);
  // The assembly really is confined and loaded: every sample has many contacts.
  EXPECT_EQ(samples_with_contacts, samples);
  EXPECT_GT(w->measure().contacts, 300u);
}
