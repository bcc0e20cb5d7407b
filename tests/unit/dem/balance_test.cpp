// Newton's third law: contact forces and moments balance the forces on the walls.
#include <gtest/gtest.h>

#include <optional>

#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;

TEST(Balance, ParticleForcesAndMomentsBalanceWallForces) {
  auto box = test::cube_box(5e-3);
  auto s = test::random_cloud(400, 0.25e-3, 0.4e-3, box, 17, 2500.0, 0.3);
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.453, .damping_normal = 0.1};
  def.wall_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.3};
  def.threads = 2;
  auto w = std::optional<World>(test::grown_assembly(def, s, box, 0.62, 5e-5, 200));
  for (int fc = 0; fc < face_count; ++fc)
    w->walls().velocity[fc] = is_plus(static_cast<Face>(fc)) ? -0.2 : 0.2;
  ASSERT_TRUE(w->step(2000));
  // One more step with everything held still, so that the positions at which the forces were
  // computed are the positions read below (otherwise each moment is off by v·Δt × F).
  for (auto& v : w->particles_mutable().v) v = Vec3{};
  for (auto& om : w->particles_mutable().w) om = Vec3{};
  for (auto& im : w->particles_mutable().inv_m) im = 0;
  for (auto& iI : w->particles_mutable().inv_I) iI = 0;
  w->walls().velocity = {};
  ASSERT_TRUE(w->step(1));
  const auto& p = w->particles();
  Vec3 f_particles{}, m_particles{}, f_walls{}, m_walls{};
  double scale = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    f_particles += p.f[k];
    m_particles += cross(p.x[k], p.f[k]) + p.t[k];
    scale = std::max(scale, norm(p.f[k]));
  }
  for (int fc = 0; fc < face_count; ++fc) f_walls += w->walls().force[fc];
  w->for_each_contact([&](const ContactView& c) {
    if (c.is_wall) m_walls += cross(c.point, c.force);
    scale = std::max(scale, norm(c.force));
  });
  ASSERT_GT(w->measure().wall_contacts, 20u);
  EXPECT_LT(norm(f_particles + f_walls), 1e-10 * scale * p.size());
  EXPECT_LT(norm(m_particles + m_walls), 1e-10 * scale * 5e-3 * p.size());
}
