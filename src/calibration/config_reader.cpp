// parse_calibration: the calibration config (keys: docs/calibration.md §config).
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include <fmt/core.h>

#include "calibration/calibration.hpp"
#include "core/hash.hpp"
#include "io/provenance.hpp"
#include "labdata/history.hpp"
#include "labdata/lab_csv.hpp"
#include "labdata/table.hpp"
#include "schema/material.hpp"
#include "schema/stages.hpp"
#include "study/study.hpp"

namespace grainlab::calibration {
namespace fs = std::filesystem;
using config::Range;
using nlohmann::json;

std::vector<std::string> parameter_names(const dem::ContactLaw& law) {
  std::vector<std::string> n;
  for (const dem::LawKey& k : dem::contact_law_keys(dem::contact_law_name(law)))
    if (!k.text) n.emplace_back(k.name);
  return n;
}

std::string renamed_parameter(const std::string& old_name) {
  if (old_name == "k_n") return "kn_N_per_m";
  if (old_name == "k_s") return "ks_N_per_m";
  return {};
}

namespace {

// "unknown parameter 'x' (expected one of a, b)", or "... 'k_n' is now kn_N_per_m".
std::string unknown_parameter(const std::string& name, const dem::ContactLaw& law) {
  if (const std::string now = renamed_parameter(name); !now.empty())
    return fmt::format("parameter '{}' is now '{}' (the contact-law key, docs/calibration.md)", name, now);
  std::string list;
  for (const auto& n : parameter_names(law)) list += (list.empty() ? "" : ", ") + n;
  return fmt::format("unknown parameter '{}' (expected one of {}: the numeric keys of law '{}')", name, list,
                     dem::contact_law_name(law));
}

#define TRY_ASSIGN(var, expr)           \
  auto var##_r = (expr);                \
  if (!var##_r) return var##_r.error(); \
  auto var = *var##_r;

/// A key of a test table ("drained.shear.x") that falls back to the shared one ("shear.x").
std::string pick(const config::Config& c, const std::string& test, const std::string& table, const std::string& key) {
  const std::string own = test + "." + table + "." + key;
  return c.has(own) ? own : table + "." + key;
}

fs::path resolve(const fs::path& base, const std::string& p) {
  fs::path f = p;
  return f.is_relative() ? base / f : f;
}

// Keys of the calibration's [specimen] table before it was read by the specimen schema.
Expected<void> check_renamed_specimen_keys(const config::Config& c) {
  std::vector<schema::RenamedKey> renamed;
  for (const std::string t : {"specimen", "drained.specimen", "undrained.specimen"})
    for (const char* k : {"family", "d50_mm", "cu"}) renamed.push_back({t + "." + k, std::string("grading.") + k});
  return schema::check_renamed(c, renamed);
}

// A test's specimen: a packing or checkpoint file, or built from the [grading] table and the
// specimen recipe (schema/specimen.hpp) of [specimen], overridden key by key by
// [drained.specimen] / [undrained.specimen].
Expected<study::SpecimenSpec> read_specimen(config::Config& c, const std::string& test, const fs::path& base,
                                            const schema::GradingDef& grading, schema::SpecimenRecipe& recipe_out) {
  study::SpecimenSpec s;
  auto k = [&](const char* key) { return pick(c, test, "specimen", key); };
  TRY_ASSIGN(pack, c.optional_string(k("packing")));
  TRY_ASSIGN(ckpt, c.optional_string(k("checkpoint")));
  if (pack && ckpt) return make_error("{}: give specimen packing or checkpoint, not both", c.origin(k("checkpoint")));
  if (pack || ckpt) {
    s.source = pack ? study::SpecimenSource::Packing : study::SpecimenSource::Checkpoint;
    const std::string key = pack ? k("packing") : k("checkpoint");
    s.path = resolve(base, pack ? *pack : *ckpt);
    if (!fs::is_regular_file(s.path))
      return make_error("{}: {}: cannot read '{}' (expected a {} file)", c.origin(key), key, s.path.string(),
                        pack ? "text packing" : "World checkpoint");
  }
  TRY_ASSIGN(shared, schema::read_specimen_recipe(c, "specimen"));
  TRY_ASSIGN(recipe, schema::read_specimen_recipe(c, test + ".specimen", shared));
  // A D_r or ψ needs the grading's index void ratios or critical state line, which a study
  // computes and caches ([index], [csl]); a calibration does not.
  for (const char* key : {"relative_density", "state_parameter"})
    if (c.has(k(key)))
      return make_error("{}: {}: a calibration builds its specimens at an e0 (or by one growth); for a {} make the "
                        "specimen with grainlab prepare and give its packing.txt as specimen.packing",
                        c.origin(k(key)), k(key), key);
  if (recipe.boundary != dem::Boundary::Walls)
    return make_error("{}: {}: a calibration's specimens are in the wall box (its fixed fabric is a text packing)",
                      c.origin(k("boundary")), k("boundary"));
  study::apply_recipe(recipe, s);
  recipe_out = recipe;
  s.curve = grading.curve;
  s.grading = grading.summary();
  return s;
}

/// Friction of the base specimen's consolidation (fixed-fabric mode); < 0: the material's μ.
Expected<double> read_fabric_friction(config::Config& c, const std::string& test) {
  return c.number(pick(c, test, "specimen", "fabric_friction"), -1.0);
}

Expected<LabInput> read_lab(config::Config& c, const std::string& test, const fs::path& base, const StrainGrid& grid) {
  LabInput L;
  const std::string key = test + ".lab";
  if (!c.has(key)) return make_error("{}: missing key '{}' (the {} lab test: a history.csv, run folder, GDSLAB export or lab CSV)",
                                     c.source_name(), key, test);
  TRY_ASSIGN(file, c.string(key, ""));
  L.origin = c.origin(key);
  L.file = resolve(base, file);
  if (!fs::exists(L.file)) return make_error("{}: {}: cannot read '{}': no such file or folder", L.origin, key, L.file.string());
  labdata::InputOptions in;
  TRY_ASSIGN(mapping, c.optional_string(test + ".mapping"));
  if (mapping) {
    const fs::path mp = resolve(base, *mapping);
    auto m = labdata::read_mapping_file(mp);
    if (!m) return make_error("{}: {}.mapping: {}", c.origin(test + ".mapping"), test, m.error().message);
    in.map = *m;
    in.have_map = true;
  }
  TRY_ASSIGN(stage, c.integer(test + ".gds_stage", -1, Range::closed(-1, 1e6)));
  in.gds.stage = static_cast<int>(stage);
  auto run = labdata::read_test(L.file, in);
  if (!run) return make_error("{}: {}: {}", L.origin, key, run.error().message);
  L.curve = run->read.curve;
  L.warnings = run->read.warnings;
  L.format = run->read.format;
  const bool want_drained = test == "drained";
  if (L.curve.loading == (want_drained ? analysis::Loading::Undrained : analysis::Loading::Drained))
    return make_error("{}: {}: '{}' is a {} test, expected {}", L.origin, key, L.file.string(),
                      analysis::to_string(L.curve.loading), want_drained ? "a drained (CIDC) test" : "an undrained (CIUC) test");
  auto g = resample(L.curve, grid, fmt::format("{}: {}: '{}'", L.origin, key, L.file.string()));
  if (!g) return g.error();
  L.grid = *g;
  return L;
}

// The record of what defines a test's specimen (part of the DEM fingerprint): the file's content,
// or the recipe's and the grading's keys with the law the base specimen is consolidated with.
json spec_json(const study::SpecimenSpec& s, const schema::SpecimenRecipe& recipe, const schema::GradingDef& grading) {
  json j = {{"source", s.source == study::SpecimenSource::Build ? "build"
                       : s.source == study::SpecimenSource::Packing ? "packing" : "checkpoint"}};
  if (s.source != study::SpecimenSource::Build) {
    j["file"] = s.path.string();
    auto text = labdata::read_text(s.path);  // content, not just the name
    if (text) {
      StateHasher h;
      h.add_bytes(text->data(), text->size());
      j["file_hash"] = fmt::format("{:016x}", h.value());
    }
    return j;
  }
  j.update(schema::specimen_recipe_json(recipe));
  j["grading"] = schema::grading_json(grading);
  j["fabric_law"] = io::law_json(s.world.particle_law);  // the law the base specimen is consolidated with
  return j;
}

json curve_hash(const analysis::TestCurve& c) {
  StateHasher h;
  for (const auto* v : {&c.eps_a, &c.eps_v, &c.q, &c.p}) h.add(std::span<const double>(*v));
  return fmt::format("{:016x}", h.value());
}

}  // namespace

json CalibrationDef::dem_json() const {
  json j = {{"mode", mode == SpecimenMode::FixedFabric ? "fixed-fabric" : "rebuild"},
            {"law", io::law_json(dem::ContactLaw{law})},
            {"mu_wall", mu_wall}};
  for (const auto* t : {&drained, &undrained}) {
    if (!*t) continue;
    const auto& s = (*t)->spec;
    j[(*t)->name] = {{"specimen", spec_json(s.specimen, (*t)->recipe, grading)},
                     {"density", s.specimen.density},
                     {"damping", s.specimen.world.local_damping},
                     {"density_scale", s.specimen.world.density_scale},
                     {"time_step_safety", s.specimen.world.time_step_safety},
                     {"consolidation", schema::consolidation_json(s.consolidation)},
                     {"shear", schema::shear_json(s.shear)}};
  }
  return j;
}

json CalibrationDef::objective_json() const {
  json j = dem_json();
  j["grid"] = {{"start", grid.start}, {"end", grid.end}, {"points", grid.points}};
  j["weights"] = {{"drained_q", weights.drained_q}, {"drained_eps_v", weights.drained_eps_v},
                  {"undrained_q", weights.undrained_q}, {"undrained_path", weights.undrained_path}};
  for (const auto* t : {&drained, &undrained})
    if (*t) j[(*t)->name]["lab_curve"] = curve_hash((*t)->lab.curve);
  return j;
}

namespace {
std::string hash_hex(const json& j) {
  const std::string s = j.dump();
  StateHasher h;
  h.add_bytes(s.data(), s.size());
  return fmt::format("{:016x}", h.value());
}
}  // namespace

std::string CalibrationDef::fingerprint() const { return hash_hex(objective_json()); }
std::string CalibrationDef::dem_fingerprint() const { return hash_hex(dem_json()); }

Expected<std::map<std::string, double>> parse_assignments(std::string_view text, const dem::ContactLaw& law) {
  std::map<std::string, double> out;
  std::string s(text);
  std::stringstream ss(s);
  std::string item;
  const auto names = parameter_names(law);
  while (std::getline(ss, item, ',')) {
    item = labdata::trim(item);
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) return make_error("'{}': expected NAME=VALUE (e.g. mu=0.45,kn_N_per_m=3e7)", item);
    const std::string name = labdata::trim(item.substr(0, eq)), value = labdata::trim(item.substr(eq + 1));
    if (std::find(names.begin(), names.end(), name) == names.end())
      return make_error("'{}': {}", item, unknown_parameter(name, law));
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(v))
      return make_error("'{}': expected a number for {}, got '{}'", item, name, value);
    if (out.count(name)) return make_error("'{}': {} given twice", item, name);
    out[name] = v;
  }
  if (out.empty()) return make_error("no parameter values given (expected e.g. mu=0.45,kn_N_per_m=3e7,ks_N_per_m=1e7)");
  return out;
}

