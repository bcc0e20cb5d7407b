#include "study/study.hpp"

#include "report/report.hpp"
#include "study/distributed.hpp"
#include "study/work_pool.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <fmt/core.h>

#include "analysis/fit.hpp"
#include "analysis/results_json.hpp"
#include "core/hash.hpp"
#include "core/output_dir.hpp"
#include "packing/text_packing.hpp"
#include "schema/grading.hpp"
#include "schema/material.hpp"
#include "schema/outputs.hpp"
#include "schema/specimen.hpp"
#include "schema/stages.hpp"

namespace grainlab::study {
namespace fs = std::filesystem;
using nlohmann::json;

std::string default_study_toml(Fidelity f, Builtin b) {
  // The paper's Table 2 (SPEC §11): p0' = 400 kPa, μ = 0.453, k_n = 3e7, k_s = 1e7 N/m, local
  // damping 0.628, glass (2500 kg/m³), d50 = 0.9 mm, log-linear gradings. The quick fidelity
  // keeps every test, its Cu, loading and p0', with fewer spheres and a faster (still
  // quasi-static-checked) strain rate; docs/triaxial.md gives the reasons and the evidence.
  const bool quick = f == Fidelity::Quick;
  const bool at_dr = b == Builtin::Table2;
  const char* fid = quick ? "quick" : "paper";
  std::string s = fmt::format(R"(# grainlab built-in study '{4}': the paper's Table 2 at "{0}" fidelity.
{5}
[study]
name = "{4}-{0}"
fidelity = "{0}"
jobs = 0

[materials.glass]
density_kg_per_m3 = 2500.0
kn_N_per_m = 3.0e7
ks_N_per_m = 1.0e7
mu = 0.453
mu_wall = 0.0
damping = 0.628

[gradings.cu1_1]
cu = 1.1
d50_mm = 0.9
[gradings.cu1_4]
cu = 1.4
d50_mm = 0.9
[gradings.cu2_5]
cu = 2.5
d50_mm = 0.9
[gradings.cu5]
# The DEM Cu = 5 curve (examples/specimens/cu_5_dem.csv, docs/specimens.md §2): log-linear
# Cu = 5 up to 60 % passing, the coarse 40 % compressed into 1.2418-2.0 mm (d_max = 2 mm).
d_mm = [0.18, 0.2484, 0.4728, 0.9, 1.2418, 2.0]
passing_percent = [0, 10, 30, 50, 60, 100]
{6}
[consolidation]
stress_tolerance = 0.005
unbalanced_tolerance = {1}

[shear]
p0_kPa = 400.0
final_strain = 0.20
strain_rate_per_s = {2}
output_interval = {3}

[outputs]
snapshots = [0.0, 0.05, 0.10, 0.20]
contact_network = false
checkpoint_every_s = 60.0
)",
                              fid, quick ? "5e-3" : "1e-3", quick ? "2.0" : "0.5", quick ? "0.002" : "0.001",
                              at_dr ? "table2" : "table2-e0",
                              at_dr ? "# Every specimen at D_r = 0.42, the glass balls' relative density (the study's section 3.4),\n"
                                      "# against its own grading's numerical index void ratios (e_min frictionless, e_max with\n"
                                      "# mu = 1, at the specimen's own sphere count; docs/specimens.md §4 and §8). Table 2's literal\n"
                                      "# e0 are the built-in study 'table2-e0' (grainlab study --builtin table2-e0)."
                                    : "# Table 2's literal e0: the glass balls' lab values (its Table 1). For these spheres they give\n"
                                      "# strongly dilative fabrics (q_s of tens of MPa) and test 2's is denser than the frictionless\n"
                                      "# limit of its box (docs/specimens.md §3, docs/triaxial.md §6): the default study 'table2'\n"
                                      "# prepares every grading at the study's D_r = 0.42 instead.",
                              at_dr ? "\n[index]\n# Index void ratios of every specimen's grading at its own sphere count (cached in\n"
                                      "# <study>/cache; --cache DIR shares them between studies).\ncompute = true\nstress_kPa = 400.0\n"
                                      "compaction_stress_kPa = 400.0\nmu_high = 1.0\n" +
                                          std::string(quick ? "# Each compaction runs to equilibrium (or its settle rule; at most 5e6 servo steps per\n"
                                                              "# phase): a cap of 3e5 left them moving, its D_r off by up to 0.65 (docs/specimens.md §4).\n"
                                                              "# The quick sizes' records ship in the index library (data/index-library): read, not\n"
                                                              "# computed (15 min of one core per grading).\nmax_steps = 5000000\n"
                                                            : "max_steps = 5000000\n")
                                    : std::string());
  struct Row {
    int index;
    const char* grading;
    std::size_t paper_spheres, quick_spheres;
    double box_mm;
    double e0;
    const char* loading;
    double prep_friction;  // literal e0, quick: μ during radius growth (denser for the wider gradings)
    double quick_mass_scaling_mm;
  };
  // Literal e0, paper: the friction-adjusted preparation to Table 2's e0 in Table 2's box
  // (docs/specimens.md). Literal e0, quick: a few hundred spheres cannot reach those e0 in a wall
  // box (the walls loosen a small specimen: 400 Cu = 1.1 spheres compacted frictionless end at
  // e = 0.77), so the quick specimens are one radius growth with the preparation friction that
  // the paper-size specimen needs (same protocol, hence the same kind of fabric) and their e0 is
  // what it is (reported beside Table 2's). Measured at paper size (docs/performance.md): test 1
  // μ_prep = 0.0157; test 2 out of reach even at 0 (the densest is used); test 4: 0.05, whose
  // growth passes e0 and is arrested there (docs/specimens.md §3); test 3: 0.0197 measured, 0.02
  // kept; test 5 not measured: 0 is a guess.
  // At D_r = 0.42 (the default) every specimen is friction-adjusted to the e0 of that D_r; tests
  // 1 and 2 (both Cu = 1.1) share one specimen definition, as they then ask for the same state.
  // Quick sizes at D_r: Cu 1.1 and 1.4 meet the size rule (packing::SizeRule: box ≥ 5 d_max and
  // ≥ 10 d50: ≈ 1100 and 1300 spheres); Cu 2.5 and 5 would need ≈ 6000 and 21 000 spheres, far
  // out of a quick study on 2 cores (their compaction runs at ≈ 1e6 particle-steps/s), so they
  // keep the earlier quick sizes below it and every summary says so (docs/specimens.md §8).
  const Row rows[] = {{1, "cu1_1", 2429, at_dr ? 1100u : 500u, 12, 0.691, "CIDC", 0.0157, 0.0},
                      {2, "cu1_1", 2429, at_dr ? 1100u : 500u, 12, 0.660, "CIUC", 0.0, 0.0},
                      {3, "cu1_4", 10364, at_dr ? 1300u : 600u, 20, 0.635, "CIUC", 0.02, 0.0},
                      {4, "cu2_5", 18122, 800, 16, 0.539, "CIUC", 0.05, 0.5},
                      {5, "cu5", 16417, 1000, 10, 0.443, "CIUC", 0.0, 0.5}};
  for (const Row& r : rows) {
    const std::size_t n = quick ? r.quick_spheres : r.paper_spheres;
    const int spec = at_dr && r.index == 2 ? 1 : r.index;
    if (!(at_dr && r.index == 2)) {
      s += fmt::format("\n[specimens.s{}]\ngrading = \"{}\"\nmaterial = \"glass\"\nspheres = {}\nseed = {}\n", spec,
                       r.grading, n, spec);
      if (at_dr) {
        s += "method = \"friction\"\nrelative_density = 0.42\n# looser states than the test friction makes: "
             "mu_prep up to 1 (as e_max)\nprep_friction_max = 1.0\n";
        if (!quick) s += fmt::format("box_mm = {}\n", r.box_mm);
      } else {
        s += fmt::format("e0 = {}\n", r.e0);
        if (quick) s += fmt::format("method = \"growth\"\nprep_friction = {}\n", r.prep_friction);
        else s += fmt::format("method = \"friction\"\nbox_mm = {}\n", r.box_mm);
      }
      if (quick && r.quick_mass_scaling_mm > 0) s += fmt::format("mass_scaling_d_mm = {}\n", r.quick_mass_scaling_mm);
    }
    s += fmt::format("\n[tests.test{0}]\nindex = {0}\nspecimen = \"s{2}\"\nloading = \"{1}\"\n", r.index, r.loading, spec);
    // Drained at 1 /s, not the quick [shear] 2 /s: with three seeds at each rate, 2 /s made
    // test 1 stiffer (q +15 % at 2-5 %) and less contractive (eps_v at 20 %: 0.02 against
    // 0.38 %), every seed apart, i.e. not quasi-static (docs/triaxial.md §6f, "Seed means").
    if (quick && std::string_view(r.loading) == "CIDC")
      s += "# drained: 2 /s is not quasi-static for it (docs/triaxial.md §6f, seed means)\nstrain_rate_per_s = 1.0\n";
  }
  return s;
}

