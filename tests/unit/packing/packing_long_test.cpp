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
// walls (0.64 ± 0.01 by protocol); the wall layers of a box lower it by a share that falls as
// 1/L (Issue 3: 0.60–0.645 in a wall box). Measured (docs/specimens.md §4): 1000 monodisperse
// spheres (box ≈ 10 d) φ = 0.586 in the box, 4000 (≈ 16 d) 0.6065, and 0.632 / 0.6345 in the
// measurement sphere (no wall layers). So the box bound is checked at 4000 spheres, the
// wall-free value in the measurement sphere, and the wall effect by the size trend. A
// polydisperse (Cu = 2.5) sample packs denser than a monodisperse one of the same N.
// index_void_ratios compacts at 400 kPa and unloads to 10 kPa (rigid limit at both: the same
// packing in fewer steps, docs/specimens.md §4).
TEST(Jamming, FrictionlessMonodisperseNearRandomClosePackingAndPolydisperseDenser) {
  auto mono = GradingCurve::from_points({0.9e-3, 0.9e-3 * 1.0001}, {0, 1});
  ASSERT_TRUE(mono);
  auto log = [](const std::string& l) { std::printf("%s\n", l.c_str()); };
  auto phi_ms = [](const gp::IndexVoidRatios& r) { return 1.0 / (1.0 + r.e_min_measurement_sphere); };
  auto big = gp::index_void_ratios(jam_def(*mono, 4000), log);
  ASSERT_TRUE(big) << big.error().message;
  std::printf("monodisperse, 4000: phi %.4f in the box, %.4f in the measurement sphere\n", big->phi_max,
              phi_ms(*big));
  EXPECT_GE(big->phi_max, 0.60);
  EXPECT_LE(big->phi_max, 0.645);
  EXPECT_NEAR(phi_ms(*big), 0.64, 0.01);
  auto small = gp::index_void_ratios(jam_def(*mono, 1000), log);
  ASSERT_TRUE(small) << small.error().message;
  std::printf("monodisperse, 1000: phi %.4f in the box, %.4f in the measurement sphere\n", small->phi_max,
              phi_ms(*small));
  EXPECT_LT(small->phi_max, big->phi_max);  // the wall layers weigh more in the smaller box
  grainlab::grading::FamilyDef fd;
  fd.cu = 2.5;
  auto poly = grainlab::grading::make_grading(fd);
  ASSERT_TRUE(poly);
  auto p = gp::index_void_ratios(jam_def(*poly, 1000), log);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_GT(p->phi_max, small->phi_max);
  std::printf("phi (mu = 0, 10 kPa, 1000 spheres): monodisperse %.4f, Cu = 2.5 %.4f\n", small->phi_max, p->phi_max);
}

// The same check in the periodic cell, where there are no wall layers: the box value itself is
// the interior's. Frictionless, monodisperse, the index protocol (growth, servo at 400 kPa,
// unloaded to 10 kPa). Random close packing: φ ≈ 0.636–0.640 (O'Hern et al. 2003; Agnolin & Roux
// 2007: 0.636–0.639 for fast, damped compressions) with an isostatic network, Z = 2d = 6 without
// rattlers.
TEST(Jamming, FrictionlessPeriodicCellNearRandomClosePackingAndIsostatic) {
  auto mono = GradingCurve::from_points({0.9e-3, 0.9e-3 * 1.0001}, {0, 1});
  ASSERT_TRUE(mono);
  auto log = [](const std::string& l) { std::printf("%s\n", l.c_str()); };
  gp::IndexVoidRatioDef d = jam_def(*mono, 1000);
  d.world.boundary = grainlab::dem::Boundary::Periodic;
  auto r = gp::index_void_ratios(d, log);
  ASSERT_TRUE(r) << r.error().message;
  std::printf("periodic, monodisperse, 1000: phi %.4f, Z without rattlers %.3f, ended %s\n", r->phi_max,
              r->e_min_coordination, r->e_min_end.c_str());
  EXPECT_GE(r->phi_max, 0.630);
  EXPECT_LE(r->phi_max, 0.645);
  EXPECT_NEAR(r->e_min_coordination, 6.0, 0.2);
}

// Jamming depends on the protocol: a slower compression jams denser (Chaudhuri, Berthier &
// Sastry 2010). The index protocol's growth at inertial number 1e-3 (above) against 1e-4,
// same 1000 monodisperse frictionless spheres in the periodic cell.
TEST(Jamming, SlowerGrowthJamsDenserInThePeriodicCell) {
  auto mono = GradingCurve::from_points({0.9e-3, 0.9e-3 * 1.0001}, {0, 1});
  ASSERT_TRUE(mono);
  auto log = [](const std::string& l) { std::printf("%s\n", l.c_str()); std::fflush(stdout); };
  double phi[2] = {0, 0};
  int k = 0;
  for (double inertial : {1e-4, 1e-3}) {
    gp::IndexVoidRatioDef d = jam_def(*mono, 1000);
    d.world.boundary = grainlab::dem::Boundary::Periodic;
    d.growth_inertial_number = inertial;
    auto r = gp::index_void_ratios(d, log);
    ASSERT_TRUE(r) << r.error().message;
    phi[k++] = r->phi_max;
    std::printf("periodic, monodisperse, 1000, growth at I = %g: phi %.4f, Z without rattlers %.3f, ended %s\n", inertial,
                r->phi_max, r->e_min_coordination, r->e_min_end.c_str());
    std::fflush(stdout);
  }
  EXPECT_GT(phi[0], phi[1]);
}