Expected<dem::ContactLaw> law_with(const dem::ContactLaw& base, const std::map<std::string, double>& v) {
  dem::LawParams p = dem::contact_law_params(base);
  const auto names = parameter_names(base);
  for (const auto& [name, value] : v) {
    // A numeric key the law declares but does not write (rolling resistance, off) is added.
    if (std::find(names.begin(), names.end(), name) == names.end()) return make_error("{}", unknown_parameter(name, base));
    auto it = p.find(name);
    if (it != p.end() && !std::holds_alternative<double>(it->second)) return make_error("{}", unknown_parameter(name, base));
    p[name] = value;
  }
  return dem::make_contact_law(dem::contact_law_name(base), p);
}

// [parameters.NAME]: the fitted parameters, each a numeric key of the sphere law with its bounds.
Expected<void> read_parameter_space(config::Config& c, const dem::ContactLaw& law, ParameterSpace& space) {
  const auto allowed = parameter_names(law);
  const auto law_keys = dem::contact_law_keys(dem::contact_law_name(law));
  for (const std::string& p : c.child_names("parameters", false)) {
    const std::string pp = "parameters." + p;
    if (std::find(allowed.begin(), allowed.end(), p) == allowed.end()) {
      std::string where = c.origin(pp + ".lo");
      for (const std::string& k : c.unknown_keys())
        if (k.rfind(pp + ".", 0) == 0 || k == pp) { where = c.origin(k); break; }
      return make_error("{}: {}: {}", where, pp, unknown_parameter(p, law));
    }
    if (!c.has(pp + ".lo") || !c.has(pp + ".hi"))
      return make_error("{}: {}: expected both lo and hi (the bounds)", c.origin(c.has(pp + ".lo") ? pp + ".lo" : pp + ".hi"), pp);
    ParameterDef d;
    d.name = p;
    d.origin = c.origin(pp + ".lo");
    TRY_ASSIGN(lo, c.number(pp + ".lo", 0.0));
    TRY_ASSIGN(hi, c.number(pp + ".hi", 1.0));
    TRY_ASSIGN(lg, c.boolean(pp + ".log", false));
    TRY_ASSIGN(st, c.optional_number(pp + ".start"));
    d.lo = lo;
    d.hi = hi;
    d.log = lg;
    d.start = st;
    if (!(lo < hi))
      return make_error("{}: {}: expected lo < hi, got lo = {} >= hi = {} (bounds inverted or empty)", c.origin(pp + ".hi"),
                        pp, lo, hi);
    if (lg && !(lo > 0))
      return make_error("{}: {}: log = true needs lo > 0, got lo = {}", c.origin(pp + ".lo"), pp, lo);
    // Both bounds inside the key's range in the registry (a stiffness > 0 N/m, a friction
    // ≥ 0, a damping ratio in [0, 1)): an optimiser must never be sent where the law refuses.
    const auto key = std::find_if(law_keys.begin(), law_keys.end(), [&](const dem::LawKey& k) { return k.name == p; });
    for (const auto& [end, x] : {std::pair{"lo", lo}, std::pair{"hi", hi}}) {
      const bool below = key->lo_open ? !(x > key->lo) : !(x >= key->lo);
      const bool above = key->hi_open ? !(x < key->hi) : !(x <= key->hi);
      if (below || above)
        return make_error("{}: {}.{}: expected a value in {}{:g}, {:g}{} ({}), got {:g}", c.origin(pp + "." + end), pp, end,
                          key->lo_open ? "(" : "[", key->lo, key->hi, key->hi_open ? ")" : "]", key->meaning, x);
    }
    if (st && !(*st >= lo && *st <= hi))
      return make_error("{}: {}.start: expected a value in [{}, {}], got {}", c.origin(pp + ".start"), pp, lo, hi, *st);
    space.params.push_back(d);
  }
  if (auto r = space.validate(); !r) return make_error("{}: {}", c.source_name(), r.error().message);

  return {};
}