namespace {

#define TRY_ASSIGN(var, expr)                 \
  auto var##_r = (expr);                      \
  if (!var##_r) return var##_r.error();       \
  auto var = *var##_r;

// The origin of a [shear]-style key of test `tp`: its own table if it sets it, else [shear], else
// the file (a default).
std::string shear_key_origin(const config::Config& c, const std::string& tp, const std::string& key) {
  if (c.has(tp + key)) return c.origin(tp + key) + ": " + tp + key;
  if (c.has("shear." + key)) return c.origin("shear." + key) + ": shear." + key;
  return c.source_name() + ": " + key + " (default)";
}

// What a test's shear settings must satisfy, checked before any specimen is built (a mistake
// here would otherwise surface only after minutes of preparation).
Expected<void> check_shear_before_build(const config::Config& c, const std::string& tp, const triaxial::ShearDef& d) {
  if (d.output_interval > d.final_strain)
    return make_error("{} = {} is above the final strain {} ({}): expected at most final_strain",
                      shear_key_origin(c, tp, "output_interval"), d.output_interval, d.final_strain,
                      shear_key_origin(c, tp, "final_strain"));
  if (!(d.strain_rate > 0) && !(d.inertial_number > 0))
    return make_error("{}: the test has no loading rate: expected strain_rate_per_s > 0 or inertial_number > 0",
                      shear_key_origin(c, tp, c.has(tp + "inertial_number") || c.has("shear.inertial_number")
                                                  ? "inertial_number"
                                                  : "strain_rate_per_s"));
  return {};
}

// The stiffness number κ = k_n / (p0' d50) of a linear contact (the ratio of the contact stiffness
// to the stress times a grain size): the mean overlap is about 1/κ of a diameter. Below 100 the
// spheres would overlap by percents of their size and the contact law no longer describes rigid
// grains; such a k_n (or p0') is a slip of units, refused before anything runs. The study's glass
// balls have κ ≈ 8e4 at 400 kPa.
constexpr double kMinStiffnessNumber = 100.0;
// The stiffness number κ = d50/δ: a diameter over the overlap of a contact carrying p0'·d50²
// (two d50 spheres, R* = d50/4). The linear law: δ = p0'·d50²/k_n, κ = k_n/(p0'·d50).
Expected<void> check_stiffness_number(const config::Config& c, const std::string& key, const schema::MaterialDef& m,
                                      double p0, const SpecimenSpec& s) {
  if (s.source != SpecimenSource::Build || !(s.grading.d50_m > 0)) return {};  // d50 known only once loaded
  const double d = s.grading.d50_m;
  const double kappa = d / m.overlap_at_force(p0 * d * d, 0.25 * d);
  if (kappa >= kMinStiffnessNumber) return {};
  const dem::LawParams params = dem::contact_law_params(m.particle_law);
  const auto it = params.find(key.substr(key.rfind('.') + 1));
  const double value = it != params.end() && std::holds_alternative<double>(it->second) ? std::get<double>(it->second) : 0.0;
  const bool linear = dem::contact_law_name(m.particle_law) == "linear";
  return make_error("{}: {} = {:.3g} against p0' = {:.4g} kPa and d50 = {:.3g} mm gives a stiffness number "
                    "{} = {:.3g}: expected at least {} (overlaps below 1 % of a diameter; the study's glass has "
                    "about 8e4): check the units of the stiffness and p0'",
                    c.origin(key), key, value, p0 / 1e3, d * 1e3, linear ? "k_n/(p0' d50)" : "d50/overlap at p0'",
                    kappa, kMinStiffnessNumber);
}

// What decides a test's results, as asked: its own tables of the resolved configuration
// (defaults included) — the test, its specimen, grading and material — and the study-wide ones
// it reads, less what only labels or paces a run (the test's index, the checkpoint interval).
// A specimen or grading read from a file is recorded by the file's content.
json test_request(const json& resolved, const TestSpec& t) {
  auto table = [&](const char* group, const std::string& name) {
    return resolved.contains(group) && resolved[group].contains(name) ? resolved[group][name] : json::object();
  };
  auto top = [&](const char* name) { return resolved.contains(name) ? resolved[name] : json::object(); };
  json test = table("tests", t.name);
  test.erase("index");
  json outputs = top("outputs");
  outputs.erase("checkpoint_every_s");
  json r = {{"schema", "grainlab.request/1"},
            {"test", test},
            {"specimen", table("specimens", t.origin.specimen)},
            {"material", table("materials", t.origin.material)},
            {"consolidation", top("consolidation")},
            {"shear", top("shear")},
            {"outputs", outputs},
            {"index", top("index")},
            {"csl", top("csl")}};
  const SpecimenSpec& s = t.specimen;
  if (s.source == SpecimenSource::Build) r["grading"] = table("gradings", t.origin.grading);
  if (s.curve) r["grading_curve"] = {{"d_m", s.curve->diameters()}, {"passing", s.curve->passing()}};
  if (s.source != SpecimenSource::Build) {
    // The file's bytes (FNV-1a 64), not its path: a folder reused with another file is refused.
    std::ifstream in(s.path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    StateHasher h;
    h.add_bytes(bytes.data(), bytes.size());
    r["specimen_file_fnv64"] = fmt::format("{:016x}", h.value());
    r["specimen"].erase(s.source == SpecimenSource::Checkpoint ? "checkpoint" : "packing");
  }
  return r;
}

}  // namespace

Expected<IndexSettings> read_index_keys(config::Config& c) {
  using config::Range;
  IndexSettings d;
  TRY_ASSIGN(compute, c.boolean("index.compute", d.compute));
  d.compute = compute;
  TRY_ASSIGN(n, c.integer("index.spheres", 0, Range::closed(0, 5e7)));
  if (n > 0 && n < 10) return make_error("{}: index.spheres: expected 0 (the specimen's own) or at least 10, got {}", c.origin("index.spheres"), n);
  d.spheres = static_cast<std::size_t>(n);
  TRY_ASSIGN(st, c.number("index.stress_kPa", d.stress / 1e3, Range::positive()));
  d.stress = st * 1e3;
  TRY_ASSIGN(cs, c.number("index.compaction_stress_kPa", d.compaction_stress / 1e3, Range::positive()));
  d.compaction_stress = cs * 1e3;
  TRY_ASSIGN(mh, c.number("index.mu_high", d.mu_high, Range::positive()));
  d.mu_high = mh;
  TRY_ASSIGN(sw, c.number("index.settle_inertial_times", d.settle_inertial_times, Range::positive()));
  d.settle_inertial_times = sw;
  TRY_ASSIGN(se, c.number("index.settle_e_change", d.settle_e_change, Range::positive()));
  d.settle_e_change = se;
  TRY_ASSIGN(gi, c.number("index.growth_inertial_number", d.growth_inertial_number, Range::non_negative()));
  d.growth_inertial_number = gi;
  TRY_ASSIGN(seed, c.integer("index.seed", static_cast<std::int64_t>(d.seed), Range::closed(0, 9e15)));
  d.seed = static_cast<std::uint64_t>(seed);
  TRY_ASSIGN(ms, c.integer("index.max_steps", static_cast<std::int64_t>(d.max_steps), Range::closed(1000, 1e11)));
  d.max_steps = static_cast<std::uint64_t>(ms);
  TRY_ASSIGN(msd, c.number("index.mass_scaling_d_mm", d.mass_scaling_d_m * 1e3, Range::non_negative()));
  d.mass_scaling_d_m = msd * 1e-3;
  return d;
}

Expected<CslSettings> read_csl_keys(config::Config& c) {
  using config::Range;
  CslSettings d;
  const bool present = c.has("csl");
  TRY_ASSIGN(compute, c.boolean("csl.compute", present));
  d.compute = compute;
  std::vector<double> p0_kpa;
  for (double p : d.p0) p0_kpa.push_back(p / 1e3);
  TRY_ASSIGN(p0, c.numbers("csl.p0_kPa", p0_kpa, Range::positive()));
  if (p0.size() < 2)
    return make_error("{}: csl.p0_kPa: expected at least 2 stresses (a line needs 2 levels; 4 or more fit its "
                      "curvature), got {}", c.origin("csl.p0_kPa"), p0.size());
  d.p0.clear();
  for (double p : p0) d.p0.push_back(p * 1e3);
  TRY_ASSIGN(e0, c.optional_number("csl.e0", Range::open(0, 3)));
  TRY_ASSIGN(d_r, c.optional_number("csl.relative_density", Range::closed(0, 1)));
  if (e0 && d_r) return make_error("{}: csl: give e0 or relative_density, not both", c.origin("csl.e0"));
  if (e0) d.initial = {StateKind::VoidRatio, *e0};
  if (d_r) d.initial = {StateKind::RelativeDensity, *d_r};
  TRY_ASSIGN(fs_, c.number("csl.final_strain", d.final_strain, Range::open(0, 0.9)));
  d.final_strain = fs_;
  TRY_ASSIGN(rate, c.number("csl.strain_rate_per_s", 0.0, Range::non_negative()));
  d.strain_rate = rate;
  TRY_ASSIGN(oi, c.number("csl.output_interval", 0.0, Range::closed_open(0, 0.9)));
  d.output_interval = oi;
  return d;
}

namespace {

// Where a specimen comes from: built (the default), a World checkpoint or a text packing. A path is
// relative to the study file, as grading files are (a built-in or generated config has no folder:
// then relative to the working directory), and is checked here, so that a misspelt path stops the
// study before its first test runs, not when this one starts.
Expected<void> read_specimen_source(config::Config& c, const std::string& sp, const std::string& sname,
                                    SpecimenSpec& s) {
  using config::Range;
  s.source = SpecimenSource::Build;
  TRY_ASSIGN(ckpt_path, c.optional_string(sp + "checkpoint"));
  TRY_ASSIGN(pack_path, c.optional_string(sp + "packing"));
  if (ckpt_path && pack_path)
    return make_error("{}: specimen '{}': give checkpoint or packing, not both", c.source_name(), sname);
  if (ckpt_path || pack_path) {
    s.source = ckpt_path ? SpecimenSource::Checkpoint : SpecimenSource::Packing;
    const std::string key = sp + (ckpt_path ? "checkpoint" : "packing");
    s.path = ckpt_path ? *ckpt_path : *pack_path;
    if (s.path.is_relative()) s.path = fs::path(c.source_name()).parent_path() / s.path;
    if (!fs::is_regular_file(s.path))
      return make_error("{}: {}: cannot read '{}' (expected a {})", c.origin(key), key, s.path.string(),
                        ckpt_path ? "World checkpoint, e.g. a run's specimen.ckpt" : "text packing 'x y z r'");
    if (pack_path) {
      // An imported packing is checked now (overlaps, spheres outside the box, too few), not
      // when its test starts; packing_max_overlap raises the bound as an explicit choice.
      TRY_ASSIGN(pmo, c.number(sp + "packing_max_overlap", 0.05, Range::open_closed(0, 2)));
      s.packing_max_overlap = pmo;
      packing::PackingChecks checks;
      checks.max_overlap = pmo;
      if (auto read = packing::read_text_packing(s.path, checks); !read)
        return make_error("{}: {}: {}", c.origin(key), key, read.error().message);
    }
  }
  return {};
}

// How a built specimen is made: to a target state — e0, or D_r against the grading's own index
// void ratios, or ψ against its critical state line (study/specimen_state.hpp) — by
// packing::prepare_specimen (friction-adjusted by default, or the study's method); or one radius
// growth with a given friction (e0 is what it is; a given e0 is only reported).
Expected<void> read_specimen_preparation(config::Config& c, const std::string& sp, const std::string& sname,
                                         const StudyDef& def, SpecimenSpec& s) {
  TRY_ASSIGN(recipe, schema::read_specimen_recipe(c, "specimens." + sname));
  if (recipe.state_parameter && !def.csl.compute)
    return make_error("{}: specimen '{}': state_parameter needs the grading's critical state line: add a [csl] "
                      "table (docs/specimens.md §8)", c.origin(sp + "state_parameter"), sname);
  apply_recipe(recipe, s);
  return {};
}

// The names a study file defines, and those its tests use (a table no test uses is skipped with
// a note).
struct StudyTables {
  std::vector<std::string> materials, gradings, specimens;
  std::vector<std::string> used_gradings, used_materials, used_specimens;
};

// A test's specimen table: its source, its grading and material tables, its state and how it is
// made; the material's laws go into the specimen's World definition.
Expected<void> read_specimen(config::Config& c, const std::string& sname, const std::string& fidelity,
                             const StudyDef& def, StudyTables& tabs, TestSpec& spec) {
  using config::Range;
  const auto& gradings = tabs.gradings;
  const auto& materials = tabs.materials;
  const std::string sp = "specimens." + sname + ".";
  SpecimenSpec& s = spec.specimen;
  if (auto r = read_specimen_source(c, sp, sname, s); !r) return r.error();
  if (s.source != SpecimenSource::Build && !c.has(sp + "grading")) c.mark_used(sp + "grading");
  if (s.source == SpecimenSource::Build && !c.has(sp + "grading")) return make_error("{}: specimen '{}' needs 'grading'", c.source_name(), sname);
  if (!c.has(sp + "material")) return make_error("{}: specimen '{}' needs 'material'", c.source_name(), sname);
  TRY_ASSIGN(gname, c.string(sp + "grading", ""));
  TRY_ASSIGN(mname, c.string(sp + "material", ""));
  if (s.source == SpecimenSource::Build && std::find(gradings.begin(), gradings.end(), gname) == gradings.end())
    return make_error("{}: {}grading: no [gradings.{}] table", c.origin(sp + "grading"), sp, gname);
  if (std::find(materials.begin(), materials.end(), mname) == materials.end())
    return make_error("{}: {}material: no [materials.{}] table", c.origin(sp + "material"), sp, mname);
  if (auto r = read_specimen_preparation(c, sp, sname, def, s); !r) return r.error();
  if (s.source == SpecimenSource::Build || c.has("gradings." + gname)) {
    // Relative to the study file (a built-in or generated config has no folder: then relative
    // to the working directory).
    TRY_ASSIGN(grading, schema::read_grading(c, "gradings." + gname, fs::path(c.source_name()).parent_path()));
    s.curve = grading.curve;
    s.grading = grading.summary();  // a tabulated curve's own d50 and Cu (cost estimate, reports)
  }
  const std::string mp = "materials." + mname + ".";
  TRY_ASSIGN(material, schema::read_material(c, "materials." + mname));
  s.density = material.density_kg_per_m3;
  {
    // The law's stiffness key (its first: kn_N_per_m, youngs_modulus_Pa) names the error.
    const auto keys = dem::contact_law_keys(dem::contact_law_name(material.particle_law));
    if (auto r = check_stiffness_number(c, mp + (keys.empty() ? "law" : keys.front().name), material, spec.shear.p0, s); !r)
      return r.error();
  }
  schema::apply_material(material, s.world);
  s.world.threads = 1;
  // The boundary (dem::Boundary): the wall box, or a periodic cell of the same initial shape.
  // A checkpoint carries its own.
  if (s.source == SpecimenSource::Checkpoint && c.has(sp + "boundary"))
    return make_error("{}: {}boundary: a checkpoint specimen keeps the boundary it was made with", c.origin(sp + "boundary"), sp);
  spec.origin = {def.name, fidelity, sname, gname, mname, {}, {}, {}, {}};
  tabs.used_gradings.push_back(gname);
  tabs.used_materials.push_back(mname);
  tabs.used_specimens.push_back(sname);
  return {};
}

}  // namespace

Expected<StudyDef> parse_study(config::Config& c) {
  using config::Range;
  StudyDef def;
  // A [sweep] becomes tests and tables first; the readers below then check every value.
  TRY_ASSIGN(sweep, expand_sweep(c));
  const std::vector<SweptTest>& swept = sweep.tests;
  if (!swept.empty())
    for (const SweepValue& v : swept.front().values) def.sweep_keys.push_back(v.key);
  StudyTables tabs;
  tabs.materials = c.child_names("materials", true);
  tabs.gradings = c.child_names("gradings", true);
  tabs.specimens = c.child_names("specimens", true);
  const auto& specimens = tabs.specimens;
  const auto tests = c.child_names("tests", true);
  TRY_ASSIGN(name, c.string("study.name", "study"));
  def.name = name;
  TRY_ASSIGN(jobs, c.integer("study.jobs", 0, Range::closed(0, 256)));
  def.jobs = static_cast<int>(jobs);
  TRY_ASSIGN(fidelity, c.string("study.fidelity", "custom"));

  // Consolidation, shear defaults, outputs.
  TRY_ASSIGN(cons, schema::read_consolidation(c, "consolidation", triaxial::ConsolidationDef{}));
  triaxial::ShearDef shear_default;
  shear_default.strain_rate = 1.0;
  TRY_ASSIGN(shear, schema::read_shear(c, "shear", shear_default));
  TRY_ASSIGN(outputs, schema::read_outputs(c, "outputs"));
  TRY_ASSIGN(index, read_index_keys(c));
  def.index = index;
  TRY_ASSIGN(csl, read_csl_keys(c));
  def.csl = csl;

  if (tests.empty()) return make_error("{}: the study has no [tests.NAME] table", c.source_name());
  int auto_index = 0;
  for (const std::string& t : tests) {
    const std::string tp = "tests." + t + ".";
    TestSpec spec;
    spec.name = t;
    TRY_ASSIGN(test_index, c.integer(tp + "index", ++auto_index, Range::closed(0, 1e6)));
    spec.index = static_cast<int>(test_index);
    auto_index = spec.index;
    if (!c.has(tp + "specimen")) return make_error("{}: test '{}' needs 'specimen'", c.source_name(), t);
    TRY_ASSIGN(sname, c.string(tp + "specimen", ""));
    if (std::find(specimens.begin(), specimens.end(), sname) == specimens.end())
      return make_error("{}: {}specimen: no [specimens.{}] table", c.origin(tp + "specimen"), tp, sname);
    if (!c.has(tp + "loading")) return make_error("{}: test '{}' needs 'loading' (CIDC or CIUC)", c.source_name(), t);
    TRY_ASSIGN(loading, c.choice(tp + "loading", "CIUC", {"CIDC", "CIUC"}));
    TRY_ASSIGN(sh, schema::read_shear(c, "tests." + t, shear));
    spec.shear = sh;
    if (auto r = check_shear_before_build(c, tp, spec.shear); !r) return r.error();
    spec.shear.drainage = loading == "CIDC" ? triaxial::Drainage::Drained : triaxial::Drainage::Undrained;
    spec.consolidation = cons;
    spec.consolidation.p0 = spec.shear.p0;
    spec.snapshot_strains = outputs.snapshot_strains;
    spec.contact_network = outputs.contact_network;
    spec.checkpoint_every_s = outputs.checkpoint_every_s;

    if (auto r = read_specimen(c, sname, fidelity, def, tabs, spec); !r) return r.error();
    for (const SweptTest& st : swept)
      if (st.name == t) spec.origin.sweep = st.values;
    def.tests.push_back(std::move(spec));
  }
  // A table that no test refers to is skipped with a note rather than reported key by key as
  // unknown: its keys are not misspelt, only unused (a misspelt reference is an error above).
  auto skip_unused = [&](const char* table, const std::vector<std::string>& names, const std::vector<std::string>& used) {
    for (const std::string& n : names) {
      if (std::find(used.begin(), used.end(), n) != used.end()) continue;
      const std::string key = fmt::format("{}.{}", table, n);
      const auto& copied = sweep.copied_tables;
      if (std::find(copied.begin(), copied.end(), key) == copied.end())  // a sweep's template is used by it
        def.notes.push_back(fmt::format("{}: [{}] is used by no test; skipped", c.origin(key), key));
      c.mark_used(key);
    }
  };
  skip_unused("specimens", tabs.specimens, tabs.used_specimens);
  skip_unused("gradings", tabs.gradings, tabs.used_gradings);
  skip_unused("materials", tabs.materials, tabs.used_materials);
  if (auto r = c.check_unknown(); !r) return r.error();
  std::sort(def.tests.begin(), def.tests.end(), [](const TestSpec& a, const TestSpec& b) {
    return a.index != b.index ? a.index < b.index : a.name < b.name;
  });
  def.resolved_toml = c.resolved_toml();
  const json resolved = json::parse(c.resolved_json());
  for (TestSpec& t : def.tests) t.request = test_request(resolved, t);
  return def;
}

Expected<void> check_run_folders(const StudyDef& def, const fs::path& dir) {
  std::string problems;
  for (const TestSpec& t : def.tests)
    if (auto r = check_folder_request(t, dir / t.name); !r) problems += (problems.empty() ? "" : "\n") + r.error().message;
  if (problems.empty()) return {};
  return make_error("{}", problems);
}

#undef TRY_ASSIGN

namespace {


}  // namespace

// The references of every test's state (docs/specimens.md §8): the index void ratios of each
// distinct (grading, sphere count, numerics) once, from the cache or computed in parallel (the
// costliest first), then each test's e0 target. Tests whose folders are finished get their
// references too (from the cache), so that the table reports them.
Expected<std::vector<TestSpec>> resolve_specimen_states(const StudyDef& def, const fs::path& cache, int jobs,
                                                        const StudyOptions& o, const std::map<std::string, CriticalStateLine>& csls) {
  std::vector<TestSpec> tests = def.tests;
  struct Request {
    packing::IndexVoidRatioDef def;
    std::string key;
    double cost = 0;
    std::optional<CachedIndex> result;
    std::optional<Error> error;
  };
  std::vector<Request> requests;
  std::vector<int> request_of(tests.size(), -1);
  for (std::size_t k = 0; k < tests.size(); ++k) {
    const SpecimenSpec& s = tests[k].specimen;
    const bool needs = s.source == SpecimenSource::Build &&
                       (s.state.kind == StateKind::RelativeDensity || def.index.compute);
    if (!needs) continue;
    auto req = index_request(s, def.index, 1);
    if (!req) return make_error("test {}: {}", tests[k].name, req.error().message);
    const std::string key = index_cache_name(index_inputs_json(*req));
    auto it = std::find_if(requests.begin(), requests.end(), [&](const Request& r) { return r.key == key; });
    if (it == requests.end()) {
      requests.push_back({*req, key, static_cast<double>(req->spheres) * (1.0 + s.grading.cu), {}, {}});
      it = requests.end() - 1;
    }
    request_of[k] = static_cast<int>(it - requests.begin());
  }
  // Every record the cache or a library holds first, serially (milliseconds each): a bad one
  // stops the study now, not after the others' computations; the rest are computed in parallel.
  auto log_of = [&](const Request& r) {
    return [&o, key = r.key](const std::string& line) {
      if (o.progress) o.progress({key, "index", 0, 0, 0, -1, line});
    };
  };
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < requests.size(); ++k) {
    Request& r = requests[k];
    auto found = lookup_index_void_ratios(r.def, cache, log_of(r), o.index_libraries);
    if (!found) return make_error("index void ratios ({}): {}", r.key, found.error().message);
    if (*found) r.result = **found;
    else order.push_back(k);
  }
  if (!order.empty()) {
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return requests[a].cost > requests[b].cost; });
    const int workers = std::max(1, std::min<int>(jobs, static_cast<int>(order.size())));
    const int threads = std::max(1, jobs / workers);  // `jobs` threads in all
    run_in_parallel(order, workers, o.stop, [&](std::size_t k) {
      Request& r = requests[k];
      r.def.world.threads = threads;
      r.def.stop = o.stop;  // SIGINT/SIGTERM end a computation within a check (nothing cached)
      auto c = cached_index_void_ratios(r.def, cache, log_of(r), o.index_libraries);
      if (c) r.result = *c;
      else r.error = c.error();
    });
    if (o.stop && o.stop->load()) return tests;  // the caller sees the flag and reports the interruption
    for (const Request& r : requests)
      if (r.error) return make_error("index void ratios ({}): {}", r.key, r.error->message);
  }
  for (std::size_t k = 0; k < tests.size(); ++k) {
    SpecimenSpec& s = tests[k].specimen;
    if (s.source != SpecimenSource::Build) continue;
    StateReference ref;
    ref.target = s.state;
    ref.p0 = tests[k].consolidation.p0;
    if (request_of[k] >= 0) {
      if (!requests[request_of[k]].result) continue;  // stopped before it was computed
      ref.index = *requests[request_of[k]].result;
    }
    if (const auto c = csls.find(tests[k].origin.grading); c != csls.end()) ref.csl = c->second;
    if (auto r = resolve_target(s, ref); !r) return make_error("test {}: {}", tests[k].name, r.error().message);
    s.state_ref = ref;
  }
  return tests;
}

