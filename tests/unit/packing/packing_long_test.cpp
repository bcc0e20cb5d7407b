// Packing checks that compress samples to equilibrium (tens of seconds to minutes each on a
// loaded 2-core machine): labelled `long`.
#include <gtest/gtest.h>

#include "packing/specimen.hpp"

namespace gp = grainlab::packing;
using grainlab::grading::GradingCurve;

namespace {
gp::IndexVoidRatioDef jam_def(const GradingCurve& g, std::size_t n) {
  gp::IndexVoidRatioDef d;
  d.grading = g;
  d.spheres = n;
  d.stress = 10e3;
  d.with_e_max = false;
  d.world.local_damping = 0.628;
  d.world.threads = 2;
  return d;
}
}  // namespace

// Random close packing: frictionless spheres compressed to ≤ 10 kPa jam at φ ≈ 0.64 without
// walls; the walls of a small box lower it (Issue 3: 0.60–0.645 in a wall box). A polydisperse
// (Cu = 2.5) sample packs denser. index_void_ratios compacts at 400 kPa and unloads to 10 kPa
// (rigid limit at both: the same packing in fewer steps, docs/specimens.md §4).
TEST(Jamming, FrictionlessMonodisperseNearRandomClosePackingAndPolydisperseDenser) {
  auto mono = GradingCurve::from_points({0.9e-3, 0.9e-3 * 1.0001}, {0, 1});
  ASSERT_TRUE(mono);
  auto log = [](const std::string& l) { std::printf("%s\n", l.c_str()); };
  auto m = gp::index_void_ratios(jam_def(*mono, 1000), log);
  ASSERT_TRUE(m) << m.error().message;
  std::printf("monodisperse: phi %.4f in the box, %.4f in the measurement sphere\n", m->phi_max,
              1.0 / (1.0 + m->e_min_measurement_sphere));
  EXPECT_GE(m->phi_max, 0.60);
  EXPECT_LE(m->phi_max, 0.645);
  grainlab::grading::FamilyDef fd;
  fd.cu = 2.5;
  auto poly = grainlab::grading::make_grading(fd);
  ASSERT_TRUE(poly);
  auto p = gp::index_void_ratios(jam_def(*poly, 1000), log);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_GT(p->phi_max, m->phi_max);
  std::printf("phi (mu = 0, 10 kPa): monodisperse %.4f, Cu = 2.5 %.4f\n", m->phi_max, p->phi_max);
}
