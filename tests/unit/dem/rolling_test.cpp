// Rolling resistance (dem/laws/rolling_resistance.hpp) on one pair under imposed rotation: the
// elastic branch of stiffness k_r = β_r·k_s·R*², the limit μ_r·R*·F_n, the energy balance
// (work of the moments = stored + dissipated), and a free pair that conserves its energy.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "support/scratch.hpp"
#include "support/scenes.hpp"

using namespace grainlab;
using namespace grainlab::dem;

namespace {

constexpr double r = 0.5e-3, overlap = 1e-6, dt = 1e-8;

// Sphere b above sphere a (normal +z) with a fixed overlap, both kinematic (positions and spins
// imposed): a spins at −ω about x, b at +ω, so the contact point does not slip (no shear force)
// and the pair rolls at ω_b − ω_a = 2ω.
World counter_rotating_pair(const ContactLaw& law, double omega) {
  WorldDef def;
  def.particle_law = law;
  def.time_step = dt;
  std::vector<SphereInit> s = {{{0.01, 0.01, 0.01}, r, 2500, {}, {-omega, 0, 0}},
                               {{0.01, 0.01, 0.01 + 2 * r - overlap}, r, 2500, {}, {omega, 0, 0}}};
  auto w = World::create(def, s, test::cube_box(0.02));
  if (!w) throw std::runtime_error(w.error().message);
  for (auto& im : w->particles_mutable().inv_m) im = 0.0;
  for (auto& iI : w->particles_mutable().inv_I) iI = 0.0;
  return std::move(*w);
}

// The moment on the sphere with the given id [N·m].
Vec3 moment_on(const World& w, std::uint32_t id) {
  const auto& p = w.particles();
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.id[k] == id) return p.t[k];
  return {};
}

struct Case {
  const char* name;
  ContactLaw law;
  double k_s;  // the law's tangential stiffness at the overlap [N/m]
  double f_n;  // its normal force [N]
};

std::vector<Case> cases() {
  const double r_eff = r / 2;
  LinearSpringCoulomb lin{.k_n = 3e7, .k_s = 1e7, .mu = 0.453, .rolling = {.mu_r = 0.1}};
  HertzMindlin hz{.mu = 0.453, .rolling = {.mu_r = 0.1, .stiffness_factor = 0.5}};
  const double k_t = 8.0 * hz.g_star() * std::sqrt(r_eff * overlap);
  const double f_hz = 4.0 / 3.0 * hz.e_star() * std::sqrt(r_eff) * std::pow(overlap, 1.5);
  return {{"linear", lin, 1e7, 3e7 * overlap}, {"hertz_mindlin", hz, 0.5 * k_t, f_hz}};
}

}  // namespace

TEST(RollingResistance, ElasticBranchOfStiffnessKrThenTheLimitMuRTimesRStarTimesFn) {
  for (const Case& c : cases()) {
    const double r_eff = r / 2;
    const double k_r = c.k_s * r_eff * r_eff;  // β_r already in c.k_s
    const double m_max = 0.1 * r_eff * c.f_n;
    const double theta_y = m_max / k_r;  // rolling angle where the limit is reached
    const double omega = theta_y / (2 * 100 * dt);  // the limit after 100 steps
    World w = counter_rotating_pair(c.law, omega);
    int elastic = 0, plastic = 0;
    for (int k = 1; k <= 300; ++k) {
      ASSERT_TRUE(w.step());
      const Vec3 mb = moment_on(w, 1), ma = moment_on(w, 0);
      const double theta = 2 * omega * dt * k;
      // The moment opposes the relative rotation (+x), and a receives its opposite.
      EXPECT_NEAR(mb.y, 0.0, 1e-12 * m_max);
      EXPECT_NEAR(mb.z, 0.0, 1e-12 * m_max);
      EXPECT_NEAR(norm(ma + mb), 0.0, 1e-12 * m_max) << c.name << " k = " << k;
      if (theta < 0.99 * theta_y) {
        EXPECT_NEAR(-mb.x / (k_r * theta), 1.0, 1e-9) << c.name << " k = " << k;
        ++elastic;
      } else if (theta > 1.01 * theta_y) {
        EXPECT_NEAR(-mb.x / m_max, 1.0, 1e-9) << c.name << " k = " << k;
        ++plastic;
      }
    }
    EXPECT_GT(elastic, 90) << c.name;
    EXPECT_GT(plastic, 190) << c.name;
    // The rolling spring's energy at the limit: ½·M_max²/k_r.
    EXPECT_NEAR(w.measure().rolling_elastic_energy / (0.5 * m_max * m_max / k_r), 1.0, 1e-9) << c.name;
    // No shear force: the contact point does not slip.
    w.for_each_contact([&](const ContactView& v) {
      EXPECT_LT(norm(v.force - dot(v.force, v.normal) * v.normal), 1e-9 * c.f_n) << c.name;
    });
  }
}

