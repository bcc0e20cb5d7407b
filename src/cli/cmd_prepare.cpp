// grainlab prepare CONFIG [--set key=value]... [--json] [-o DIR]: builds a specimen (SPEC §6) from
// a TOML configuration, saves it (specimen.ckpt, specimen.json, config.resolved.toml,
// packing.txt) and prints its facts. Keys: docs/specimens.md. The reading and the preparation are
// study/prepare.hpp's (shared with the Python module); this file chooses the folder and prints.
#include <cmath>
#include <filesystem>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "config/config.hpp"
#include "core/output_dir.hpp"
#include "study/prepare.hpp"

namespace grainlab::cli {
namespace {

namespace fs = std::filesystem;

struct PrepareOptions {
  std::string config;
  std::vector<std::string> sets;
  bool json = false;
  std::string out;
  std::string cache;
};

int run_prepare(const PrepareOptions& o, const std::string& command_line) {
  auto fail = [](const std::string& m, int code) {
    fmt::print(stderr, "grainlab prepare: {}\n", m);
    return code;
  };
  auto cfg = config::Config::load(o.config);
  if (!cfg) return fail(cfg.error().message, exit_bad_input);
  if (auto r = cfg->apply_overrides(o.sets); !r) return fail(r.error().message, exit_bad_input);
  auto loaded = study::read_prepare_config(*cfg, o.config, default_threads, max_threads());
  if (!loaded) return fail(loaded.error().message, exit_bad_input);
  const fs::path dir = o.out.empty() ? unused_path(fs::path("runs") / ("specimen-" + loaded->name)) : fs::path(o.out);
  auto made = prepare_output_dir(dir, study::prepare_files());
  if (!made) return fail(made.error().message, exit_bad_input);

  auto log = [](const std::string& s) { fmt::print(stderr, "{}\n", s); };
  const fs::path cache = o.cache.empty() ? dir / "cache" : fs::path(o.cache);
  auto prepared = study::prepare_and_save(*loaded, *cfg, dir, cache, command_line, log);
  if (!prepared) return fail(prepared.error().message, exit_failure);
  const auto& f = prepared->specimen.facts;
  const nlohmann::json& j = prepared->record;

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