namespace {

// config.resolved.toml describes the study as last run into the folder; an earlier, different
// one (tests added, say, each test's own request.json agreeing) is kept as
// config.resolved.earlier-N.toml, never overwritten.
Expected<void> write_resolved_config(const fs::path& dir, const std::string& toml) {
  const fs::path p = dir / "config.resolved.toml";
  if (fs::exists(p)) {
    std::ifstream i(p);
    const std::string old((std::istreambuf_iterator<char>(i)), std::istreambuf_iterator<char>());
    if (old == toml) return {};
    fs::path keep;
    for (int n = 1; fs::exists(keep = dir / fmt::format("config.resolved.earlier-{}.toml", n)); ++n) {}
    std::error_code ec;
    fs::rename(p, keep, ec);
    if (ec) return make_error("cannot rename '{}' to '{}': {}", p.string(), keep.string(), ec.message());
  }
  return write_text_file_atomic(p, toml);
}

}  // namespace

namespace {

// The critical state line of every grading a built test uses (cached in `cache`), before the
// tests: their ψ (and state_parameter targets) need it. Each line's record with its folder.
Expected<std::map<std::string, CriticalStateLine>> critical_state_lines(const StudyDef& def_in, const fs::path& cache, int jobs,
                                                           const StudyOptions& o, StudyOutcome& out) {
  std::map<std::string, CriticalStateLine> csls;
  std::map<std::string, TestSpec> gradings;
  for (const TestSpec& t : def_in.tests)
    if (t.specimen.source == SpecimenSource::Build && !t.origin.grading.empty()) gradings.emplace(t.origin.grading, t);
  auto resolve = [&](std::vector<TestSpec> tests) {
    StudyDef d = def_in;
    d.tests = std::move(tests);
    return resolve_specimen_states(d, cache, jobs, o);
  };
  RunOptions ro;
  ro.resume = true;  // a line's drained tests are cached folders: continue them
  ro.stop = o.stop;
  ro.progress = o.progress;
  auto lines = run_csls(gradings, def_in.csl, cache, jobs, resolve, ro);
  if (!lines) return lines.error();
  if (o.stop && o.stop->load()) {
    out.interrupted = true;
    return csls;
  }
  for (const auto& [g, rec] : *lines) {
    CriticalStateLine& line = csls[g] = rec.line;
    line.record["dir"] = rec.dir.string();
    line.record["from_cache"] = rec.from_cache;
  }
  out.csl = *lines;
  return csls;
}

// Every test of the study, longest first, `jobs` at a time; a test's error is kept with it.
std::vector<std::optional<Error>> run_tests(const StudyDef& def, const fs::path& dir, int jobs, const StudyOptions& o,
                                            StudyOutcome& out) {
  out.runs.resize(def.tests.size());
  std::vector<std::optional<Error>> errors(def.tests.size());
  // Longest tests first (cost grows with the sphere count and, through the time step of the
  // fines, with Cu), so that the last test to finish starts early.
  std::vector<std::size_t> order(def.tests.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  auto cost = [&](std::size_t k) {
    const auto& s = def.tests[k].specimen;
    return static_cast<double>(s.spheres) * (1.0 + s.grading.cu);
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return cost(a) > cost(b); });
  if (o.farm) return run_tests_on_farm(def, order, dir, o, out.runs);
  run_in_parallel(order, jobs, o.stop, [&](std::size_t k) {
    TestSpec spec = def.tests[k];
    spec.command_line = o.command_line;
    spec.threads = 1;
    if (jobs == 1) spec.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    RunOptions ro;
    ro.resume = o.resume;
    ro.stop = o.stop;
    ro.progress = o.progress;
    auto r = run_test(spec, dir / spec.name, ro);
    if (r) out.runs[k] = *r;
    else errors[k] = r.error();
  });
  return errors;
}

// A failed test's line in the study table and its study.json entry, with what was asked (for
// the state maps: grainlab report draws a state out of reach where it was asked).
std::string failed_row(const TestSpec& test, const Error& error, json& tests) {
  std::string t;
  const bool unreachable = error.message.find(state_not_reached_tag) != std::string::npos;
  t += fmt::format("{:<8} {}: {}\n", test.name, unreachable ? "STATE NOT REACHED" : "FAILED",
                   error.message);
  json entry = {{"name", test.name},
                {"status", unreachable ? "state_not_reached" : "failed"},
                {"error", error.message}};
  // The grading's Cu, the sphere count and the state record without a realised e0.
  const SpecimenSpec& sp = test.specimen;
  entry["cu"] = sp.grading.cu;
  entry["spheres"] = sp.spheres;
  if (sp.state_ref) entry["state"] = state_json(*sp.state_ref, std::numeric_limits<double>::quiet_NaN());
  tests.push_back(std::move(entry));
  return t;
}

// The q_s and q_pt of the undrained tests against Cu, for the fits.
struct CuSeries {
  std::vector<double> cu_u, qs_u, cu_pt, qpt_u;
};

// A number for the table, "-" where it does not exist.
std::string opt_number(double v, const char* fmtstr, double scale = 1.0) {
  if (!std::isfinite(v)) return "-";
  return fmt::format(fmt::runtime(fmtstr), v * scale);
}

// What the specimen was asked for: "D_r 0.42", "psi -0.05", "e0 0.691" (a growth specimen's
// e0 is only a reported reference: "(e0 0.691)").
std::string asked_state(const SpecimenRecord& sp) {
  std::string asked = "-";
  if (sp.state) {
    const double v = sp.state->target.value;
    switch (sp.state->target.kind) {
      case StateKind::RelativeDensity: asked = "D_r " + opt_number(v, "{:.2f}"); break;
      case StateKind::StateParameter: asked = "psi " + opt_number(v, "{:+.3f}"); break;
      case StateKind::VoidRatio:
        if (v > 0) asked = "e0 " + opt_number(v, "{:.3f}");
        break;
    }
  } else if (sp.target_e0 > 0) {
    asked = "e0 " + opt_number(sp.target_e0, "{:.3f}");
  }
  if (sp.source == "built" && asked != "-") asked = "(" + asked + ")";
  return asked;
}

// A finished test's line in the study table: Table 2 as run, the specimen's state and the SPEC §8
// results.
std::string test_row(const std::string& name, const TestSummary& s, CuSeries& series) {
  auto& [cu_u, qs_u, cu_pt, qpt_u] = series;
  const SpecimenRecord& sp = s.specimen;
  const double nan = analysis::nan;
  double qs = nan, qpt = nan, qpk = nan;
  std::string onset = "-", phi = "-";
  if (const auto& r = s.results) {
    if (r->q_s.reached) qs = r->q_s.q / 1e3;
    if (r->pt.kind == analysis::PtKind::Found || r->pt.kind == analysis::PtKind::Liquefied) qpt = r->pt.point.q / 1e3;
    if (r->first_peak.found) qpk = r->first_peak.point.q / 1e3;
    onset = r->onset.found ? opt_number(r->onset.eps_a, "{:.2f}", 100) : "never";
    // φ_cs only of a critical state: "n/r" where q or the volume still change at the end.
    if (r->critical.valid)
      phi = r->critical.stationary ? opt_number(r->critical.phi_cs * 180.0 / M_PI, "{:.1f}") : "n/r";
  }
  const double d_r = sp.state ? sp.state->d_r : nan, psi = sp.state ? sp.state->psi : nan;
  std::string t = fmt::format(
      "{:<8} {:>4} {:>5.2f} {:>16} {:>6} {:>11} {:>6.3f} {:>6} {:>7} {:>5.2f} {:>7.3g} {:>8.2e} {:>9} {:>9} {:>9} {:>11} {:>6} {:>6.0f}\n",
      name, triaxial::to_string(s.loading), sp.cu,
      fmt::format("{:.1f}x{:.1f}x{:.1f}", sp.box_mm[0], sp.box_mm[1], sp.box_mm[2]), sp.n_spheres, asked_state(sp),
      sp.e0, opt_number(d_r, "{:.3f}"), opt_number(psi, "{:+.3f}"), sp.z0, s.strain_rate, s.max_inertial_number,
      opt_number(qs, "{:.1f}"), opt_number(qpt, "{:.1f}"), opt_number(qpk, "{:.1f}"), onset, phi, s.wall_time_s);
  if (s.loading == triaxial::Drainage::Undrained) {
    if (std::isfinite(qs)) {
      cu_u.push_back(sp.cu);
      qs_u.push_back(qs);
    }
    if (std::isfinite(qpt)) {
      cu_pt.push_back(sp.cu);
      qpt_u.push_back(qpt);
    }
  }
  return t;
}

// The critical state lines ψ was measured against, with what their points were.
std::string csl_section(const StudyOutcome& out, json& lines) {
  std::string t;
  for (const auto& [g, rec] : out.csl) {
    const analysis::CslFit& f = rec.line.fit;
    t += fmt::format("critical state line {}: e_cs = {:.4f} - {:.5f}·(p'/{:g} kPa)^{:.3g} ({} points, rmse {:.4f}{}){}\n", g,
                     f.e_gamma, f.lambda, f.p_ref / 1e3, f.xi, f.n, f.rmse, f.xi_fixed ? ", xi fixed" : "",
                     rec.from_cache ? ", from the cache" : "");
    if (!rec.line.warning.empty()) t += fmt::format("  WARNING: {}\n", rec.line.warning);
    lines[g] = rec.line.record;
    lines[g]["dir"] = rec.dir.string();
    lines[g]["from_cache"] = rec.from_cache;
  }
  return t;
}

// The study table and study.json from the tests' summaries.
void study_table(const StudyDef& def, const std::vector<std::optional<Error>>& errors, StudyOutcome& out) {
  std::string t = fmt::format("Study '{}' ({} tests; p0' in kPa, q in kPa, strains in %)\n", def.name, def.tests.size());
  t += fmt::format("{:<8} {:>4} {:>5} {:>16} {:>6} {:>11} {:>6} {:>6} {:>7} {:>5} {:>7} {:>8} {:>9} {:>9} {:>9} {:>11} {:>6} {:>6}\n",
                   "test", "type", "Cu", "box (mm)", "N", "asked", "e0", "D_r", "psi", "Z0", "rate/s", "max I", "q_s",
                   "q_pt", "q_peak1", "d2W<0 at %", "phi_cs", "wall s");
  // The fits against Cu: one per group of a sweep's tests (report::sweep_group), else one.
  std::map<std::string, CuSeries> groups;
  json tests = json::array();
  // A sweep's values are the last columns ("sweep.cu", ...), so results group by them.
  out.results_csv = analysis::results_csv_header();
  if (!def.sweep_keys.empty()) {
    out.results_csv.pop_back();  // the newline
    for (const std::string& k : def.sweep_keys) out.results_csv += ",sweep." + k;
    out.results_csv += "\n";
  }
  for (std::size_t k = 0; k < out.runs.size(); ++k) {
    if (errors[k]) {
      t += failed_row(def.tests[k], *errors[k], tests);
      continue;
    }
    const TestSummary& s = out.runs[k].summary;
    const TestOrigin& origin = def.tests[k].origin;
    t += test_row(def.tests[k].name, s, groups[origin.sweep.empty() ? "" : report::sweep_group(to_json(origin)["sweep"])]);
    if (s.results) {
      std::string row = analysis::results_csv_row(*s.results);
      if (!def.sweep_keys.empty()) {
        row.pop_back();
        for (const SweepValue& v : def.tests[k].origin.sweep) row += "," + v.text;
        row += "\n";
      }
      out.results_csv += row;
    }
    tests.push_back({{"name", def.tests[k].name}, {"dir", out.runs[k].dir.string()}, {"summary", s.document}});
  }
  t += "asked = the state the specimen was prepared to (in brackets: a growth specimen, which only reports it); "
       "e0, D_r, psi = realised at p0' (D_r against the grading's own index void ratios at the specimen's size, "
       "psi against its critical state line; '-' where none was computed).\n";
  json lines = json::object();
  t += csl_section(out, lines);
  json fits = json::object();
  const bool one_group = groups.size() <= 1 && (groups.empty() || groups.begin()->first.empty());
  auto fit = [&](const char* name, const std::string& group, const std::vector<double>& x, const std::vector<double>& y) {
    json& record = one_group ? fits[name] : fits[name][group];
    const std::string which = one_group ? std::string(name) : fmt::format("{} [{}]", name, group);
    auto f = analysis::fit_exponential(x, y);
    if (f) {
      const std::string verdict = analysis::fit_verdict(*f, x);
      t += fmt::format("fit {} (undrained) = a + b·exp(−c·Cu): a = {:.4g} kPa, b = {:.4g} kPa, c = {:.4g}, R² = {:.4f} (n = {}): {}\n",
                       which, f->a, f->b, f->c, f->r2, f->n, verdict);
      record = analysis::to_json(*f);
      record["status"] = verdict;
    } else {
      t += fmt::format("fit {}: not possible ({})\n", which, f.error().message);
      record = {{"status", f.error().message}};
    }
  };
  if (groups.empty()) groups[""];  // the fits say why they are not possible
  for (const auto& [group, series] : groups) {
    fit("q_s", group, series.cu_u, series.qs_u);
    fit("q_pt", group, series.cu_pt, series.qpt_u);
  }
  t += fmt::format("study wall time {:.0f} s (this invocation)\n", out.wall_time_s);
  out.table = t;
  out.json = {{"schema", "grainlab.study/1"}, {"name", def.name}, {"tests", tests}, {"fits", fits}, {"critical_state_lines", lines},
              {"wall_time_s", out.wall_time_s}};
}

}  // namespace