TEST(RollingResistance, WorkOfTheMomentsIsStoredThenDissipatedAtTheLimit) {
  // The driver's work on the pair, −Σ M·(ω_b − ω_a)·Δt over the steps (trapezoidal in the
  // moment, exact for a linear spring), against ½|M|²/k_r while elastic and against
  // ½M_max²/k_r + M_max·(θ − θ_y) once at the limit. Then the rotation is reversed: elastic
  // unloading gives the stored energy back, and the limit is met again in the other sense.
  const Case c = cases()[0];
  const double r_eff = r / 2, k_r = c.k_s * r_eff * r_eff, m_max = 0.1 * r_eff * c.f_n;
  const double theta_y = m_max / k_r, omega = theta_y / (2 * 100 * dt);
  World w = counter_rotating_pair(c.law, omega);
  double work = 0, m_prev = 0;
  auto advance = [&](double sense) {
    ASSERT_TRUE(w.step());
    const double m = moment_on(w, 1).x;
    work -= 0.5 * (m + m_prev) * sense * 2 * omega * dt;
    m_prev = m;
  };
  for (int k = 1; k <= 50; ++k) advance(1.0);
  EXPECT_NEAR(work / w.measure().rolling_elastic_energy, 1.0, 1e-9) << "elastic: all work stored";
  for (int k = 51; k <= 250; ++k) advance(1.0);
  const double theta = 2 * omega * dt * 250;
  const double dissipated = m_max * (theta - theta_y);
  EXPECT_NEAR(w.measure().rolling_elastic_energy, 0.5 * m_max * m_max / k_r, 1e-9 * m_max * theta_y);
  EXPECT_NEAR((work - w.measure().rolling_elastic_energy) / dissipated, 1.0, 1e-6);
  // Reverse the rotation: the moment falls at k_r back through zero to −M_max.
  auto& p = w.particles_mutable();
  for (std::size_t k = 0; k < p.size(); ++k) p.w[k] = -p.w[k];
  for (int k = 1; k <= 100; ++k) advance(-1.0);  // θ_y back: the spring unloads to zero
  EXPECT_NEAR(moment_on(w, 1).x / m_max, 0.0, 1e-6) << "unloaded";
  EXPECT_NEAR((work - w.measure().rolling_elastic_energy) / dissipated, 1.0, 1e-6)
      << "the elastic unloading gave the stored energy back";
  for (int k = 1; k <= 150; ++k) advance(-1.0);  // 1.5 θ_y more: to the other limit, 0.5 θ_y at it
  EXPECT_NEAR(moment_on(w, 1).x / m_max, 1.0, 1e-6) << "reversed to the other limit";
  EXPECT_NEAR((work - w.measure().rolling_elastic_energy) / (dissipated + 0.5 * m_max * theta_y), 1.0, 1e-6);
}