// [optimiser]: the algorithm and its stopping rules.
Expected<void> read_optimiser(config::Config& c, OptimiserDef& opt) {
  TRY_ASSIGN(alg, c.choice("optimiser.algorithm", "bobyqa", algorithm_names()));
  opt.algorithm = parse_algorithm(alg).value();
  TRY_ASSIGN(me, c.integer("optimiser.max_evaluations", 40, Range::closed(1, 100000)));
  opt.max_evaluations = static_cast<int>(me);
  TRY_ASSIGN(xt, c.number("optimiser.xtol", opt.xtol, Range::non_negative()));
  opt.xtol = xt;
  TRY_ASSIGN(fa, c.number("optimiser.ftol_abs", 0.0, Range::non_negative()));
  opt.ftol_abs = fa;
  TRY_ASSIGN(fr, c.number("optimiser.ftol_rel", 0.0, Range::non_negative()));
  opt.ftol_rel = fr;
  TRY_ASSIGN(is, c.number("optimiser.initial_step", opt.initial_step, Range::open_closed(0, 0.5)));
  opt.initial_step = is;
  TRY_ASSIGN(ig, c.integer("optimiser.initial_grid", 0, Range::closed(0, 50)));
  opt.initial_grid = static_cast<int>(ig);
  TRY_ASSIGN(sv, c.number("optimiser.stop_value", -1.0));
  opt.stop_value = sv;

  return {};
}