Expected<StudyOutcome> run_study(const StudyDef& def_in, const fs::path& dir, const StudyOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return make_error("cannot create '{}': {}", dir.string(), ec.message());
  if (auto r = check_run_folders(def_in, dir); !r) return r.error();
  if (auto r = write_resolved_config(dir, def_in.resolved_toml); !r) return r.error();
  int jobs = def_in.jobs > 0 ? def_in.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  StudyOutcome out;
  StudyDef def = def_in;
  const fs::path cache = o.cache_dir.empty() ? dir / "cache" : o.cache_dir;
  std::map<std::string, CriticalStateLine> csls;
  if (def_in.csl.compute) {
    auto lines = critical_state_lines(def_in, cache, jobs, o, out);
    if (!lines) return lines.error();
    if (out.interrupted) return out;
    csls = std::move(*lines);
  }
  {
    auto tests = resolve_specimen_states(def_in, cache, jobs, o, csls);
    if (!tests) return tests.error();
    def.tests = std::move(*tests);
    if (o.stop && o.stop->load()) {
      out.interrupted = true;
      return out;
    }
  }
  // The references are in the cache: the other processes of an MPI run may read them and start.
  if (o.farm) o.farm->start(true);
  if (o.progress)
    for (const std::string& line : tests_left_running(def, dir)) o.progress({def.name, "campaign", 0, 0, 0, -1, line});
  jobs = std::min<int>(jobs, static_cast<int>(def.tests.size()));
  const auto errors = run_tests(def, dir, jobs, o, out);
  // A test that fails (e.g. a state its preparation cannot reach) does not take the others'
  // results with it: the table lists it with its message, and the study reports the failure.
  for (std::size_t k = 0; k < errors.size(); ++k)
    if (errors[k])
      out.failed.push_back({def.tests[k].name, errors[k]->message,
                            errors[k]->message.find(state_not_reached_tag) != std::string::npos});
  for (std::size_t k = 0; k < out.runs.size(); ++k)
    if (!errors[k] && (out.runs[k].status == RunOutcome::Status::Interrupted || out.runs[k].summary.document.is_null()))
      out.interrupted = true;
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (out.interrupted) return out;

  study_table(def, errors, out);
  // The table files are rewritten from the tests' summaries (the tests themselves never are).
  if (auto r = write_text_file_atomic(dir / "study_table.txt", out.table); !r) return r.error();
  if (auto r = write_text_file_atomic(dir / "study.json", out.json.dump(1)); !r) return r.error();
  if (auto r = write_text_file_atomic(dir / "results.csv", out.results_csv); !r) return r.error();
  return out;
}

