#pragma once
// grainlab::schema — the definitions a run is made of, each with one reader (from a config
// table), one writer (JSON with the same keys) and its defaults in one place. Study files,
// prepare and calibration configs and the CLI's options all go through these readers, so that
// one quantity has one key, with its unit in the name, everywhere grainlab reads or writes it.
//
// A material ([materials.NAME] in a study, [material] in prepare and calibration configs):
//
//   density_kg_per_m3 = 2500     solid density
//   law = "linear"               the contact law (dem's registry); its keys follow, e.g. for
//   kn_N_per_m = 3.0e7           "linear": kn_N_per_m, ks_N_per_m, mu, damping_normal,
//   ks_N_per_m = 1.0e7           damping_shear, dashpot_mode (dem/contact_law.hpp)
//   mu = 0.453
//   mu_wall = 0.0                friction of the sphere–wall contacts; the wall law is the
//                                sphere law with this friction
//   damping = 0.628              local (non-viscous) damping α
//   density_scale = 1.0          uniform density scaling (a numerical setting, recorded)
//   time_step_safety = 0.6       Δt as a fraction of the critical time step
//
// The defaults are the study's glass balls (its Table 1).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "core/expected.hpp"
#include "dem/contact_law.hpp"
#include "dem/world.hpp"

namespace grainlab::schema {

struct MaterialDef {
  double density_kg_per_m3 = 2500.0;
  dem::ContactLaw particle_law = dem::default_contact_law();  ///< sphere–sphere contacts
  double mu_wall = 0.0;            ///< [-] ≥ 0
  double damping = 0.628;          ///< local damping α [-] in [0, 1)
  double density_scale = 1.0;      ///< [-] > 0
  double time_step_safety = 0.6;   ///< [-] in (0, 1]

  /// Sphere–wall contacts: the sphere law with μ_wall.
  /// The sphere law with the wall friction, without rolling resistance (a wall is a smooth plane).
  dem::ContactLaw wall_law() const { return dem::without_rolling(dem::with_friction(particle_law, mu_wall)); }
  /// The law's normal stiffness [N/m] (the stiffness number k_n/(p′·d50) is checked with it).
  /// The overlap of a contact of effective radius r_eff carrying force f (dem::overlap_at_force).
  double overlap_at_force(double f, double r_eff) const { return dem::overlap_at_force(particle_law, f, r_eff); }
};

/// Reads the material of table `table` ("materials.glass", "material"); every key is optional
/// (the defaults above). Errors name FILE:LINE, the key and the range.
Expected<MaterialDef> read_material(config::Config& c, const std::string& table);

/// The same keys as the table, every value written (defaults included).
nlohmann::json material_json(const MaterialDef& m);

/// Puts the material's laws and numerical settings into a World definition (the density goes
/// with the spheres: SpecimenDef::density and the like).
void apply_material(const MaterialDef& m, dem::WorldDef& w);

/// Keys that were renamed: if a config still has `old_key`, an error naming its line and the
/// new key (an old key read silently as unknown, or ignored, would change a result unseen).
struct RenamedKey {
  std::string old_key;
  std::string new_key;
};
Expected<void> check_renamed(const config::Config& c, const std::vector<RenamedKey>& renamed);

}  // namespace grainlab::schema