// [drained] / [undrained]: the lab curve on the strain grid, the specimen (the material's laws,
// optionally another friction for its fabric), the shear (its p0' by default the lab's) and the
// shared consolidation.
Expected<TestSetup> read_test(config::Config& c, const std::string& test, const fs::path& base,
                              const schema::MaterialDef& material, const schema::GradingDef& grading,
                              const triaxial::ConsolidationDef& cons, const StrainGrid& grid) {
  TestSetup t;
  t.name = test;
  TRY_ASSIGN(lab, read_lab(c, test, base, grid));
  t.lab = std::move(lab);
  TRY_ASSIGN(spec, read_specimen(c, test, base, grading, t.recipe));
  t.spec.specimen = spec;
  t.spec.specimen.density = material.density_kg_per_m3;
  schema::apply_material(material, t.spec.specimen.world);
  TRY_ASSIGN(ff, read_fabric_friction(c, test));
  if (ff >= 0) t.spec.specimen.world.particle_law = dem::with_friction(material.particle_law, ff);
  t.spec.specimen.world.threads = 1;
  triaxial::ShearDef sd;
  sd.strain_rate = 1.0;
  sd.output_interval = 1e-3;
  const double lab_p0 = t.lab.curve.initial_p();
  sd.p0 = lab_p0;  // the lab curve's p'0 by default
  sd.final_strain = grid.end;
  // [shear] shared by both tests, then the test's own [drained.shear] key by key.
  TRY_ASSIGN(shared, schema::read_shear(c, "shear", sd));
  TRY_ASSIGN(shear, schema::read_shear(c, test + ".shear", shared));
  t.spec.shear = shear;
  if (!(shear.strain_rate > 0) && !(shear.inertial_number > 0))
    return make_error("{}: shear needs strain_rate_per_s > 0 or inertial_number > 0",
                      c.origin(pick(c, test, "shear", "strain_rate_per_s")));
  if (!c.has(pick(c, test, "shear", "final_strain")))  // default: a little past the grid's end
    t.spec.shear.final_strain = grid.end + 2 * t.spec.shear.output_interval;
  t.spec.shear.drainage = test == "drained" ? triaxial::Drainage::Drained : triaxial::Drainage::Undrained;
  if (t.spec.shear.final_strain < grid.end)
    return make_error("{}: shear.final_strain = {} of the {} test is shorter than the strain grid (misfit.eps_end = {})",
                      c.origin(pick(c, test, "shear", "final_strain")), t.spec.shear.final_strain, test, grid.end);
  t.spec.consolidation = cons;
  t.spec.consolidation.p0 = t.spec.shear.p0;
  t.spec.name = test;
  t.spec.index = test == "drained" ? 1 : 2;
  t.spec.snapshot_strains = {};
  t.spec.checkpoint_every_s = 120;
  t.spec.threads = 1;
  if (std::abs(lab_p0 - t.spec.shear.p0) > 0.05 * t.spec.shear.p0)
    t.lab.warnings.push_back(fmt::format("the lab p'0 ({:.1f} kPa) differs from the DEM p0' ({:.1f} kPa) by more than 5 %",
                                         lab_p0 / 1e3, t.spec.shear.p0 / 1e3));
  return t;
}

