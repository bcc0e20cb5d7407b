// grainlab prepare CONFIG [--set key=value]... [--json] [-o DIR]: builds a specimen (SPEC §6) from
// a TOML configuration, saves it (specimen.ckpt, specimen.json, config.resolved.toml,
// packing.txt) and prints its facts. Keys: docs/specimens.md.
#include <cmath>
#include <filesystem>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "core/version.hpp"
#include "io/provenance.hpp"
#include "config/config.hpp"
#include "core/output_dir.hpp"
#include "grading/grading.hpp"
#include "packing/specimen.hpp"
#include "packing/text_packing.hpp"
#include "schema/grading.hpp"
#include "schema/material.hpp"
#include "schema/preparation.hpp"
#include "schema/specimen.hpp"
#include "schema/stages.hpp"
#include "study/specimen_state.hpp"
#include "study/study.hpp"

namespace grainlab::cli {
namespace {

namespace fs = std::filesystem;
using config::Range;

struct PrepareOptions {
  std::string config;
  std::vector<std::string> sets;
  bool json = false;
  std::string out;
  std::string cache;
};

struct Loaded {
  packing::SpecimenDef def;
  study::StateTarget state;        ///< e0 or relative_density (specimen.*)
  study::IndexSettings index;      ///< [index] (the study's reader)
  std::optional<double> lab_e_max, lab_e_min;
  double rest_check_inertial_times = 10;  ///< 0: no rest check
  std::string name;
  schema::SpecimenRecipe recipe;   ///< [specimen] (the study's reader)
};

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
Expected<void> read_specimen_table(config::Config& c, const fs::path& config_path, Loaded& L) {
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
  L.state = recipe.relative_density ? study::StateTarget{study::StateKind::RelativeDensity, *recipe.relative_density}
                                    : study::StateTarget{study::StateKind::VoidRatio, d.e0};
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
Expected<void> read_servo_table(config::Config& c, Loaded& L) {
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
Expected<Loaded> read_config(config::Config& c, const fs::path& config_path) {
  Loaded L;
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
  GET(threads, c.integer("numerics.threads", default_threads, Range::closed(1, max_threads())));
  d.world.threads = static_cast<int>(threads);
  if (auto r = schema::read_preparation(c, "preparation", d); !r) return r.error();
  if (auto r = read_servo_table(c, L); !r) return r.error();
  GET(L.lab_e_max, c.optional_number("index.lab_e_max", Range::positive()));
  GET(L.lab_e_min, c.optional_number("index.lab_e_min", Range::positive()));
  GET(L.index, study::read_index_keys(c));
#undef GET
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

int run_prepare(const PrepareOptions& o, const std::string& command_line) {
  auto fail = [](const std::string& m, int code) {
    fmt::print(stderr, "grainlab prepare: {}\n", m);
    return code;
  };
  auto cfg = config::Config::load(o.config);
  if (!cfg) return fail(cfg.error().message, exit_bad_input);
  if (auto r = cfg->apply_overrides(o.sets); !r) return fail(r.error().message, exit_bad_input);
  auto loaded = read_config(*cfg, o.config);
  if (!loaded) return fail(loaded.error().message, exit_bad_input);
  const fs::path dir = o.out.empty() ? unused_path(fs::path("runs") / ("specimen-" + loaded->name)) : fs::path(o.out);
  const std::vector<std::string> files = {"specimen.ckpt", "specimen.json", "config.resolved.toml", "packing.txt"};
  auto made = prepare_output_dir(dir, files);
  if (!made) return fail(made.error().message, exit_bad_input);

  auto log = [](const std::string& s) { fmt::print(stderr, "{}\n", s); };
  // The state asked for: a D_r target (or index.compute) needs the grading's own index void
  // ratios at this sphere count, from the cache or computed (study/specimen_state.hpp).
  packing::SpecimenDef def = loaded->def;
  study::StateReference ref;
  ref.target = loaded->state;
  ref.p0 = def.p0;
  ref.e0_target = def.e0;
  if (loaded->state.kind == study::StateKind::RelativeDensity || loaded->index.compute) {
    const auto req = study::index_request(def.grading, def.spheres, def.density, def.mass_scaling_d_m, def.world,
                                          loaded->index);
    const fs::path cache = o.cache.empty() ? dir / "cache" : fs::path(o.cache);
    auto iv = study::cached_index_void_ratios(req, cache, log);
    if (!iv) return fail(iv.error().message, exit_failure);
    ref.index = *iv;
    if (loaded->state.kind == study::StateKind::RelativeDensity) {
      def.e0 = ref.e0_target = study::void_ratio_at_relative_density(loaded->state.value, iv->values.e_max, iv->values.e_min);
      def.e_tolerance = std::min(def.e_tolerance, study::relative_density_tolerance * (iv->values.e_max - iv->values.e_min));
      log(fmt::format("relative_density {} against e_min {:.4f}, e_max {:.4f}: target e0 = {:.4f}", loaded->state.value,
                      iv->values.e_min, iv->values.e_max, def.e0));
    }
  }
  auto spec = packing::prepare_specimen(def, log);
  if (!spec) return fail(spec.error().message, exit_failure);
  const auto& f = spec->facts;
  nlohmann::json j = packing::facts_json(f);
  j["name"] = loaded->name;
  j["state"] = study::state_json(ref, f.e0);
  if (loaded->rest_check_inertial_times > 0) {
    // On a copy, before anything is saved: the specimen itself is not moved.
    auto rc = control::check_rest_at_constant_volume(spec->world, loaded->rest_check_inertial_times);
    if (!rc) return fail(rc.error().message, exit_failure);
    j["rest_check"] = packing::rest_check_json(*rc);
  }
  if (!f.e0_within_tolerance && loaded->state.kind == study::StateKind::RelativeDensity)
    j["limit_note"] = fmt::format("relative_density {} asks for e0 = {:.4f}: {}", loaded->state.value, def.e0, f.limit_note);
  if (loaded->lab_e_max)
    j["lab_index"] = {{"e_max", *loaded->lab_e_max}, {"e_min", *loaded->lab_e_min},
                      {"D_r", packing::relative_density(f.e0, *loaded->lab_e_max, *loaded->lab_e_min)}};
  j["numerics"] = io::numerics_json(spec->world);
  j["provenance"] = io::provenance_json(command_line);
  j["files"] = files;
  j["output_dir"] = dir.string();

  if (auto r = packing::save_specimen(*spec, dir); !r) return fail(r.error().message, exit_failure);
  // specimen.json gets the full record (facts + index + provenance): replace the facts-only file.
  std::error_code ec;
  fs::remove(dir / "specimen.json", ec);
  if (auto r = write_text_file_atomic(dir / "specimen.json", j.dump(2) + "\n"); !r)
    return fail(r.error().message, exit_failure);
  const std::string resolved = fmt::format("# grainlab prepare: resolved configuration ({})\n# command: {}\n{}",
                                           version_string, command_line, cfg->resolved_toml());
  if (auto r = write_text_file_atomic(dir / "config.resolved.toml", resolved); !r)
    return fail(r.error().message, exit_failure);
  if (auto r = packing::write_text_packing(spec->world, dir / "packing.txt"); !r)
    return fail(r.error().message, exit_failure);

  if (o.json) {
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print("specimen '{}' ({} method, seed {}): {} spheres in {:.4g} x {:.4g} x {:.4g} mm\n", loaded->name,
               f.method, f.seed, f.spheres, f.box_lengths.x * 1e3, f.box_lengths.y * 1e3, f.box_lengths.z * 1e3);
    fmt::print("  e0 = {:.4f} (target {:.4f}, {:+.4f}{})\n", f.e0, f.e0_target, f.e0 - f.e0_target,
               f.e0_within_tolerance ? ", within tolerance" : ", NOT within tolerance");
    if (f.measurement_sphere_radius > 0)
      fmt::print("  e in a measurement sphere (radius {:.3f} mm, one d_max clear of the walls) = {:.4f}\n",
                 f.measurement_sphere_radius * 1e3, f.e_measurement_sphere);
    if (!f.limit_note.empty()) fmt::print("  {}\n", f.limit_note);
    fmt::print("  grading: d50 = {:.4f} mm (target {:.4f}), Cu = {:.3f} (target {:.3f}), d10 = {:.4f}, d60 = {:.4f}, "
               "size range {:.4f}-{:.4f} mm\n", f.realised.d50 * 1e3, f.target_d50 * 1e3, f.realised.cu, f.target_cu,
               f.realised.d10 * 1e3, f.realised.d60 * 1e3, f.realised.d_min * 1e3, f.realised.d_max * 1e3);
    fmt::print("  wall stress {:.1f} {:.1f} {:.1f} kPa; Love-Weber {:.1f} {:.1f} {:.1f} kPa\n", f.wall_stress.x / 1e3,
               f.wall_stress.y / 1e3, f.wall_stress.z / 1e3, f.love_weber_diagonal.x / 1e3,
               f.love_weber_diagonal.y / 1e3, f.love_weber_diagonal.z / 1e3);
    fmt::print("  Z = {:.3f}, without rattlers {:.3f} ({} rattlers); {:.2f} % of contacts sliding; unbalanced max/mean "
               "{:.2e}, mean/mean {:.2e}\n", f.coordination, f.coordination_no_rattlers, f.rattlers,
               100 * f.sliding_fraction, f.unbalanced_max_ratio, f.unbalanced_mean_ratio);
    fmt::print("  friction: test {:.3f}, preparation {:.4f}{}\n", f.mu_test, f.mu_prep,
               f.method == "study" ? fmt::format("; e_pre = {:.5f}", f.e_pre) : "");
    fmt::print("  {} preparations, {} steps (dt = {:.3g} s), {:.1f} s wall, {} threads\n", f.iterations.size(),
               f.steps, f.time_step, f.wall_seconds, f.threads);
    if (j["state"].contains("index_void_ratios")) {
      const auto& iv = j["state"]["index_void_ratios"];
      fmt::print("  index void ratios (DEM, {} spheres, {:.0f} kPa{}): e_min = {:.4f} ({}), e_max = {:.4f} ({}), "
                 "D_r = {:.3f}\n",
                 iv["inputs"]["spheres"].get<std::size_t>(), iv["inputs"]["stress_Pa"].get<double>() / 1e3,
                 iv["from_cache"].get<bool>() ? ", cached" : "", iv["e_min"].get<double>(),
                 iv["e_min_end"].get<std::string>(), iv["e_max"].get<double>(), iv["e_max_end"].get<std::string>(),
                 j["state"]["D_r"].get<double>());
    }
    if (j.contains("lab_index"))
      fmt::print("  D_r from the lab e_max/e_min: {:.3f}\n", j["lab_index"]["D_r"].get<double>());
    if (j.contains("rest_check")) {
      const auto& rc = j["rest_check"];
      fmt::print("  at rest? walls held still for {:g} inertial times ({} steps): p' {:.1f} -> {:.1f} kPa ({:+.2f} %), "
                 "{:.2f} % of contacts sliding at the end\n", rc["inertial_times"].get<double>(),
                 rc["steps"].get<std::uint64_t>(), rc["p_start_kPa"].get<double>(), rc["p_end_kPa"].get<double>(),
                 -100 * rc["relaxation"].get<double>(), 100 * rc["sliding_fraction_end"].get<double>());
    }
    fmt::print("results in {}\n", dir.string());
  }
  return f.e0_within_tolerance ? exit_ok : exit_failure;
}

}  // namespace

void add_prepare_command(CLI::App& app) {
  auto opts = std::make_shared<PrepareOptions>();
  auto* sub = app.add_subcommand("prepare", "Build a specimen at a target e0 and p0' from a TOML config and save it");
  sub->add_option("config", opts->config, "specimen configuration (TOML, see docs/specimens.md)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--set", opts->sets, "override a key: --set specimen.e0=0.66 (repeatable)");
  sub->add_flag("--json", opts->json, "print the facts as one JSON document");
  sub->add_option("-o", opts->out, "result folder (default runs/specimen-NAME, a new one if it exists)");
  sub->add_option("--cache", opts->cache,
                  "folder of cached index void ratios (default RESULT/cache); give one folder to reuse them across runs");
  register_command(app, sub, [opts] {
    std::string cl = "grainlab prepare " + opts->config;
    for (const auto& s : opts->sets) cl += " --set " + s;
    if (opts->json) cl += " --json";
    if (!opts->out.empty()) cl += " -o " + opts->out;
    return run_prepare(*opts, cl);
  });
}

}  // namespace grainlab::cli
