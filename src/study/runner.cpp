#include "study/runner.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <fstream>
#include <numbers>
#include <sstream>

#include <fmt/core.h>

#include "analysis/results_json.hpp"
#include "core/eta.hpp"
#include "control/stress_servo.hpp"
#include "core/output_dir.hpp"
#include "core/text.hpp"
#include "io/provenance.hpp"
#include "io/vtk_writer.hpp"
#include "grading/sampler.hpp"
#include "packing/random_placement.hpp"
#include "packing/servo_compaction.hpp"
#include "packing/text_packing.hpp"
#include "labdata/history.hpp"
#include "schema/stages.hpp"

namespace grainlab::study {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

namespace {

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

Expected<json> read_json(const fs::path& p) {
  std::ifstream i(p);
  if (!i) return make_error("cannot read '{}'", p.string());
  try {
    return json::parse(i);
  } catch (const std::exception& e) {
    return make_error("{}: {}", p.string(), e.what());
  }
}

json consolidation_json(const triaxial::ConsolidationReport& r, const triaxial::ConsolidationDef& d) {
  // The settings under their config keys (schema/stages.hpp), then how it ended.
  json j = schema::consolidation_json(d);
  j["p0_kPa"] = d.p0 / 1e3;
  j.update(json{{"converged", r.converged},
                {"ended", r.converged ? "equilibrium" : r.settled ? "settled" : "step cap"},
                {"steps", r.steps},
                {"max_stress_error", r.max_stress_error},
                {"unbalanced_max", r.final.unbalanced_max_ratio},
                {"settle_window_steps", r.settle_window},
                {"creep_rate_per_s", r.creep_rate},
                {"creep_steps", r.creep_steps},
                {"wall_time_s", r.wall_seconds}});
  return j;
}

}  // namespace

Expected<packing::Specimen> prepare_to_e0(const SpecimenSpec& s, const triaxial::ConsolidationDef& c,
                                          const packing::Logger& log) {
  packing::SpecimenDef d;
  if (s.curve) {
    d.grading = *s.curve;
  } else {
    auto curve = grading::make_grading(s.grading);
    if (!curve) return curve.error();
    d.grading = *curve;
  }
  d.spheres = s.spheres;
  d.e0 = s.target_e0;
  d.sizing = s.box_length > 0 ? packing::Sizing::Box : packing::Sizing::Grading;
  d.box_length = s.box_length;
  d.density = s.density;
  d.mass_scaling_d_m = s.mass_scaling_d_m;
  d.p0 = c.p0;
  d.seed = s.seed;
  d.method = s.prep_method;
  d.world = s.world;
  d.e_tolerance = s.e_tolerance;
  d.friction_max = s.prep_friction_max;
  d.placement_solid_fraction = s.initial_solid_fraction;
  d.compaction.stress_tolerance = c.stress_tolerance;
  d.compaction.unbalanced_tolerance = c.unbalanced_tolerance;
  d.compaction.servo.relaxation = c.servo.relaxation;
  d.compaction.servo.max_wall_speed = c.servo.max_wall_speed;
  d.compaction.settle_inertial_times = c.settle_inertial_times;
  d.compaction.settle_e_change = c.settle_e_change;
  d.compaction.stop = c.stop;
  return packing::prepare_specimen(d, log);
}

void apply_recipe(const schema::SpecimenRecipe& r, SpecimenSpec& s) {
  using Method = schema::SpecimenRecipe::Method;
  s.spheres = r.spheres;
  s.seed = r.seed;
  s.method = r.method == Method::Growth ? SpecimenSpec::Method::Growth : SpecimenSpec::Method::Prepared;
  s.prep_method = r.method == Method::Study ? packing::PrepMethod::Study : packing::PrepMethod::FrictionAdjusted;
  s.target_e0 = r.e0 ? *r.e0 : -1.0;
  if (r.relative_density) s.state = {StateKind::RelativeDensity, *r.relative_density};
  else if (r.state_parameter) s.state = {StateKind::StateParameter, *r.state_parameter};
  else s.state = {StateKind::VoidRatio, s.target_e0};
  s.e_tolerance = r.e_tolerance;
  s.box_length = r.box_mm * 1e-3;
  s.prep_friction = r.prep_friction;
  s.prep_friction_max = r.prep_friction_max;
  s.initial_solid_fraction = r.initial_solid_fraction;
  s.mass_scaling_d_m = r.mass_scaling_d_mm * 1e-3;
  s.world.boundary = r.boundary;
}

json to_json(const TestOrigin& o) {
  json j = json::object();
  if (!o.study.empty())
    j.update({{"study", o.study}, {"fidelity", o.fidelity}, {"specimen", o.specimen}, {"grading", o.grading},
              {"material", o.material}});
  if (!o.csl.empty()) j.update({{"csl", o.csl}, {"grading", o.grading}});
  if (!o.calibration.empty()) j.update({{"calibration", o.calibration}, {"params", o.params}});
  if (!o.sweep.empty()) {
    json sw = json::object();
    for (const SweepValue& v : o.sweep) sw[v.key] = v.is_number ? json(v.number) : json(v.text);
    j["sweep"] = sw;
  }
  return j;
}

std::string consolidation_csv(const std::vector<triaxial::ConsolidationPoint>& trace) {
  std::string s = "step,sigma_x_kPa,sigma_y_kPa,sigma_z_kPa,unbalanced_max,e_void\n";
  for (const auto& p : trace)
    s += fmt::format("{},{},{},{},{},{}\n", p.step, p.sigma[0] / 1e3, p.sigma[1] / 1e3, p.sigma[2] / 1e3,
                     p.unbalanced, p.void_ratio);
  return s;
}

std::string format_progress(const Progress& p) {
  if (!p.note.empty()) return fmt::format("[{}] {}", p.name, p.note);
  const std::string eta = format_duration(p.eta_s);
  return fmt::format("[{}] {:<13} eps_a = {:6.2f} %  q = {:8.1f} kPa  p' = {:8.1f} kPa  ETA {}", p.name, p.phase,
                     100 * p.eps_a, p.q / 1e3, p.p / 1e3, eta);
}

namespace {

// The files of a test folder before it finishes (an unfinished preparation may leave any of them).
const std::vector<std::string> kRunFiles = {"request.json", "specimen.ckpt", "consolidation.csv", "run.json",
                                            "history.csv", "shear.checkpoint"};

// The shear checkpoint pair of generation g ('a' or 'b'); legacy folders (before the pair was
// committed as one unit) hold shear.ckpt + shear.state without shear.checkpoint.
fs::path pair_world(const fs::path& dir, char g) { return dir / fmt::format("shear-{}.ckpt", g); }
fs::path pair_state(const fs::path& dir, char g) { return dir / fmt::format("shear-{}.state", g); }

// The generation shear.checkpoint names: 'a' or 'b'; 'L' for a legacy pair; 0 for none.
Expected<char> current_generation(const fs::path& dir) {
  std::ifstream i(dir / "shear.checkpoint");
  if (!i) return fs::exists(dir / "shear.state") ? 'L' : '\0';
  std::string g;
  i >> g;
  if (g != "a" && g != "b")
    return make_error("{}: expected 'a' or 'b' (the current shear checkpoint pair), got '{}'",
                      (dir / "shear.checkpoint").string(), printable(g, 40));
  return g[0];
}

// Fault injection (tests): ends the process as a kill would at the named point.
void fault_point(const RunOptions& o, const char* point) {
  static std::atomic<int> seen{0};
  if (o.fault_at.empty() || o.fault_at != point) return;
  if (++seen >= o.fault_occurrence) std::_Exit(fault_exit_code);
}

void flatten(const json& j, const std::string& prefix, std::map<std::string, json>& out) {
  if (j.is_object() && !j.empty()) {
    for (const auto& [k, v] : j.items()) flatten(v, prefix.empty() ? k : prefix + "." + k, out);
  } else {
    out[prefix] = j;
  }
}

}  // namespace

bool is_finished(const fs::path& dir) { return fs::exists(dir / "summary.json"); }
bool is_interrupted(const fs::path& dir) {
  if (is_finished(dir)) return false;
  for (const auto& f : kRunFiles)
    if (fs::exists(dir / f)) return true;
  return fs::exists(dir / "shear.state");
}

std::vector<std::string> request_differences(const json& had, const json& asked, std::size_t max_lines) {
  // Values compare as JSON values: a number equals the same number written as an integer or a
  // real (400 and 400.0), as a config file may give either.
  std::map<std::string, json> a, b;
  flatten(had, "", a);
  flatten(asked, "", b);
  std::vector<std::string> lines;
  std::size_t n = 0;
  auto add = [&](const std::string& key, const std::string& was, const std::string& now) {
    if (++n <= max_lines) lines.push_back(fmt::format("{}: {} → {}", key, printable(was, 80), printable(now, 80)));
  };
  for (const auto& [k, v] : a) {
    const auto it = b.find(k);
    if (it == b.end()) add(k, v.dump(), "(not set)");
    else if (it->second != v) add(k, v.dump(), it->second.dump());
  }
  for (const auto& [k, v] : b)
    if (!a.count(k)) add(k, "(not set)", v.dump());
  if (n > max_lines) lines.push_back(fmt::format("… and {} more", n - max_lines));
  return lines;
}

Expected<void> check_folder_request(const TestSpec& spec, const fs::path& dir) {
  if (spec.request.is_null() || !fs::exists(dir / "request.json")) return {};  // nothing to compare
  auto had = read_json(dir / "request.json");
  if (!had) return had.error();
  const auto diff = request_differences(*had, spec.request);
  if (diff.empty()) return {};
  std::string list;
  for (const auto& d : diff) list += "\n  " + d;
  return make_error("'{}' holds a {} test asked with other inputs (folder → now):{}\nits results do not answer "
                    "this request: choose another -o DIR, or --force to run into a new folder",
                    dir.string(), is_finished(dir) ? "finished" : "unfinished", list);
}

json specimen_facts(const dem::World& w) {
  const auto& p = w.particles();
  std::vector<double> d(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) d[k] = 2.0 * p.r[k];
  const auto ch = grading::realised_characteristics(d);
  const auto curve = grading::realised_curve(d);
  json dm = json::array(), pass = json::array();
  const std::size_t stride = std::max<std::size_t>(1, curve.d_m.size() / 200);
  for (std::size_t k = 0; k < curve.d_m.size(); k += stride) {
    dm.push_back(curve.d_m[k] * 1e3);
    pass.push_back(curve.passing[k]);
  }
  if (!curve.d_m.empty() && (curve.d_m.size() - 1) % stride != 0) {
    dm.push_back(curve.d_m.back() * 1e3);
    pass.push_back(curve.passing.back());
  }
  const dem::Measures m = w.measure();
  const auto ms = packing::measurement_sphere(w);
  // The size rule (packing::SizeRule, docs/specimens.md §8): is this a sample or a handful of grains?
  const double side = std::min({control::boundary_length(w, 0), control::boundary_length(w, 1), control::boundary_length(w, 2)});
  // A periodic cell has no wall layer: only the d_max part of the rule applies to it.
  packing::SizeRule rule;
  if (w.periodic()) rule.min_box_over_d50 = 0;
  const auto size = packing::check_size(side, ch.d_max, ch.d50, rule);
  return {{"n_spheres", p.size()},
          {"boundary", dem::to_string(w.def().boundary)},
          {"box_mm", {control::boundary_length(w, 0) * 1e3, control::boundary_length(w, 1) * 1e3, control::boundary_length(w, 2) * 1e3}},
          {"size",
           {{"box_over_d_max", size.box_over_d_max},
            {"box_over_d50", size.box_over_d50},
            {"representative", size.representative},
            {"rule", w.periodic() ? fmt::format("shortest cell width >= {} d_max (no wall layer in a periodic cell)",
                                                rule.min_box_over_d_max)
                                  : fmt::format("shortest box side >= {} d_max and >= {} d50", rule.min_box_over_d_max,
                                                rule.min_box_over_d50)}}},
          {"e0", m.void_ratio},
          {"e0_measurement_sphere", ms.void_ratio},
          {"measurement_sphere_radius_mm", ms.radius * 1e3},
          {"z0", m.coordination},
          {"z0_no_rattlers", m.coordination_no_rattlers},
          {"sliding_fraction0", m.sliding_fraction},
          {"density_kg_per_m3", triaxial::mean_density(w)},
          {"grading",
           {{"cu", ch.cu}, {"cc", ch.cc}, {"d10_mm", ch.d10 * 1e3}, {"d30_mm", ch.d30 * 1e3},
            {"d50_mm", ch.d50 * 1e3}, {"d60_mm", ch.d60 * 1e3}, {"d_min_mm", ch.d_min * 1e3},
            {"d_max_mm", ch.d_max * 1e3}, {"curve", {{"d_mm", dm}, {"passing", pass}}}}}};
}

namespace {

// A specimen's World before its consolidation, and what made it (summary.json
// specimen.preparation).
struct SourcedWorld {
  dem::World world;
  json source;
};

// A note of the preparation as a progress line.
void note(const ProgressFn& progress, const std::string& name, const std::string& line) {
  if (!progress) return;
  Progress pr{name, "specimen", 0, 0, 0, -1, {}};
  pr.note = line;
  progress(pr);
}

// Prepared to its e0 target by packing::prepare_specimen; a target out of reach is a finding
// (state_not_reached_tag), said in the grading's own terms for a D_r or ψ target.
Expected<SourcedWorld> prepared_world(const SpecimenSpec& s, const triaxial::ConsolidationDef& c,
                                      const ProgressFn& progress, const std::string& name) {
  auto prepared = prepare_to_e0(s, c, [&](const std::string& line) { note(progress, name, line); });
  if (!prepared) return prepared.error();
  if (!prepared->facts.e0_within_tolerance) {
    std::string asked;
    if (s.state_ref && s.state.kind != StateKind::VoidRatio)
      asked = fmt::format(" ({} = {} asks for e0 = {:.4f}{})", state_key(s.state.kind), s.state.value, s.target_e0,
                          s.state_ref->index ? fmt::format(" from e_min {:.4f}, e_max {:.4f}",
                                                           s.state_ref->index->values.e_min,
                                                           s.state_ref->index->values.e_max)
                                             : std::string());
    return make_error("{}specimen preparation{}: {}", state_not_reached_tag, asked, prepared->facts.limit_note);
  }
  json source = packing::facts_json(prepared->facts);
  source["source"] = "prepared";
  return SourcedWorld{std::move(prepared->world), std::move(source)};
}

// One radius growth to p0' with the preparation friction, as packing::build_dense_assembly
// (sample by number, random placement at a low solid fraction, growth), with per-sphere density
// for the optional mass scaling of the fines; e0 is what it is.
Expected<SourcedWorld> grown_world(const SpecimenSpec& s, const triaxial::ConsolidationDef& c) {
  auto cloud = s.curve ? packing::random_cloud(*s.curve, s.spheres, s.seed, s.initial_solid_fraction)
                       : packing::random_cloud(s.grading, s.spheres, s.seed, s.initial_solid_fraction);
  if (!cloud) return cloud.error();
  const auto& radii = cloud->radii;
  std::vector<dem::SphereInit> spheres(radii.size());
  std::size_t scaled = 0;
  for (std::size_t k = 0; k < radii.size(); ++k) {
    double rho = s.density;
    if (s.mass_scaling_d_m > 0 && 2 * radii[k] < s.mass_scaling_d_m) {
      rho *= std::pow(s.mass_scaling_d_m / (2 * radii[k]), 3);
      ++scaled;
    }
    spheres[k] = {cloud->centres[k], radii[k], rho};
  }
  dem::WorldDef wdef = s.world;
  if (s.prep_friction >= 0) wdef.particle_law = dem::with_friction(wdef.particle_law, s.prep_friction);
  auto wr = dem::World::create(wdef, spheres, cloud->box);
  if (!wr) return wr.error();
  dem::World world = std::move(wr.value());
  control::GrowthDef g;
  g.target_stress = c.p0;
  g.stop = c.stop;
  auto grown = control::grow_to_stress(world, g);
  if (!grown) return make_error("radius growth: {}", grown.error().message);
  if (auto r = world.set_particle_law(s.world.particle_law); !r) return r.error();
  json source = {{"source", "built"},
                 {"family", s.curve ? std::string("tabulated") : std::string(grading::family_name(s.grading.family))},
                 {"target_cu", s.grading.cu},
                 {"target_d50_mm", s.grading.d50_m * 1e3},
                 {"seed", s.seed},
                 {"prep_friction", s.prep_friction},
                 {"initial_solid_fraction", s.initial_solid_fraction},
                 {"growth_steps", *grown},
                 {"mass_scaling_d_mm", s.mass_scaling_d_m * 1e3},
                 {"mass_scaled_spheres", scaled},
                 {"sampling_max_passing_error", cloud->max_passing_error}};
  return SourcedWorld{std::move(world), std::move(source)};
}

// An imported "x y z r" packing (re-consolidated by the caller).
Expected<SourcedWorld> packing_world(const SpecimenSpec& s) {
  packing::PackingChecks checks;
  checks.max_overlap = s.packing_max_overlap;
  auto tp = packing::read_text_packing(s.path, checks);
  if (!tp) return tp.error();
  std::vector<dem::SphereInit> sp(tp->centres.size());
  for (std::size_t k = 0; k < sp.size(); ++k) sp[k] = {tp->centres[k], tp->radii[k], s.density};
  auto w = dem::World::create(s.world, sp, tp->box);
  if (!w) return make_error("{}: {}", s.path.string(), w.error().message);
  return SourcedWorld{std::move(w.value()), {{"source", "packing"}, {"file", s.path.string()}}};
}

Expected<SourcedWorld> source_world(const SpecimenSpec& s, const triaxial::ConsolidationDef& c,
                                    const ProgressFn& progress, const std::string& name) {
  switch (s.source) {
    case SpecimenSource::Build:
      if (progress) progress({name, "specimen", 0, 0, 0, -1, {}});
      return s.method == SpecimenSpec::Method::Prepared ? prepared_world(s, c, progress, name) : grown_world(s, c);
    case SpecimenSource::Checkpoint: {
      auto w = dem::World::load_checkpoint(s.path);
      if (!w) return w.error();
      return SourcedWorld{std::move(w.value()), {{"source", "checkpoint"}, {"file", s.path.string()}}};
    }
    case SpecimenSource::Packing: return packing_world(s);
  }
  return make_error("unknown specimen source");
}

// Progress lines of a consolidation: what is converging against its goal (SPEC §7: every axis
// within the stress tolerance of p0', the unbalanced ratio below its tolerance) and the step cap,
// every 40 checks, with an ETA whose clock restart() sets at the start of each consolidation.
struct ConsolidationProgress {
  const triaxial::ConsolidationDef& c;
  const ProgressFn& progress;
  const std::string& name;
  PhaseEta eta{c.max_steps};
  Clock::time_point t_phase = Clock::now();
  std::uint64_t n_checks = 0;