TEST(RollingResistance, FreePairConservesEnergyAndTheLimitOnlyDissipates) {
  // Centres held, spins free (no local damping, no dashpots): sphere b spun up against a. The
  // rotational kinetic energy goes into the rolling and shear springs and back; with a high
  // limit the total is conserved to the leapfrog's accuracy; with a low one it only falls.
  for (double mu_r : {10.0, 0.02}) {
    WorldDef def;
    def.particle_law = LinearSpringCoulomb{.k_n = 3e7, .k_s = 1e7, .mu = 10.0, .rolling = {.mu_r = mu_r}};
    def.time_step = dt / 10;  // ω_n·Δt ≈ 4e-3 for the stiffest mode (the shear spring on the spin)
    std::vector<SphereInit> s = {{{0.01, 0.01, 0.01}, r, 2500},
                                 {{0.01, 0.01, 0.01 + 2 * r - overlap}, r, 2500, {}, {3000.0, 0, 0}}};
    auto w = World::create(def, s, test::cube_box(0.02));
    ASSERT_TRUE(w);
    for (auto& im : w->particles_mutable().inv_m) im = 0.0;
    // The normal spring's energy is constant (centres held): left out, so that the rest is seen.
    auto energy = [&] {
      const Measures m = w->measure();
      return m.kinetic_rotational + m.elastic_energy - 0.5 * 3e7 * overlap * overlap;
    };
    ASSERT_TRUE(w->step());
    const double e0 = energy();
    // Measured with the half-step spins, the total wobbles by O(ω_n·Δt) about its true value.
    double e_min = e0, e_max = e0, rolled = 0;
    for (int k = 0; k < 20000; ++k) {
      ASSERT_TRUE(w->step());
      const double e = energy();
      e_min = std::min(e_min, e);
      e_max = std::max(e_max, e);
      rolled = std::max(rolled, w->measure().rolling_elastic_energy);
    }
    std::printf("mu_r = %g: energy between %.5f and %.5f of the start, %.4f at the end; rolling spring up to %.3f\n", mu_r,
                e_min / e0, e_max / e0, energy() / e0, rolled / e0);
    EXPECT_LT(e_max / e0 - 1, 1e-2) << "never gains energy";
    EXPECT_GT(rolled, 0.01 * e0) << "the rolling spring took a share of the energy";
    if (mu_r > 1) {
      EXPECT_LT((e_max - e_min) / e0, 5e-3) << "conserved (leapfrog: half-step spins)";
    } else {
      EXPECT_LT(energy(), 0.9 * e0) << "the limit dissipated";
    }
  }
}

TEST(RollingResistance, ParametersAreValidatedAndTheRegistryReadsThem) {
  auto l = make_contact_law("hertz_mindlin", {{"rolling_friction", 0.3}, {"rolling_damping", 0.2}});
  ASSERT_TRUE(l) << l.error().message;
  EXPECT_EQ(rolling_resistance(*l).mu_r, 0.3);
  EXPECT_EQ(rolling_resistance(*l).damping, 0.2);
  EXPECT_EQ(rolling_resistance(*l).stiffness_factor, 1.0);
  auto bad = make_contact_law("linear", {{"rolling_friction", -0.1}});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("rolling_friction"), std::string::npos);
  auto bad2 = make_contact_law("linear", {{"rolling_damping", 1.0}});
  ASSERT_FALSE(bad2);
  EXPECT_NE(bad2.error().message.find("rolling_damping"), std::string::npos);
  // β_r > 1 shortens the time-step bound by the rolling spring; β_r ≤ 1 leaves it.
  const double m = 1e-6, I = 0.4 * m * r * r;
  const LinearSpringCoulomb plain{};
  LinearSpringCoulomb stiff{.rolling = {.mu_r = 0.1, .stiffness_factor = 4.0}};
  LinearSpringCoulomb soft{.rolling = {.mu_r = 0.1, .stiffness_factor = 1.0}};
  EXPECT_EQ(soft.critical_time_step(m, I, r), plain.critical_time_step(m, I, r));
  EXPECT_NEAR(stiff.critical_time_step(m, I, r), std::sqrt(I / (2 * 4.0 * plain.k_s * r * r)), 1e-20);
}

TEST(RollingResistance, CheckpointKeepsTheRollingSprings) {
  // A pair loaded into its elastic branch, saved and restored, continues bit-identically.
  const Case c = cases()[0];
  const double r_eff = r / 2, k_r = c.k_s * r_eff * r_eff, m_max = 0.1 * r_eff * c.f_n;
  World a = counter_rotating_pair(c.law, m_max / k_r / (2 * 100 * dt));
  ASSERT_TRUE(a.step(40));
  const auto path = test::scratch_dir("rolling") / "rolling.ckpt";
  ASSERT_TRUE(a.save_checkpoint(path));
  auto b = World::load_checkpoint(path);
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(rolling_resistance(b->def().particle_law).mu_r, 0.1);
  for (World* w : {&a, &*b}) ASSERT_TRUE(w->step(100));
  EXPECT_EQ(a.state_hash(), b->state_hash());
  EXPECT_NEAR(-moment_on(*b, 1).x / m_max, 1.0, 1e-9);
  std::filesystem::remove(path);
}
