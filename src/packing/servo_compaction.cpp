#include "packing/servo_compaction.hpp"

#include <cmath>
#include <numbers>

#include "control/stop_rules.hpp"
#include "grading/sampler.hpp"
#include "packing/random_placement.hpp"

namespace grainlab::packing {

Expected<RandomCloud> random_cloud(const grading::FamilyDef& grading, std::size_t spheres,
                                   std::uint64_t seed, double solid_fraction) {
  auto curve = grading::make_grading(grading);
  if (!curve) return curve.error();
  return random_cloud(*curve, spheres, seed, solid_fraction);
}

Expected<RandomCloud> random_cloud(const grading::GradingCurve& curve, std::size_t spheres,
                                   std::uint64_t seed, double solid_fraction) {
  const auto sample = grading::sample_specimen(curve, spheres, seed);
  RandomCloud c;
  c.max_passing_error = sample.max_passing_error;
  double vs = 0;
  c.radii.resize(sample.diameters_m.size());
  for (std::size_t k = 0; k < c.radii.size(); ++k) {
    c.radii[k] = 0.5 * sample.diameters_m[k];
    vs += 4.0 / 3.0 * std::numbers::pi * c.radii[k] * c.radii[k] * c.radii[k];
  }
  const double L = std::cbrt(vs / solid_fraction);
  c.box.lo = {0, 0, 0};
  c.box.hi = {L, L, L};
  auto centres = place_randomly(c.radii, c.box, PlacementDef{.seed = seed});
  if (!centres) return centres.error();
  c.centres = std::move(*centres);
  return c;
}

Expected<std::uint64_t> grow_to_stress(dem::World& world, const GrowthDef& def) {
  if (!(def.target_stress > 0)) return make_error("growth target stress must be > 0 Pa, got {}", def.target_stress);
  if (!(def.inertial_number >= 0)) return make_error("growth inertial number must be ≥ 0, got {}", def.inertial_number);
  const dem::ContactLaw& law = world.def().particle_law;
  // Effective density (density scaling included): growth keeps it, as masses follow the radii.
  const auto [r_mean0, rho] = dem::mean_size_and_density(world);
  double r_mean = r_mean0;
  // Relative radius change per step at the inertial-number cap: g = I·Δt·sqrt(σ/ρ)/d̄.
  auto quasi_static_rate = [&] {
    return def.inertial_number * world.time_step() * std::sqrt(def.target_stress / rho) / (2.0 * r_mean);
  };
  double gain = 0;  // relative growth per unit relative stress error; 0 = no estimate yet
  double cap = def.max_rate;
  std::uint64_t steps = 0;
  for (; steps < def.max_steps; ++steps) {
    const Vec3 bs = control::boundary_stress(world);
    const double sigma = (bs.x + bs.y + bs.z) / 3.0;
    const double err = (def.target_stress - sigma) / def.target_stress;
    if (steps % def.check_every == 0) {
      if (def.stop && def.stop->load()) return make_error("interrupted");
      const dem::Measures m = world.measure();
      if (steps > 0 && std::abs(err) < def.tolerance &&
          (def.unbalanced_tolerance <= 0 || m.unbalanced_max_ratio < def.unbalanced_tolerance))
        break;
      if (def.stop_void_ratio > 0 && m.void_ratio <= def.stop_void_ratio) break;
      if (sigma > 0.1 * def.target_stress && m.mean_contact_force > 0) {
        // The mean overlap at the target stress: the mean contact force scaled to it, through the
        // law (linear: F/k_n; Hertz: its δ(F) for a pair of mean-radius spheres, R* = r̄/2).
        const double overlap_at_target =
            dem::overlap_at_force(law, m.mean_contact_force * def.target_stress / sigma, 0.5 * r_mean);
        gain = def.relaxation * overlap_at_target / (2.0 * r_mean);
      } else {
        gain = 0;
      }
      cap = def.inertial_number > 0 ? std::min(def.max_rate, quasi_static_rate()) : def.max_rate;
    }
    const double rate = gain > 0 ? std::clamp(gain * err, -cap, cap) : std::clamp(cap * err, -cap, cap);
    if (auto r = world.scale_radii(1.0 + rate); !r) return r.error();
    r_mean *= 1.0 + rate;
    if (auto r = world.step(); !r) return r.error();
  }
  return steps;
}

Expected<DenseAssembly> build_dense_assembly(
    const DenseAssemblyDef& def, const std::function<void(std::uint64_t, const dem::Measures&)>& progress) {
  auto cloud = random_cloud(def.grading, def.spheres, def.seed, def.initial_solid_fraction);
  if (!cloud) return cloud.error();
  const auto& radii = cloud->radii;
  const dem::WallBox& box = cloud->box;
  std::vector<dem::SphereInit> spheres(radii.size());
  for (std::size_t k = 0; k < radii.size(); ++k) spheres[k] = {cloud->centres[k], radii[k], def.density};
  dem::WorldDef wdef = def.world;
  const dem::ContactLaw test_law = def.world.particle_law;
  if (def.prep_friction >= 0)
    wdef.particle_law = dem::with_friction(wdef.particle_law, def.prep_friction);
  auto world = dem::World::create(wdef, spheres, box);
  if (!world) return world.error();
  GrowthDef g;
  g.target_stress = def.compaction.target_stress;
  auto radius_sum = [](const dem::World& w) {
    double s = 0;
    for (double r : w.particles().r) s += r;  // invariant under the engine's slot re-sorting
    return s;
  };
  const double r_before = radius_sum(*world);
  auto grown = grow_to_stress(*world, g);
  if (!grown) return grown.error();
  // Growth changed the sphere sizes; scale the jammed scene back so that the assembly has the
  // drawn grading (d50), then let the servo restore the stress.
  if (def.restore_drawn_sizes)
    if (auto r = world->scale_scene(r_before / radius_sum(*world)); !r) return r.error();
  if (auto r = world->set_particle_law(test_law); !r) return r.error();
  auto rep = control::consolidate(*world, def.compaction, progress);
  if (!rep) return rep.error();
  return DenseAssembly{std::move(world.value()), *rep};
}

}  // namespace grainlab::packing
