// grainlab prepare's configuration reader and preparation (study/prepare.hpp), moved here from the
// CLI so that the Python module runs the same code.
#include "study/prepare.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "control/rest.hpp"
#include "core/output_dir.hpp"
#include "core/version.hpp"
#include "io/provenance.hpp"
#include "packing/text_packing.hpp"
#include "schema/grading.hpp"
#include "schema/material.hpp"
#include "schema/preparation.hpp"
#include "schema/stages.hpp"
#include "study/study.hpp"

namespace grainlab::study {
namespace {

namespace fs = std::filesystem;
using config::Range;

#define GET(var, expr)             \
  {                                \
    auto v_ = (expr);              \
    if (!v_) return v_.error();    \
    var = *v_;                     \
  }

// Keys of earlier prepare configs that a study names otherwise: refused with the new name.
Expected<void> check_renamed_keys(const config::Config& c) {
  // Keys of earlier prepare configs that a study's material table names otherwise.
  if (auto r = schema::check_renamed(c, {{"specimen.density_kg_m3", "material.density_kg_per_m3"},
                                         {"contact.k_n_N_per_m", "material.kn_N_per_m"},
                                         {"contact.k_s_N_per_m", "material.ks_N_per_m"},
                                         {"contact.mu", "material.mu"},
                                         {"contact.wall_mu", "material.mu_wall"},
                                         {"numerics.local_damping", "material.damping"},
                                         {"numerics.time_step_safety", "material.time_step_safety"},
                                         {"numerics.density_scale", "material.density_scale"}});
      !r)
    return r;
  // Keys a study's [specimens.NAME] table names otherwise (schema/specimen.hpp).
  if (auto r = schema::check_renamed(c, {{"preparation.e_tolerance", "specimen.e_tolerance"},
                                         {"preparation.friction_max", "specimen.prep_friction_max"},
                                         {"preparation.placement_solid_fraction", "specimen.initial_solid_fraction"},
                                         {"numerics.mass_scaling_d_mm", "specimen.mass_scaling_d_mm"},
                                         {"specimen.sizing", "specimen.box_mm (> 0: sized by the box; left out: by the grading)"},
                                         {"servo.stress_tolerance", "consolidation.stress_tolerance"},
                                         {"servo.unbalanced_tolerance", "consolidation.unbalanced_tolerance"},
                                         {"servo.relaxation", "consolidation.servo_relaxation"},
                                         {"servo.max_wall_speed_m_s", "consolidation.servo_max_wall_speed_m_per_s"},
                                         {"servo.max_steps", "consolidation.max_steps"},
                                         {"servo.settle_inertial_times", "consolidation.settle_inertial_times"},
                                         {"servo.settle_e_change", "consolidation.settle_e_change"},
                                         {"preparation.rest_check_inertial_times", "consolidation.rest_check_inertial_times"}});
      !r)
    return r;
  return {};
}

// [specimen]: a study's specimen recipe (schema/specimen.hpp), and prepare's name and p0′.
Expected<void> read_specimen_table(config::Config& c, const fs::path& config_path, PrepareConfig& L) {
  auto& d = L.def;
  GET(L.name, c.string("specimen.name", config_path.stem().string()));
  if (c.has("specimen.state_parameter"))
    return make_error("{}: specimen.state_parameter: a state parameter needs the grading's critical state line, which "
                      "grainlab prepare does not measure; use a study with [csl] or specimen.e0 / relative_density",
                      c.origin("specimen.state_parameter"));
  GET(L.recipe, schema::read_specimen_recipe(c, "specimen"));
  const schema::SpecimenRecipe& recipe = L.recipe;
  d.method = recipe.method == schema::SpecimenRecipe::Method::Study ? packing::PrepMethod::Study
                                                                    : packing::PrepMethod::FrictionAdjusted;
  d.spheres = recipe.spheres;
  d.seed = recipe.seed;
  d.e0 = recipe.e0.value_or(0);  // a relative_density target sets it once the index void ratios are known
  L.state = recipe.relative_density ? StateTarget{StateKind::RelativeDensity, *recipe.relative_density}
                                    : StateTarget{StateKind::VoidRatio, d.e0};
  d.sizing = recipe.box_mm > 0 ? packing::Sizing::Box : packing::Sizing::Grading;
  d.box_length = recipe.box_mm * 1e-3;
  d.e_tolerance = recipe.e_tolerance;
  d.friction_max = recipe.prep_friction_max;
  d.placement_solid_fraction = recipe.initial_solid_fraction;
  d.mass_scaling_d_m = recipe.mass_scaling_d_mm * 1e-3;  // recorded in specimen.json; the saved specimen keeps these masses
  d.world.boundary = recipe.boundary;
  double p0_kPa = 0;
  GET(p0_kPa, c.number("specimen.p0_kPa", 400, Range::positive()));
  d.p0 = p0_kPa * 1e3;
  return {};
}

// [consolidation]: the preparation's servo and the rest check.
Expected<void> read_servo_table(config::Config& c, PrepareConfig& L) {
  auto& d = L.def;
  // The preparation's servo: the keys of a study's [consolidation] table (schema/stages.hpp), with
  // the preparation's own defaults (those of every specimen grainlab prepare made so far).
  triaxial::ConsolidationDef servo;
  servo.stress_tolerance = 0.005;
  servo.unbalanced_tolerance = 1e-3;
  servo.servo.relaxation = d.compaction.servo.relaxation;
  servo.servo.max_wall_speed = d.compaction.servo.max_wall_speed;
  servo.servo.integral_steps = d.compaction.servo.integral_steps;  // proportional (packing::CompactionDef)
  servo.max_steps = 5'000'000;
  servo.settle_inertial_times = 100;
  servo.settle_e_change = 1e-5;
  servo.rest_check_inertial_times = 10;
  GET(servo, schema::read_consolidation(c, "consolidation", servo));
  if (servo.relax_inertial_times > 0)
    return make_error("{}: consolidation.relax_inertial_times: the relaxation before a shear is a study's "
                      "(docs/specimens.md §7); grainlab prepare saves the specimen as consolidated",
                      c.origin("consolidation.relax_inertial_times"));
  d.compaction.stress_tolerance = servo.stress_tolerance;
  d.compaction.unbalanced_tolerance = servo.unbalanced_tolerance;
  d.compaction.servo.relaxation = servo.servo.relaxation;
  d.compaction.servo.max_wall_speed = servo.servo.max_wall_speed;
  d.compaction.servo.integral_steps = servo.servo.integral_steps;
  d.compaction.max_steps = servo.max_steps;
  d.compaction.settle_inertial_times = servo.settle_inertial_times;
  d.compaction.settle_e_change = servo.settle_e_change;
  d.compaction.check_every = d.check_every;
  L.rest_check_inertial_times = servo.rest_check_inertial_times;
  return {};
}

// Reads every key (docs/specimens.md); errors name the file, line and key.
}  // namespace

Expected<PrepareConfig> read_prepare_config(config::Config& c, const fs::path& config_path, int default_threads,
                                           int max_threads) {
  PrepareConfig L;
  auto& d = L.def;
  if (auto r = check_renamed_keys(c); !r) return r.error();
  if (auto r = read_specimen_table(c, config_path, L); !r) return r.error();

  // Grading: a sieve CSV (relative to the config file), points or a family (schema/grading.hpp).
  schema::GradingDef grading;
  GET(grading, schema::read_grading(c, "grading", config_path.parent_path()));
  auto curve = grading.make_curve();
  if (!curve) return make_error("{}: grading: {}", c.origin("grading.cu"), curve.error().message);
  d.grading = *curve;

  // The material: the same table and keys as a study's [materials.NAME] (schema/material.hpp).
  schema::MaterialDef material;
  GET(material, schema::read_material(c, "material"));
  d.density = material.density_kg_per_m3;
  schema::apply_material(material, d.world);
  std::int64_t threads;
  GET(threads, c.integer("numerics.threads", default_threads, Range::closed(1, max_threads)));
  d.world.threads = static_cast<int>(threads);
  if (auto r = schema::read_preparation(c, "preparation", d); !r) return r.error();
  if (auto r = read_servo_table(c, L); !r) return r.error();
  GET(L.lab_e_max, c.optional_number("index.lab_e_max", Range::positive()));
  GET(L.lab_e_min, c.optional_number("index.lab_e_min", Range::positive()));
  GET(L.index, read_index_keys(c));
  if (L.lab_e_max.has_value() != L.lab_e_min.has_value())
    return make_error("{}: index.lab_e_max and index.lab_e_min go together", c.source_name());
  if (L.lab_e_max && !(*L.lab_e_max > *L.lab_e_min))
    return make_error("{}: index.lab_e_max: expected a number > index.lab_e_min", c.origin("index.lab_e_max"));
  if (auto r = c.check_unknown(); !r) return r.error();
  // grainlab prepare makes a specimen at a state; a growth specimen (e0 is what it is) is a study's.
  const schema::SpecimenRecipe& recipe = L.recipe;
  if (!recipe.e0 && !recipe.relative_density)
    return make_error("{}: specimen: give e0 or relative_density (the state grainlab prepare makes the specimen at)",
                      c.source_name());
  if (recipe.method == schema::SpecimenRecipe::Method::Growth)
    return make_error("{}: specimen.method: \"growth\" is a study's specimen method; grainlab prepare makes a specimen "
                      "at its e0 or relative_density with \"friction\" or \"study\"", c.origin("specimen.method"));
  return L;
}
#undef GET

const std::vector<std::string>& prepare_files() {
  static const std::vector<std::string> files = {"specimen.ckpt", "specimen.json", "config.resolved.toml", "packing.txt"};
  return files;
}

Expected<PreparedSpecimen> prepare_and_save(const PrepareConfig& L, const config::Config& cfg, const fs::path& dir,
                                            const fs::path& cache, const std::string& command_line,
                                            const packing::Logger& log) {
  const std::vector<std::string>& files = prepare_files();
  // The state asked for: a D_r target (or index.compute) needs the grading's own index void
  // ratios at this sphere count, from the cache or computed (study/specimen_state.hpp).
  packing::SpecimenDef def = L.def;
  StateReference ref;
  ref.target = L.state;
  ref.p0 = def.p0;
  ref.e0_target = def.e0;
  if (L.state.kind == StateKind::RelativeDensity || L.index.compute) {
    const auto req = index_request(def.grading, def.spheres, def.density, def.world, L.index);
    auto iv = cached_index_void_ratios(req, cache, log);
    if (!iv) return iv.error();
    ref.index = *iv;
    if (L.state.kind == StateKind::RelativeDensity) {
      def.e0 = ref.e0_target = void_ratio_at_relative_density(L.state.value, iv->values.e_max, iv->values.e_min);
      def.e_tolerance = std::min(def.e_tolerance, relative_density_tolerance * (iv->values.e_max - iv->values.e_min));
      log(fmt::format("relative_density {} against e_min {:.4f}, e_max {:.4f}: target e0 = {:.4f}", L.state.value,
                      iv->values.e_min, iv->values.e_max, def.e0));
    }
  }
  auto spec = packing::prepare_specimen(def, log);
  if (!spec) return spec.error();
  const auto& f = spec->facts;
  nlohmann::json j = packing::facts_json(f);
  j["name"] = L.name;
  j["state"] = state_json(ref, f.e0);
  if (L.rest_check_inertial_times > 0) {
    // On a copy, before anything is saved: the specimen itself is not moved.
    auto rc = control::check_rest_at_constant_volume(spec->world, L.rest_check_inertial_times);
    if (!rc) return rc.error();
    j["rest_check"] = packing::rest_check_json(*rc);
  }
  if (!f.e0_within_tolerance && L.state.kind == StateKind::RelativeDensity)
    j["limit_note"] = fmt::format("relative_density {} asks for e0 = {:.4f}: {}", L.state.value, def.e0, f.limit_note);
  if (L.lab_e_max)
    j["lab_index"] = {{"e_max", *L.lab_e_max}, {"e_min", *L.lab_e_min},
                      {"D_r", packing::relative_density(f.e0, *L.lab_e_max, *L.lab_e_min)}};
  j["numerics"] = io::numerics_json(spec->world);
  j["provenance"] = io::provenance_json(command_line);
  j["files"] = files;
  j["output_dir"] = dir.string();

  if (auto r = packing::save_specimen(*spec, dir); !r) return r.error();
  // specimen.json gets the full record (facts + index + provenance): replace the facts-only file.
  std::error_code ec;
  fs::remove(dir / "specimen.json", ec);
  if (auto r = write_text_file_atomic(dir / "specimen.json", j.dump(2) + "\n"); !r) return r.error();
  const std::string resolved = fmt::format("# grainlab prepare: resolved configuration ({})\n# command: {}\n{}",
                                           version_string, command_line, cfg.resolved_toml());
  if (auto r = write_text_file_atomic(dir / "config.resolved.toml", resolved); !r) return r.error();
  if (auto r = packing::write_text_packing(spec->world, dir / "packing.txt"); !r) return r.error();

  return PreparedSpecimen{std::move(*spec), std::move(j)};
}

}  // namespace grainlab::study
