#include "packing/servo_compaction.hpp"

#include <cmath>
#include <numbers>

#include "control/growth.hpp"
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
  control::GrowthDef g;
  g.target_stress = def.compaction.target_stress;
  auto radius_sum = [](const dem::World& w) {
    double s = 0;
    for (double r : w.particles().r) s += r;  // invariant under the engine's slot re-sorting
    return s;
  };
  const double r_before = radius_sum(*world);
  auto grown = control::grow_to_stress(*world, g);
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