Expected<CalibrationDef> parse_calibration(config::Config& c, const fs::path& base) {
  CalibrationDef def;
  TRY_ASSIGN(name, c.string("calibration.name", "calibration"));
  def.name = name;
  TRY_ASSIGN(mode, c.choice("calibration.specimen_mode", "fixed-fabric", {"fixed-fabric", "rebuild"}));
  def.mode = mode == "rebuild" ? SpecimenMode::Rebuild : SpecimenMode::FixedFabric;
  TRY_ASSIGN(par, c.boolean("calibration.parallel", true));
  def.parallel = par;

  // Strain grid and weights first: the lab curves are checked against them.
  TRY_ASSIGN(g0, c.number("misfit.eps_start", 0.0, Range::closed_open(0, 0.9)));
  TRY_ASSIGN(g1, c.number("misfit.eps_end", 0.05, Range::open_closed(0, 0.9)));
  TRY_ASSIGN(gn, c.integer("misfit.points", 51, Range::closed(2, 100000)));
  def.grid = {g0, g1, static_cast<int>(gn)};
  if (auto r = def.grid.validate(); !r) return make_error("{}: {}", c.origin("misfit.eps_end"), r.error().message);
  TRY_ASSIGN(wdq, c.number("misfit.weights.drained_q", 1.0, Range::non_negative()));
  TRY_ASSIGN(wdv, c.number("misfit.weights.drained_eps_v", 1.0, Range::non_negative()));
  TRY_ASSIGN(wuq, c.number("misfit.weights.undrained_q", 1.0, Range::non_negative()));
  TRY_ASSIGN(wup, c.number("misfit.weights.undrained_path", 1.0, Range::non_negative()));
  def.weights = {wdq, wdv, wuq, wup};
  if (auto r = def.weights.validate(); !r) return make_error("{}: {}", c.source_name(), r.error().message);

  // Material (the values that are not fitted; the study's by default).
  TRY_ASSIGN(material, schema::read_material(c, "material"));
  def.law = material.particle_law;
  def.mu_wall = material.mu_wall;

  if (auto r = read_parameter_space(c, def.law, def.space); !r) return r.error();

  if (auto r = read_optimiser(c, def.optimiser); !r) return r.error();

  // Grading (of both tests' built specimens).
  if (auto r = check_renamed_specimen_keys(c); !r) return r.error();
  TRY_ASSIGN(grading, schema::read_grading(c, "grading", base));
  def.grading = grading;

  // Consolidation (shared).
  triaxial::ConsolidationDef cons_defaults;
  cons_defaults.max_steps = 5'000'000;
  TRY_ASSIGN(cons, schema::read_consolidation(c, "consolidation", cons_defaults));

  // The two tests: lab curve, specimen, shear.
  for (const std::string test : {"drained", "undrained"}) {
    const bool present = c.has(test + ".lab") || !c.child_names(test, false).empty();
    if (!present) continue;
    TRY_ASSIGN(t, read_test(c, test, base, material, grading, cons, def.grid));
    (test == "drained" ? def.drained : def.undrained) = std::move(t);
  }
  if (!def.drained && !def.undrained)
    return make_error("{}: no lab test: give [drained] lab = FILE and/or [undrained] lab = FILE", c.source_name());
  if (auto r = check_lab_curves(def.drained ? &def.drained->lab.grid : nullptr,
                                def.undrained ? &def.undrained->lab.grid : nullptr, def.weights,
                                def.drained ? def.drained->lab.file.string() : "",
                                def.undrained ? def.undrained->lab.file.string() : "");
      !r)
    return r.error();
  if (auto r = c.check_unknown(); !r) return r.error();
  def.resolved_toml = c.resolved_toml();
  return def;
}

#undef TRY_ASSIGN

}  // namespace grainlab::calibration