  void restart() { t_phase = Clock::now(); }
  void operator()(const triaxial::ConsolidationPoint& pt) {
    if (++n_checks % 40 != 0 || !progress) return;
    double worst = 0;
    for (double sg : pt.sigma) worst = std::max(worst, std::abs(sg - c.p0) / c.p0);
    eta.update(pt.step, seconds_since(t_phase), {worst / c.stress_tolerance, pt.unbalanced / c.unbalanced_tolerance});
    Progress pr{name, "consolidation", 0, 0, 0, -1,
                fmt::format("consolidation step {}: p' = {:.1f} kPa (goal {:.0f} kPa; worst axis {:.2f} %, goal "
                            "{:.2f} %), unbalanced {:.2e} (goal {:.0e}), e = {:.4f}; cap {} steps; {}",
                            pt.step, (pt.sigma[0] + pt.sigma[1] + pt.sigma[2]) / 3e3, c.p0 / 1e3, 100 * worst,
                            100 * c.stress_tolerance, pt.unbalanced, c.unbalanced_tolerance, pt.void_ratio,
                            c.max_steps, eta.text())};
    progress(pr);
  }
};

}  // namespace

Expected<Specimen> prepare_specimen(const SpecimenSpec& s, const triaxial::ConsolidationDef& c,
                                    const ProgressFn& progress, const std::string& name) {
  const auto t0 = Clock::now();
  auto sourced = source_world(s, c, progress, name);
  if (!sourced) return sourced.error();
  dem::World& w = sourced->world;
  w.clear_hooks();
  control::hold_boundary(w);
  ConsolidationProgress tell{c, progress, name};
  auto on_point = [&](const triaxial::ConsolidationPoint& pt) { tell(pt); };
  auto rep = triaxial::consolidate(w, c, on_point);
  if (!rep) return make_error("consolidation: {}", rep.error().message);
  // Optional relaxation (off by default): held at constant volume with a low damping, then
  // consolidated to p0' again; "consolidation" stays the first servo, "reconsolidation" is the
  // state the shear starts from.
  json relaxation, reconsolidation;
  if (c.relax_inertial_times > 0) {
    const double e_before = w.measure().void_ratio;
    auto rx = control::relax_at_constant_volume(w, c.relax_inertial_times, c.relax_damping);
    if (!rx) return make_error("relaxation: {}", rx.error().message);
    tell.restart();
    auto re = triaxial::consolidate(w, c, on_point);
    if (!re) return make_error("consolidation after the relaxation: {}", re.error().message);
    relaxation = packing::rest_check_json(*rx);
    relaxation["damping"] = c.relax_damping;
    relaxation["e_before"] = e_before;
    relaxation["e_after"] = w.measure().void_ratio;
    reconsolidation = consolidation_json(*re, c);
  }
  json facts = specimen_facts(w);
  if (!relaxation.is_null()) {
    facts["relaxation"] = relaxation;
    facts["reconsolidation"] = reconsolidation;
  }
  if (s.state_ref) facts["state"] = state_json(*s.state_ref, facts["e0"].get<double>());
  facts["preparation"] = sourced->source;
  facts["preparation"]["wall_time_s"] = seconds_since(t0);
  if (s.target_e0 > 0) facts["target_e0"] = s.target_e0;
  facts["consolidation"] = consolidation_json(*rep, c);
  if (c.rest_check_inertial_times > 0) {
    auto rc = control::check_rest_at_constant_volume(w, c.rest_check_inertial_times);
    if (!rc) return make_error("rest check: {}", rc.error().message);
    facts["rest_check"] = packing::rest_check_json(*rc);
  }
  return Specimen{std::move(w), std::move(facts), std::move(rep->trace)};
}

namespace {

json test_json(const TestSpec& spec, double rate) {
  json t = {{"name", spec.name},
            {"index", spec.index},
            {"loading", std::string(triaxial::to_string(spec.shear.drainage))},
            {"p0_kPa", spec.shear.p0 / 1e3},
            {"final_strain", spec.shear.final_strain},
            {"strain_rate_per_s", rate},
            {"output_interval", spec.shear.output_interval}};
  if (spec.shear.inertial_number > 0) t["inertial_number_target"] = spec.shear.inertial_number;
  return t;
}

analysis::TestCurve curve_of(const std::vector<triaxial::HistoryRow>& rows, const TestSpec& spec, double e0,
                             double cu) {
  analysis::TestCurve c;
  c.name = spec.name;
  c.loading = spec.shear.drainage == triaxial::Drainage::Drained ? analysis::Loading::Drained
                                                                 : analysis::Loading::Undrained;
  for (const auto& r : rows) {
    c.eps_a.push_back(r.eps_a);
    c.eps_v.push_back(r.eps_v);
    c.q.push_back(r.q);
    c.p.push_back(r.p);
    c.du.push_back(r.du);
    c.e.push_back(r.e);
  }
  c.p0 = spec.shear.p0;
  c.e0 = e0;
  c.cu = cu;
  return c;
}

struct Snapshotter {
  fs::path dir;
  std::vector<double> strains;
  bool contacts = false;

