// grainlab demo: a few thousand spheres compressed in the box to 400 kPa, with per-stage
// timings and particle-steps per second. The main job of the README until the study runner
// exists; it writes a small result folder with its provenance.
#include <chrono>
#include <filesystem>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "io/provenance.hpp"
#include "core/output_dir.hpp"
#include "packing/servo_compaction.hpp"
#include "packing/text_packing.hpp"

namespace grainlab::cli {
namespace {

struct DemoOptions {
  std::size_t spheres = 3000;
  double cu = 1.5;
  int threads = default_threads;
  std::uint64_t seed = 1;
  bool json = false;
  std::string out = "runs/demo";
};

int run_demo(const DemoOptions& o) {
  namespace fs = std::filesystem;
  const fs::path dir = unused_path(o.out);
  auto made = prepare_output_dir(dir, {"demo.json", "packing.txt"});
  if (!made) {
    fmt::print(stderr, "grainlab demo: {}\n", made.error().message);
    return exit_bad_input;
  }
  packing::DenseAssemblyDef def;
  def.grading.cu = o.cu;
  def.spheres = o.spheres;
  def.seed = o.seed;
  def.world.local_damping = 0.628;
  def.world.threads = o.threads;
  // A demo, not a specimen for testing: 1 % stress tolerance and an unbalanced ratio of 2e-2
  // (the study's preparation, with 1e-3, is `grainlab prepare`).
  def.compaction.stress_tolerance = 0.01;
  def.compaction.unbalanced_tolerance = 2e-2;
  def.prep_friction = 0.1;
  def.restore_drawn_sizes = true;
  fmt::print(stderr, "demo: {} spheres (log-linear grading, d50 = 0.9 mm, Cu = {}), compressed to 400 kPa, "
                     "{} threads -> {}\n", o.spheres, o.cu, o.threads, dir.string());
  const auto t0 = std::chrono::steady_clock::now();
  auto a = packing::build_dense_assembly(def, [](std::uint64_t s, const dem::Measures& m) {
    if (s % 10000 == 0)
      fmt::print(stderr, "  servo step {:>7}  sigma = {:5.0f} {:5.0f} {:5.0f} kPa  e = {:.3f}  Z = {:.2f}  unbalanced = {:.2e}\n",
                 s, m.boundary_stress.x / 1e3, m.boundary_stress.y / 1e3, m.boundary_stress.z / 1e3, m.void_ratio,
                 m.coordination, m.unbalanced_max_ratio);
  });
  if (!a) {
    fmt::print(stderr, "grainlab demo: {}\n", a.error().message);
    return exit_failure;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const dem::World& w = a->world;
  const dem::Measures m = w.measure();
  const auto& prof = w.profile();
  double step_seconds = 0;
  for (double s : prof.seconds) step_seconds += s;
  const double ps = static_cast<double>(w.particles().size()) * static_cast<double>(prof.steps) / step_seconds;
  nlohmann::json stages;
  for (int s = 0; s < static_cast<int>(dem::Stage::Count); ++s)
    stages[dem::stage_name(static_cast<dem::Stage>(s))] = prof.seconds[s];
  nlohmann::json j = {
      {"spheres", w.particles().size()},
      {"converged", a->compaction.converged},
      {"steps", prof.steps},
      {"wall_s", wall},
      {"step_loop_s", step_seconds},
      {"particle_steps_per_s", ps},
      {"stage_seconds", stages},
      {"pair_rebuilds", prof.pair_rebuilds},
      {"void_ratio", m.void_ratio},
      {"coordination", m.coordination},
      {"coordination_no_rattlers", m.coordination_no_rattlers},
      {"unbalanced_max_ratio", m.unbalanced_max_ratio},
      {"unbalanced_mean_ratio", m.unbalanced_mean_ratio},
      {"wall_stress_kPa", {m.boundary_stress.x / 1e3, m.boundary_stress.y / 1e3, m.boundary_stress.z / 1e3}},
      {"love_weber_stress_kPa", {m.love_weber_stress(0, 0) / 1e3, m.love_weber_stress(1, 1) / 1e3,
                                 m.love_weber_stress(2, 2) / 1e3}},
      {"seed", o.seed},
      {"numerics", io::numerics_json(w)},
      {"provenance", io::provenance_json("grainlab demo")}};
  if (auto r = write_text_file_atomic(dir / "demo.json", j.dump(2) + "\n"); !r) {
    fmt::print(stderr, "grainlab demo: {}\n", r.error().message);
    return exit_failure;
  }
  if (auto r = packing::write_text_packing(w, dir / "packing.txt"); !r) {
    fmt::print(stderr, "grainlab demo: {}\n", r.error().message);
    return exit_failure;
  }
  if (o.json) {
    fmt::print("{}\n", j.dump(2));
    return exit_ok;
  }
  fmt::print("{} spheres at 400 kPa: e = {:.3f}, Z = {:.2f}, unbalanced = {:.2e}\n", w.particles().size(),
             m.void_ratio, m.coordination, m.unbalanced_max_ratio);
  fmt::print("wall stress {:.1f} {:.1f} {:.1f} kPa, Love-Weber {:.1f} {:.1f} {:.1f} kPa\n", m.boundary_stress.x / 1e3,
             m.boundary_stress.y / 1e3, m.boundary_stress.z / 1e3, m.love_weber_stress(0, 0) / 1e3,
             m.love_weber_stress(1, 1) / 1e3, m.love_weber_stress(2, 2) / 1e3);
  fmt::print("{} steps in {:.2f} s ({:.3g} particle-steps/s), {} neighbour rebuilds\n", prof.steps, step_seconds, ps,
             prof.pair_rebuilds);
  for (int s = 0; s < static_cast<int>(dem::Stage::Count); ++s)
    fmt::print("  {:<12} {:8.3f} s  {:5.1f} %\n", dem::stage_name(static_cast<dem::Stage>(s)), prof.seconds[s],
               100.0 * prof.seconds[s] / step_seconds);
  fmt::print("results in {}\n", dir.string());
  return exit_ok;
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto opts = std::make_shared<DemoOptions>();
  auto* sub = app.add_subcommand("demo", "Compress a few thousand spheres to 400 kPa and report timings");
  sub->add_option("--spheres", opts->spheres, "number of spheres")->check(CLI::Range(10, 10000000))->capture_default_str();
  sub->add_option("--cu", opts->cu, "coefficient of uniformity of the log-linear grading")->check(CLI::Range(1.0, 20.0))->capture_default_str();
  sub->add_option("--threads", opts->threads, "OpenMP threads")->check(thread_count(1))->capture_default_str();
  sub->add_option("--seed", opts->seed, "random seed")->capture_default_str();
  sub->add_flag("--json", opts->json, "print the results as one JSON document");
  sub->add_option("-o", opts->out, "result folder (a new one is made if it exists)")->capture_default_str();
  register_command(app, sub, [opts] { return run_demo(*opts); });
}

}  // namespace grainlab::cli
