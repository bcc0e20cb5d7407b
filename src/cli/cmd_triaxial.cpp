// grainlab triaxial: one CIDC or CIUC test, on a saved specimen (--specimen CKPT), an imported
// "x y z r" packing (--packing FILE, re-consolidated to p0' first), or a specimen built on the fly
// from a grading. The options become a one-test study file (docs/triaxial.md), so every key can
// also be given with --set, e.g. --set materials.m.mu=0.3 --set tests.triaxial.final_strain=0.1.
#include <cstdio>
#include <filesystem>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "config/config.hpp"
#include "core/hash.hpp"
#include "core/output_dir.hpp"
#include "schema/material.hpp"
#include "schema/outputs.hpp"
#include "study/interrupt.hpp"
#include "study/study.hpp"

namespace grainlab::cli {
namespace {

// The material's defaults are the schema's (a study's [materials.NAME] without keys): the study's
// glass balls, never restated here.
const schema::MaterialDef kDefaultMaterial{};
double default_law_value(const char* key) {
  return std::get<double>(dem::contact_law_params(kDefaultMaterial.particle_law).at(key));
}

struct TriaxialArgs {
  std::string specimen, packing;
  double cu = 1.1, d50_mm = 0.9;
  long spheres = 500;
  long seed = 1;
  double prep_friction = -1, mass_scaling_d_mm = 0;
  double e0 = -1, relative_density = -1;  ///< the state of a built specimen (< 0: not given)
  std::string method;                     ///< friction | study | growth (default: friction with a state, else growth)
  std::string boundary = "walls";         ///< walls | periodic
  std::string cache;
  std::string type = "CIUC";
  double p0_kpa = 400, rate = 0, inertial = 0, final_strain = 0.20, output_interval = 0.002;
  double kn = default_law_value("kn_N_per_m"), ks = default_law_value("ks_N_per_m"), mu = default_law_value("mu");
  double mu_wall = kDefaultMaterial.mu_wall, damping = kDefaultMaterial.damping;
  double density = kDefaultMaterial.density_kg_per_m3, density_scale = kDefaultMaterial.density_scale;
  double unbalanced_tolerance = 1e-3;
  std::vector<double> snapshots = schema::OutputsDef{}.snapshot_strains;
  bool contacts = false;
  int threads = default_threads;
  std::vector<std::string> sets;
  std::string out;  ///< empty: grainlab-runs/triaxial-<hash of the request>
  bool resume = false, force = false, json = false;
};

// The test the options describe, as the study of one test that grainlab study would read (the
// same reader checks it, so an option and a study key can never disagree): each key is set
// directly, and a message about it names its option.
config::Config as_study(const TriaxialArgs& a) {
  config::Config c = config::Config::empty("grainlab triaxial options");
  auto from = [](const char* flag) { return std::string(flag); };
  c.set("study.name", std::string("triaxial"), from("(the study of one test)"));
  c.set("study.jobs", std::int64_t{1}, from("(the study of one test)"));
  c.set("materials.m.density_kg_per_m3", a.density, from("--density"));
  c.set("materials.m.kn_N_per_m", a.kn, from("--kn"));
  c.set("materials.m.ks_N_per_m", a.ks, from("--ks"));
  c.set("materials.m.mu", a.mu, from("--mu"));
  c.set("materials.m.mu_wall", a.mu_wall, from("--mu-wall"));
  c.set("materials.m.damping", a.damping, from("--damping"));
  c.set("materials.m.density_scale", a.density_scale, from("--density-scale"));
  c.set("gradings.g.cu", a.cu, from("--cu"));
  c.set("gradings.g.d50_mm", a.d50_mm, from("--d50-mm"));
  const std::string sp = "specimens.s.";
  c.set(sp + "grading", std::string("g"), from("(the grading of --cu, --d50-mm)"));
  c.set(sp + "material", std::string("m"), from("(the material of --kn, --ks, --mu, ...)"));
  c.set(sp + "spheres", static_cast<std::int64_t>(a.spheres), from("--spheres"));
  c.set(sp + "seed", static_cast<std::int64_t>(a.seed), from("--seed"));
  c.set(sp + "prep_friction", a.prep_friction, from("--prep-friction"));
  c.set(sp + "mass_scaling_d_mm", a.mass_scaling_d_mm, from("--mass-scaling-d-mm"));
  if (a.e0 >= 0) c.set(sp + "e0", a.e0, from("--e0"));
  if (a.relative_density >= 0) c.set(sp + "relative_density", a.relative_density, from("--relative-density"));
  if (!a.method.empty()) c.set(sp + "method", a.method, from("--method"));
  if (a.boundary != "walls") c.set(sp + "boundary", a.boundary, from("--boundary"));  // walls: the default, unset
  if (!a.specimen.empty()) c.set(sp + "checkpoint", a.specimen, from("--specimen"));
  if (!a.packing.empty()) c.set(sp + "packing", a.packing, from("--packing"));
  c.set("consolidation.unbalanced_tolerance", a.unbalanced_tolerance, from("--unbalanced-tolerance"));
  c.set("shear.p0_kPa", a.p0_kpa, from("--p0-kPa"));
  c.set("shear.final_strain", a.final_strain, from("--final-strain"));
  c.set("shear.output_interval", a.output_interval, from("--output-interval"));
  if (a.inertial > 0) c.set("shear.inertial_number", a.inertial, from("--inertial-number"));
  else c.set("shear.strain_rate_per_s", a.rate > 0 ? a.rate : 1.0, from("--rate"));
  c.set("outputs.snapshots", a.snapshots, from("--snapshots"));
  c.set("outputs.contact_network", a.contacts, from("--contacts"));
  c.set("tests.triaxial.index", std::int64_t{1}, from("(the study of one test)"));
  c.set("tests.triaxial.specimen", std::string("s"), from("(the study of one test)"));
  c.set("tests.triaxial.loading", a.type, from("--type"));
  return c;
}

std::filesystem::path default_run_dir(const nlohmann::json& request) {
  const std::string text = request.dump();
  StateHasher h;
  h.add_bytes(text.data(), text.size());
  return std::filesystem::path("grainlab-runs") / fmt::format("triaxial-{:012x}", h.value() >> 16);
}

int run_triaxial(const TriaxialArgs& a) {
  if (!a.specimen.empty() && !a.packing.empty()) {
    fmt::print(stderr, "grainlab triaxial: give --specimen or --packing, not both\n");
    return exit_bad_input;
  }
  if (a.e0 >= 0 && a.relative_density >= 0) {
    fmt::print(stderr, "grainlab triaxial: give --e0 or --relative-density, not both\n");
    return exit_bad_input;
  }
  if (a.rate > 0 && a.inertial > 0) {
    fmt::print(stderr, "grainlab triaxial: give --rate or --inertial-number, not both\n");
    return exit_bad_input;
  }
  config::Config cfg = as_study(a);
  if (auto r = cfg.apply_overrides(a.sets); !r) {
    fmt::print(stderr, "grainlab triaxial: {}\n", r.error().message);
    return exit_bad_input;
  }
  auto def = study::parse_study(cfg);
  if (!def) {
    fmt::print(stderr, "grainlab triaxial: {}\n", def.error().message);
    return exit_bad_input;
  }
  for (const auto& n : def->notes) fmt::print(stderr, "grainlab triaxial: note: {}\n", n);
  // Without -o the folder is named by what is asked (a hash of the test's request): the same
  // request finds its own run again (done, or to --resume), a different one gets another folder.
  std::filesystem::path dir = a.out.empty() ? default_run_dir(def->tests.front().request) : std::filesystem::path(a.out);
  if (a.force && std::filesystem::exists(dir)) dir = unused_path(dir);
  if (auto r = study::check_folder_request(def->tests.front(), dir); !r) {
    fmt::print(stderr, "grainlab triaxial: {}\n", r.error().message);
    return exit_bad_input;
  }
  if (a.out.empty()) fmt::print(stderr, "grainlab triaxial: run folder {}\n", dir.string());
  // A state target (D_r) is resolved against the grading's index void ratios, cached in
  // <run>/cache unless --cache names a shared folder.
  study::StudyOptions so;
  so.stop = study::install_stop_handler();
  so.progress = [](const study::Progress& p) { fmt::print(stderr, "{}\n", study::format_progress(p)); };
  so.cache_dir = a.cache.empty() ? dir / "cache" : std::filesystem::path(a.cache);
  auto resolved = study::resolve_specimen_states(*def, so.cache_dir, a.threads, so);
  if (!resolved) {
    fmt::print(stderr, "grainlab triaxial: {}\n", resolved.error().message);
    return exit_failure;
  }
  if (so.stop->load()) {
    fmt::print(stderr, "grainlab triaxial: interrupted while measuring the index void ratios (nothing cached for "
                       "the unfinished computation)\n");
    return exit_failure;
  }
  study::TestSpec spec = resolved->front();
  spec.threads = a.threads;
  spec.command_line = "grainlab triaxial";
  if (study::is_finished(dir)) {
    fmt::print(stderr, "grainlab triaxial: {} holds a finished test (not recomputed; --force runs it again in a new folder)\n",
               dir.string());
  }
  study::RunOptions o;
  o.resume = a.resume;
  o.stop = study::install_stop_handler();
  o.progress = [](const study::Progress& p) { fmt::print(stderr, "{}\n", study::format_progress(p)); };
  auto r = study::run_test(spec, dir, o);
  if (!r) {
    fmt::print(stderr, "grainlab triaxial: {}\n", r.error().message);
    return exit_failure;
  }
  if (r->status == study::RunOutcome::Status::Interrupted) {
    if (study::is_interrupted(dir))
      fmt::print(stderr, "grainlab triaxial: interrupted; checkpoint in {}: continue with --resume -o {}\n", dir.string(),
                 dir.string());
    else
      fmt::print(stderr, "grainlab triaxial: interrupted during the preparation, before the specimen was saved: "
                         "nothing to continue from; the same command prepares it again\n");
    return exit_failure;
  }
  const study::TestSummary& s = r->summary;
  for (const auto& w : s.warnings) fmt::print(stderr, "warning: {}\n", w);
  if (a.json) {
    fmt::print("{}\n", s.document.dump(2));
  } else {
    fmt::print("{} {}: N = {}, e0 = {:.4f}, rate = {:.3g} /s, max I = {:.2e}, wall time {:.0f} s\n", s.name,
               triaxial::to_string(s.loading), s.specimen.n_spheres, s.specimen.e0, s.strain_rate,
               s.max_inertial_number, s.wall_time_s);
    fmt::print("checks: max |eps_v| = {:.2e}, sigma3 error max {:.2f} % mean {:.2f} %, Love-Weber p' deviation max {:.2f} %\n",
               s.checks.max_abs_eps_v, 100 * s.checks.max_sigma3_error, 100 * s.checks.mean_sigma3_error,
               100 * s.checks.max_love_weber_p_deviation);
    // The results' own objects, as summary.json holds them (what a reader of the file sees).
    const auto& res = s.document.at("results");
    for (const auto& [key, label] : {std::pair{"q_s", "q_s"}, std::pair{"phase_transformation", "phase transformation"},
                                     std::pair{"critical_state", "critical state"}})
      if (res.contains(key)) fmt::print("{}: {}\n", label, res.at(key).dump());
    fmt::print("folder: {}\n", dir.string());
  }
  return exit_ok;
}

}  // namespace

void add_triaxial_command(CLI::App& app) {
  auto a = std::make_shared<TriaxialArgs>();
  auto* sub = app.add_subcommand("triaxial", "Run one triaxial test (CIDC or CIUC)");
  sub->add_option("--specimen", a->specimen, "A saved specimen (World checkpoint, e.g. a run's specimen.ckpt)")
      ->check(CLI::ExistingFile);
  sub->add_option("--packing", a->packing, "An 'x y z r' text packing (re-consolidated to p0' first)")
      ->check(CLI::ExistingFile);
  sub->add_option("--cu", a->cu, "Built specimen: Cu of the log-linear grading")->capture_default_str();
  sub->add_option("--d50-mm", a->d50_mm, "Built specimen: d50 [mm]")->capture_default_str();
  sub->add_option("--spheres", a->spheres, "Built specimen: number of spheres")->capture_default_str();
  sub->add_option("--seed", a->seed, "Built specimen: seed")->capture_default_str();
  sub->add_option("--prep-friction", a->prep_friction, "Built specimen: friction during radius growth (< 0: mu)")->capture_default_str();
  sub->add_option("--e0", a->e0, "Built specimen: void ratio at p0' to prepare to (friction-adjusted)")
      ->check(CLI::Range(1e-6, 3.0));
  sub->add_option("--relative-density", a->relative_density,
                  "Built specimen: relative density D_r in [0, 1] against the grading's own index void ratios")
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--boundary", a->boundary,
                  "Built specimen: walls (a box of six rigid walls) or periodic (a periodic cell of the same "
                  "initial shape, no walls; docs/periodic_cell.md)")
      ->check(CLI::IsMember({"walls", "periodic"}))
      ->capture_default_str();
  sub->add_option("--method", a->method, "Built specimen: friction, study or growth (default: friction when a state is "
                                         "given, else growth)")
      ->check(CLI::IsMember({"friction", "study", "growth"}));
  sub->add_option("--cache", a->cache, "Folder of cached index void ratios (default RUN/cache)");
  sub->add_option("--mass-scaling-d-mm", a->mass_scaling_d_mm, "Spheres below this diameter get its mass (0 = off)")->capture_default_str();
  sub->add_option("--type", a->type, "CIDC or CIUC")->check(CLI::IsMember({"CIDC", "CIUC"}))->capture_default_str();
  sub->add_option("--p0-kPa", a->p0_kpa, "Isotropic consolidation stress p0' [kPa]")->capture_default_str();
  sub->add_option("--rate", a->rate, "Axial strain rate [1/s] (> 0; default 1)")->check(positive_number());
  sub->add_option("--inertial-number", a->inertial, "Target inertial number at p0' (> 0; instead of --rate)")->check(positive_number());
  sub->add_option("--final-strain", a->final_strain, "Final axial strain [-]")->capture_default_str();
  sub->add_option("--output-interval", a->output_interval, "Axial strain between history rows [-]")->capture_default_str();
  sub->add_option("--kn", a->kn, "Normal contact stiffness [N/m]")->capture_default_str();
  sub->add_option("--ks", a->ks, "Tangential contact stiffness [N/m]")->capture_default_str();
  sub->add_option("--mu", a->mu, "Sphere friction coefficient")->capture_default_str();
  sub->add_option("--mu-wall", a->mu_wall, "Wall friction coefficient")->capture_default_str();
  sub->add_option("--damping", a->damping, "Local damping coefficient")->capture_default_str();
  sub->add_option("--density", a->density, "Solid density [kg/m3]")->capture_default_str();
  sub->add_option("--density-scale", a->density_scale, "Uniform density scaling factor (recorded)")->capture_default_str();
  sub->add_option("--unbalanced-tolerance", a->unbalanced_tolerance, "Consolidation: unbalanced ratio tolerance")->capture_default_str();
  sub->add_option("--snapshots", a->snapshots, "Axial strains of the VTP snapshots")->capture_default_str();
  sub->add_flag("--contacts", a->contacts, "Also write the contact force network");
  sub->add_option("--threads", a->threads, "Threads for this test")->check(thread_count(1))->capture_default_str();
  sub->add_option("--set", a->sets, "Override a key of the one-test study file (repeatable)");
  sub->add_option("-o,--output", a->out, "Run folder (default grainlab-runs/triaxial-<hash of the inputs>)");
  sub->add_flag("--resume", a->resume, "Continue an interrupted test in the folder");
  sub->add_flag("--force", a->force, "Run again in a new folder even if the folder holds a finished test");
  sub->add_flag("--json", a->json, "Print summary.json on stdout");
  register_command(app, sub, [a] { return run_triaxial(*a); });
}

}  // namespace grainlab::cli