  std::string stem(double eps) const { return fmt::format("eps_{:06.3f}", eps * 100); }
  bool written(double eps) const { return fs::exists(dir / (stem(eps) + "_spheres.vtp")); }
  /// Next snapshot strain not yet written above `eps` (or +inf).
  double next(double eps) const {
    for (double s : strains)
      if (s >= eps - 1e-12 && !written(s)) return s;
    return 1e300;
  }
  Expected<void> write_due(const dem::World& w, double eps) const {
    for (double s : strains)
      if (eps >= s - 1e-12 && !written(s))
        if (auto r = io::write_snapshot(w, dir, stem(s), contacts); !r) return r.error();
    return {};
  }
  Expected<void> write_pvd() const {
    std::vector<std::pair<double, std::string>> sp, wl, ct;
    for (double s : strains)
      if (written(s)) {
        sp.emplace_back(s, stem(s) + "_spheres.vtp");
        wl.emplace_back(s, stem(s) + "_walls.vtp");
        if (contacts) ct.emplace_back(s, stem(s) + "_contacts.vtp");
      }
    if (sp.empty()) return {};
    if (auto r = io::write_pvd(dir / "spheres.pvd", sp); !r) return r;
    if (auto r = io::write_pvd(dir / "walls.pvd", wl); !r) return r;
    if (contacts)
      if (auto r = io::write_pvd(dir / "contacts.pvd", ct); !r) return r;
    return {};
  }
};

}  // namespace

namespace {

// The folder's World and shear controller at the start of the shear: a new test prepared now, a
// saved specimen not sheared yet, or a shear checkpoint (`generation` 'a', 'b' or 'L').
struct ShearStart {
  std::optional<dem::World> world;
  std::optional<triaxial::ShearTest> test;
  json run;  // run.json: what is known before the shear ends (specimen, consolidation, wall time)
  char generation = '\0';
  bool interrupted = false;  // stopped during the preparation: nothing to shear
};

// A new test, or one killed during its preparation (its partial files are replaced: the
// preparation is deterministic, so it starts again): the specimen is prepared and saved, with
// run.json last (with specimen.ckpt it marks the specimen as saved).
Expected<void> prepare_new(const TestSpec& spec, const fs::path& dir, const RunOptions& o, ShearStart& s,
                           Clock::time_point t_start) {
  json& run = s.run;
  std::optional<dem::World>& world = s.world;
  std::error_code ec;
  for (const char* f : {"specimen.ckpt", "consolidation.csv", "history.csv"}) fs::remove(dir / f, ec);
  auto d = prepare_output_dir(dir, {"history.csv", "summary.json", "specimen.ckpt", "run.json"});
  if (!d) return d.error();
  if (!spec.request.is_null() && !fs::exists(dir / "request.json"))
    if (auto r = write_text_file_atomic(dir / "request.json", spec.request.dump(1)); !r) return r.error();
  triaxial::ConsolidationDef cons = spec.consolidation;
  cons.stop = o.stop;  // Ctrl-C acts within a check interval during preparation and consolidation too
  auto sp = prepare_specimen(spec.specimen, cons, o.progress, spec.name);
  if (!sp) {
    fs::remove(dir / "request.json", ec);  // nothing was made: the folder is free again
    if (o.stop && o.stop->load()) {
      // Interrupted before the specimen was saved: nothing to continue from (a new run, or
      // --resume, prepares it again; the preparation is deterministic).
      s.interrupted = true;
      return {};
    }
    return make_error("{}: {}", spec.name, sp.error().message);
  }
  world.emplace(std::move(sp->world));
  if (auto r = world->save_checkpoint(dir / "specimen.ckpt"); !r) return r.error();
  fault_point(o, "specimen.ckpt");
  if (auto r = write_text_file_atomic(dir / "consolidation.csv", consolidation_csv(sp->consolidation_trace)); !r)
    return r.error();
  run["specimen"] = sp->facts;
  run["provenance"] = io::provenance_json(spec.command_line);
  run["wall_time_s"] = seconds_since(t_start);
  // run.json last: with specimen.ckpt it marks the specimen as saved (a kill after it
  // resumes with the shear).
  if (auto r = write_text_file_atomic(dir / "run.json", run.dump(1)); !r) return r.error();
  fault_point(o, "run.json");
  return {};
}

Expected<ShearStart> start_shear(const TestSpec& spec, const fs::path& dir, const RunOptions& o,
                                 Clock::time_point t_start) {
  ShearStart s;
  const auto generation_r = current_generation(dir);
  if (!generation_r) return generation_r.error();
  const char generation = s.generation = generation_r.value();
  const bool prepared = generation == '\0' && fs::exists(dir / "run.json") && fs::exists(dir / "specimen.ckpt");
  if (is_interrupted(dir) && !o.resume)
    return make_error("'{}' holds an unfinished test ({}): pass --resume to continue it, or choose another -o DIR",
                      dir.string(), generation ? "a shear checkpoint" : prepared ? "a saved specimen, not sheared yet"
                                                                                  : "an unfinished preparation");
  if (generation) {
    // A shear checkpoint: continue it.
    const fs::path wp = generation == 'L' ? dir / "shear.ckpt" : pair_world(dir, generation);
    const fs::path sp = generation == 'L' ? dir / "shear.state" : pair_state(dir, generation);
    auto w = dem::World::load_checkpoint(wp);
    if (!w) return w.error();
    s.world.emplace(std::move(w.value()));
    auto t = triaxial::ShearTest::resume(*s.world, sp);
    if (!t) return t.error();
    s.test.emplace(std::move(t.value()));
    auto r = read_json(dir / "run.json");
    if (!r) return r.error();
    s.run = *r;
    return s;
  }
  if (prepared) {
    // Killed after the specimen was saved, before the first shear checkpoint: shear it.
    auto r = read_json(dir / "run.json");
    if (!r) return r.error();
    s.run = *r;
    auto w = dem::World::load_checkpoint(dir / "specimen.ckpt");
    if (!w) return w.error();
    s.world.emplace(std::move(w.value()));
  } else {
    if (auto r = prepare_new(spec, dir, o, s, t_start); !r) return r.error();
    if (s.interrupted) return s;
  }
  if (s.world->def().threads != spec.threads) s.world->set_threads(spec.threads);
  auto t = triaxial::ShearTest::start(*s.world, spec.shear);
  if (!t) return make_error("{}: {}", spec.name, t.error().message);
  s.test.emplace(std::move(t.value()));
  return s;
}

// The World and the controller state are one unit: both are written into the generation not in
// use, then shear.checkpoint names it (one atomic rename), then the older pair goes. A kill at
// any point leaves the previous pair named, or the new one; run.json and history.csv follow from
// the named pair (a resume rewrites them).
struct ShearCheckpoint {
  const fs::path& dir;
  const RunOptions& o;
  dem::World& w;
  triaxial::ShearTest& st;
  json& run;
  double wall_before;
  Clock::time_point t_shear;
  char current;