Expected<void> serve_study(const StudyDef& def, const fs::path& dir, const StudyOptions& o) {
  JobFarm& farm = *o.farm;
  if (!farm.wait_for_start()) return {};  // the coordinator's plan failed; it says why
  // The coordinator wrote the study as it reads it into the folder: a worker that does not see
  // it there is on another file system, or read another study.
  const fs::path resolved = dir / "config.resolved.toml";
  std::ifstream in(resolved);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string why;
  if (!in) why = fmt::format("it cannot read '{}' on {}: the study folder must be on a file system every rank shares",
                             resolved.string(), farm.hosts()[static_cast<std::size_t>(farm.rank())]);
  else if (text != def.resolved_toml) why = fmt::format("it reads another study than rank 0 ('{}' differs)", resolved.string());
  StudyDef d = def;
  if (why.empty()) {
    // The references rank 0 computed, from the cache (nothing is computed again).
    const fs::path cache = o.cache_dir.empty() ? dir / "cache" : o.cache_dir;
    std::map<std::string, CriticalStateLine> csls;
    StudyOutcome scratch;
    if (def.csl.compute) {
      if (auto lines = critical_state_lines(def, cache, 1, o, scratch); lines) csls = std::move(*lines);
      else why = lines.error().message;
    }
    if (why.empty()) {
      if (auto tests = resolve_specimen_states(def, cache, 1, o, csls); tests) d.tests = std::move(*tests);
      else why = tests.error().message;
    }
  }
  if (!why.empty()) {
    farm.decline(why);
    return make_error("rank {} runs no test: {}", farm.rank(), why);
  }
  farm.serve([&](std::size_t k) { return test_job(d.tests[k], dir, o); });
  return {};
}

}  // namespace grainlab::study
