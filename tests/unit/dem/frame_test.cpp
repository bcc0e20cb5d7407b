// Frame independence: a rigidly rotated scene gives rotated forces and moments, including the
// contribution of the shear-spring history built up during the run.
#include <gtest/gtest.h>

#include <cmath>

#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;

namespace {
Mat3 rotation(Vec3 axis, double angle) {
  axis *= 1.0 / norm(axis);
  const double c = std::cos(angle), s = std::sin(angle);
  Mat3 K{{{0, -axis.z, axis.y}, {axis.z, 0, -axis.x}, {-axis.y, axis.x, 0}}};
  Mat3 R = Mat3::identity();
  Mat3 K2 = K * K;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) += s * K(i, j) + (1 - c) * K2(i, j);
  return R;
}
}  // namespace

namespace {
// Forces and moments by original id.
std::pair<std::vector<Vec3>, std::vector<Vec3>> loads_by_id(const World& w) {
  std::vector<Vec3> f(w.particles().size()), t(w.particles().size());
  for (std::size_t k = 0; k < f.size(); ++k) {
    f[w.particles().id[k]] = w.particles().f[k];
    t[w.particles().id[k]] = w.particles().t[k];
  }
  return {f, t};
}
}  // namespace

TEST(FrameIndependence, ObliqueSpinningPairUnderArbitraryRotation) {
  // Two spheres meet obliquely with spins and stick-slip through the contact; the same scene
  // rotated by an arbitrary rotation must give the rotated forces and moments at every step of
  // the contact, although the shear spring is rebuilt incrementally in a different frame.
  const double L = 0.02, r = 0.5e-3;
  const Vec3 c{L / 2, L / 2, L / 2};
  std::vector<SphereInit> s = {{c - Vec3{r, 0.3 * r, 0}, r, 2500, {0.05, 0.01, 0.005}, {30, -80, 50}},
                               {c + Vec3{r, 0.3 * r, 0}, r, 2500, {-0.05, -0.01, 0}, {-20, 40, 90}}};
  const double gap = norm(s[1].x - s[0].x) - 2 * r;
  s[0].x += (0.5 * gap - 1e-9) * (s[1].x - s[0].x) * (1.0 / norm(s[1].x - s[0].x));
  s[1].x -= (0.5 * gap - 1e-9) * (s[1].x - s[0].x) * (1.0 / norm(s[1].x - s[0].x));
  const Mat3 R = rotation({0.3, -0.5, 0.8}, 0.7);
  std::vector<SphereInit> s_rot = s;
  for (auto& si : s_rot) {
    si.x = c + R * (si.x - c);
    si.v = R * si.v;
    si.w = R * si.w;
  }
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.3};
  def.time_step = 2e-9;
  auto a = World::create(def, s, test::cube_box(L));
  auto b = World::create(def, s_rot, test::cube_box(L));
  ASSERT_TRUE(a && b);
  int compared = 0;
  double max_shear_ratio = 0, f_peak = 0, f_err = 0, t_err = 0;
  for (int k = 0; k < 300; ++k) {
    ASSERT_TRUE(a->step() && b->step());
    const auto [fa, ta] = loads_by_id(*a);
    const auto [fb, tb] = loads_by_id(*b);
    if (norm(fa[0]) == 0) continue;
    ++compared;
    for (int q = 0; q < 2; ++q) {
      f_peak = std::max(f_peak, norm(fa[q]));
      f_err = std::max(f_err, norm(R * fa[q] - fb[q]));
      t_err = std::max(t_err, norm(R * ta[q] - tb[q]));
    }
    a->for_each_contact([&](const ContactView& cv) {
      const double fn = dot(cv.force, cv.normal);
      max_shear_ratio = std::max(max_shear_ratio, norm(cv.force - fn * cv.normal) / fn);
    });
  }
  // Positions of ~1e-2 m carry rounding of ~1e-18 m, i.e. k_n·1e-18 ≈ 1e-11 N of force noise:
  // compare against the peak force of the contact (a wrong history rotation errs by ~|F_s|).
  EXPECT_LT(f_err, 1e-7 * f_peak);
  EXPECT_LT(t_err, 1e-7 * f_peak * r);
  EXPECT_GT(compared, 100);
  EXPECT_GT(max_shear_ratio, 0.05);  // the tangential spring really carried load
}

TEST(FrameIndependence, ConfinedAssemblyUnderCubeSymmetry) {
  // A dense frictional assembly squeezed by the six walls (walls with friction, so wall contacts
  // carry history too), against the same scene turned by a rotation that maps the box onto
  // itself (90° about z, then 90° about x).
  const double L = 5e-3;
  const Vec3 c{L / 2, L / 2, L / 2};
  auto box = test::cube_box(L);
  WorldDef def;
  def.particle_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.453};
  def.wall_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 0.2};
  def.local_damping = 0.3;
  World grown = test::grown_assembly(def, test::random_cloud(250, 0.25e-3, 0.4e-3, box, 4), box, 0.62, 5e-5, 0);
  const Mat3 Rz{{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}}, Rx{{{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}};
  const Mat3 R = Rx * Rz;
  std::vector<SphereInit> s, s_rot;
  for (std::size_t k = 0; k < grown.particles().size(); ++k) {
    const auto& p = grown.particles();
    s.push_back({p.x[k], p.r[k], 2500.0, p.v[k], p.w[k]});
    s_rot.push_back({c + R * (p.x[k] - c), p.r[k], 2500.0, R * p.v[k], R * p.w[k]});
  }
  auto a = World::create(def, s, box);
  auto b = World::create(def, s_rot, box);
  ASSERT_TRUE(a && b);
  for (int fc = 0; fc < face_count; ++fc) {
    a->walls().velocity[fc] = is_plus(static_cast<Face>(fc)) ? -0.05 : 0.05;
    b->walls().velocity[fc] = a->walls().velocity[fc];
  }
  // Dense assemblies are chaotic: last-bit differences (the two scenes sum their contacts in a
  // different order) grow by about a decade per 150 steps here, so compare after 100 steps.
  ASSERT_TRUE(a->step(100) && b->step(100));
  EXPECT_GT(a->measure().contacts, 200u);
  EXPECT_GT(a->measure().wall_contacts, 20u);
  const auto [fa, ta] = loads_by_id(*a);
  const auto [fb, tb] = loads_by_id(*b);
  double fscale = 0;
  for (const Vec3& f : fa) fscale = std::max(fscale, norm(f));
  ASSERT_GT(fscale, 0);
  for (std::size_t k = 0; k < fa.size(); ++k) {
    EXPECT_LT(norm(R * fa[k] - fb[k]), 1e-6 * fscale) << "sphere " << k;
    EXPECT_LT(norm(R * ta[k] - tb[k]), 1e-6 * fscale * 0.4e-3) << "sphere " << k;
  }
}