  Expected<void> save() {
    const char next = current == 'a' ? 'b' : 'a';
    if (auto r = w.save_checkpoint(pair_world(dir, next)); !r) return r;
    fault_point(o, "shear-world");
    if (auto r = st.save(pair_state(dir, next)); !r) return r;
    fault_point(o, "shear-state");
    if (auto r = write_text_file_atomic(dir / "shear.checkpoint", std::string(1, next) + "\n"); !r) return r;
    fault_point(o, "shear-commit");
    std::error_code ec;
    if (current) fs::remove(pair_world(dir, current), ec), fs::remove(pair_state(dir, current), ec);
    fs::remove(dir / "shear.ckpt", ec), fs::remove(dir / "shear.state", ec);  // a legacy pair, replaced
    current = next;
    run["wall_time_s"] = wall_before + seconds_since(t_shear);
    if (auto r = write_text_file_atomic(dir / "run.json", run.dump(1)); !r) return r;
    if (auto r = write_text_file_atomic(dir / "history.csv", triaxial::history_csv(st.history())); !r) return r;
    fault_point(o, "history");
    return {};
  }
};

// The shear from where it stands to its final strain, or to a stop (signal, or the tests'
// interrupt_at_strain): snapshots when due, progress, a checkpoint every checkpoint_every_s and at
// a stop. Returns true when the test reached its end, false when it stopped.
Expected<bool> shear_to_end(const TestSpec& spec, const RunOptions& o, dem::World& w, triaxial::ShearTest& st,
                            Snapshotter& snaps, ShearCheckpoint& ckpt) {
  const auto t_shear = ckpt.t_shear;
  auto last_ckpt = Clock::now(), last_progress = Clock::now();
  std::uint64_t chunk = 2000;
  const std::uint64_t step_at_start = w.step_count();
  bool done = st.done(w) && !st.history().empty() && st.history().back().eps_a >= st.state().final_strain;
  while (!done) {
    double stop = snaps.next(st.eps_a(w));
    if (o.interrupt_at_strain > 0 && st.eps_a(w) < o.interrupt_at_strain) stop = std::min(stop, o.interrupt_at_strain);
    const auto tc = Clock::now();
    auto r = st.advance(w, stop, chunk);
    if (!r) return make_error("{}: {}", spec.name, r.error().message);
    done = *r;
    // Chunks of about half a second keep the stop flag and progress responsive.
    const double dtc = seconds_since(tc);
    if (dtc > 0) chunk = std::clamp<std::uint64_t>(static_cast<std::uint64_t>(chunk * 0.5 / dtc), 100, 200000);
    if (auto s = snaps.write_due(w, st.eps_a(w)); !s) return s.error();
    const bool stop_now = (o.stop && o.stop->load()) ||
                          (o.interrupt_at_strain > 0 && st.eps_a(w) >= o.interrupt_at_strain && !done);
    if (o.progress && (seconds_since(last_progress) >= o.progress_every_s || done)) {
      last_progress = Clock::now();
      const auto& row = st.history().back();
      const double steps_done = static_cast<double>(w.step_count() - step_at_start);
      const double rate = steps_done > 0 ? seconds_since(t_shear) / steps_done : 0;
      o.progress({spec.name, done ? "done" : "shear", st.eps_a(w), row.q, row.p,
                  rate > 0 ? rate * static_cast<double>(st.remaining_steps(w)) : -1, {}});
    }
    if (stop_now) {
      if (auto c = ckpt.save(); !c) return c.error();
      return false;
    }
    if (!done && seconds_since(last_ckpt) >= spec.checkpoint_every_s) {
      if (auto c = ckpt.save(); !c) return c.error();
      last_ckpt = Clock::now();
    }
  }
  return true;
}

// What the summary warns of: a shear that may not be quasi-static, a consolidation that did not
// converge, a specimen not at rest or below the size rule, a constant-volume test that was not.
std::vector<std::string> summary_warnings(const TestSpec& spec, const triaxial::ShearSummary& sh,
                                          const SpecimenRecord& sp) {
  std::vector<std::string> warnings;
  if (sh.max_inertial > 1e-3)
    warnings.push_back(fmt::format("max inertial number {:.3g} > 1e-3: the shear may not be quasi-static", sh.max_inertial));
  // The consolidation the shear starts from: the one after the relaxation when there was one.
  const char* last_name = sp.reconsolidation ? "reconsolidation" : "consolidation";
  const ConsolidationEnd& last = sp.reconsolidation ? *sp.reconsolidation : sp.consolidation;
  if (!last.converged)
    warnings.push_back(last.ended == "settled"
                           ? fmt::format("{} did not converge: settled (e steady over the settle window, "
                                         "unbalanced max ratio {:.2e} above its tolerance)",
                                         last_name, last.unbalanced_max)
                           : fmt::format("{} did not converge within its step limit", last_name));
  // A specimen that loses p' at constant volume before any strain is not at rest: its undrained
  // response begins with its own relaxation (docs/specimens.md §7). 1 %: the analogue that met the
  // study's unbalanced criterion and still relaxed 0.3–1.2 % in 12.6 t_i; Table 2 test 3 0.0 % in 21.
  if (sp.rest_check && sp.rest_check->relaxation > 0.01)
    warnings.push_back(fmt::format("specimen not at rest: p' fell {:.1f} % in {:g} inertial times at constant volume "
                                   "before the shear ({:.1f} % of the contacts sliding)",
                                   100 * sp.rest_check->relaxation, sp.rest_check->inertial_times,
                                   100 * sp.rest_check->sliding_fraction_end));
  if (sp.size && !sp.size->representative)
    warnings.push_back(fmt::format("specimen below the size rule ({}): box = {:.1f} d_max = {:.1f} d50; its result says "
                                   "as much about the box as about the grading",
                                   sp.size->rule, sp.size->box_over_d_max, sp.size->box_over_d50));
  if (spec.shear.drainage == triaxial::Drainage::Undrained && sh.max_abs_eps_v >= 1e-6)
    warnings.push_back(fmt::format("max |eps_v| = {:.3g} >= 1e-6 in a constant-volume test", sh.max_abs_eps_v));
  // A D_r measured against index void ratios that stopped at their step cap while still moving:
  // at the quick [index] settings that moved a Cu = 2.5 target by 0.01 in e (docs/triaxial.md §6f).
  if (const auto& ref = spec.specimen.state_ref; ref && ref->index) {
    const auto& v = ref->index->values;
    if (v.e_min_end == "step cap" || v.e_max_end == "step cap")
      warnings.push_back(fmt::format("the index void ratios D_r is measured against did not converge (e_min: {}, e_max: "
                                     "{}; [index] max_steps): D_r{} is uncertain",
                                     v.e_min_end, v.e_max_end,
                                     ref->target.kind == StateKind::RelativeDensity ? " and the e0 it asked for" : ""));
  }
  return warnings;
}

// The numerics record of summary.json: the settings that change results, each once under its
// config key's name (the World's: time step, damping, density scale, laws, threads, ...; the
// specimen's mass scaling and seed; the shear's servo), and what the shear took.
json numerics_json(const TestSpec& spec, const dem::World& w, const triaxial::ShearSummary& sh) {
  json numerics = io::numerics_json(w);
  numerics["mass_scaling_d_mm"] = spec.specimen.mass_scaling_d_m * 1e3;
  numerics["servo_relaxation"] = spec.shear.servo.relaxation;
  numerics["servo_max_wall_speed_m_per_s"] = spec.shear.servo.max_wall_speed;
  if (spec.specimen.source == SpecimenSource::Build) numerics["seed"] = spec.specimen.seed;
  numerics["max_inertial_number"] = sh.max_inertial;
  numerics["shear_steps"] = sh.steps;
  return numerics;
}

// The record of a finished shear: the test, the specimen (as run.json holds it: the same record
// for a test sheared in one go and for one resumed from a checkpoint), the numerics, the checks,
// the warnings, the provenance and the analysis of the history; summary.json is its document.
TestSummary finished_summary(const TestSpec& spec, const dem::World& w, const triaxial::ShearTest& st,
                             const json& run, SpecimenRecord specimen, double wall_time_s) {
  const triaxial::ShearSummary sh = st.summary(w);
  TestSummary s;
  s.name = spec.name;
  s.loading = spec.shear.drainage;
  s.p0 = spec.shear.p0;
  s.strain_rate = sh.strain_rate;
  s.max_inertial_number = sh.max_inertial;
  s.checks = {sh.max_abs_eps_v, sh.max_sigma3_error, sh.mean_sigma3_error, sh.max_lw_deviation};
  s.warnings = summary_warnings(spec, sh, specimen);
  s.wall_time_s = wall_time_s;
  auto res = analysis::analyze(curve_of(st.history(), spec, specimen.e0, specimen.cu));
  if (res) s.results = std::move(*res);
  else s.results_error = res.error().message;

  json& d = s.document;
  d["schema"] = labdata::summary_schema;
  d["test"] = test_json(spec, sh.strain_rate);
  d["specimen"] = specimen.document;
  d["numerics"] = numerics_json(spec, w, sh);
  d["checks"] = {{"max_abs_eps_v", sh.max_abs_eps_v},
                 {"max_sigma3_error", sh.max_sigma3_error},
                 {"mean_sigma3_error", sh.mean_sigma3_error},
                 {"max_love_weber_p_deviation", sh.max_lw_deviation}};
  d["warnings"] = s.warnings;
  d["provenance"] = run.value("provenance", json::object());
  d["wall_time_s"] = wall_time_s;
  if (!spec.origin.empty()) d["study"] = to_json(spec.origin);
  if (s.results) {
    d["results"] = analysis::to_json(*s.results);
    std::vector<double> ea, ev, q, p, e;
    for (const auto& row : st.history()) {
      ea.push_back(row.eps_a), ev.push_back(row.eps_v), q.push_back(row.q_ms), p.push_back(row.p_ms);
      e.push_back(row.e_ms);
    }
    d["results"]["critical_state_interior"] = analysis::interior_critical_state_json(ea, ev, q, p, e);
  } else {
    d["results"] = {{"status", "failed"}, {"error", s.results_error}};
  }
  s.specimen = std::move(specimen);
  return s;
}

}  // namespace

Expected<RunOutcome> run_test(const TestSpec& spec, const fs::path& dir, const RunOptions& o) {
  RunOutcome out;
  out.dir = dir;
  if (auto r = check_folder_request(spec, dir); !r) return r.error();
  if (is_finished(dir)) {
    auto s = read_summary(dir / "summary.json");
    if (!s) return s.error();
    out.status = RunOutcome::Status::AlreadyDone;
    out.summary = std::move(*s);
    return out;
  }
  const auto t_start = Clock::now();
  auto started = start_shear(spec, dir, o, t_start);
  if (!started) return started.error();
  if (started->interrupted) {
    out.status = RunOutcome::Status::Interrupted;
    return out;
  }
  dem::World& w = *started->world;
  triaxial::ShearTest& st = *started->test;
  const char generation = started->generation;
  json& run = started->run;
  // A different thread count re-partitions the thread blocks only (no neighbour rebuild), so a
  // test sheared, or resumed, at any thread count continues exactly as one at the specimen's.
  if (w.def().threads != spec.threads) w.set_threads(spec.threads);
  const double wall_before = run.value("wall_time_s", 0.0);
  const auto t_shear = Clock::now();
  Snapshotter snaps{dir / "snapshots", spec.snapshot_strains, spec.contact_network};
  if (auto r = snaps.write_due(w, st.eps_a(w)); !r) return r.error();
  ShearCheckpoint ckpt{dir, o, w, st, run, wall_before, t_shear, generation == 'a' || generation == 'b' ? generation : '\0'};
  if (!generation)
    if (auto r = ckpt.save(); !r) return r.error();

  const dem::StepProfile profile_at_start = w.profile();
  auto sheared = shear_to_end(spec, o, w, st, snaps, ckpt);
  if (!sheared) return sheared.error();
  out.final_state_hash = w.state_hash();
  out.shear_pair_rebuilds = w.profile().pair_rebuilds - profile_at_start.pair_rebuilds;
  out.shear_resorts = w.profile().resorts - profile_at_start.resorts;
  if (!*sheared) {
    out.status = RunOutcome::Status::Interrupted;
    return out;
  }

  // The specimen as run.json records it (written by this process or an earlier one).
  auto specimen = specimen_record_from_json(run.value("specimen", json()), (dir / "run.json").string() + ": specimen");
  if (!specimen) return specimen.error();
  TestSummary summary = finished_summary(spec, w, st, run, std::move(*specimen), wall_before + seconds_since(t_shear));
  if (auto r = snaps.write_pvd(); !r) return r.error();
  if (auto r = write_text_file_atomic(dir / "history.csv", triaxial::history_csv(st.history())); !r) return r.error();
  if (auto r = write_text_file_atomic(dir / "summary.json", summary.document.dump(2)); !r) return r.error();
  std::error_code ec;
  for (char g : {'a', 'b'}) fs::remove(pair_world(dir, g), ec), fs::remove(pair_state(dir, g), ec);
  fs::remove(dir / "shear.checkpoint", ec);
  fs::remove(dir / "shear.ckpt", ec);
  fs::remove(dir / "shear.state", ec);
  out.status = RunOutcome::Status::Finished;
  out.summary = std::move(summary);
  return out;
}

}  // namespace grainlab::study
