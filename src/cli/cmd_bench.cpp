// grainlab bench: times the step loop on a dense assembly confined at 400 kPa (the study's
// k_n, k_s, μ; ρ = 2500 kg/m³; d50 = 0.9 mm). The assembly is built once per case and seed and
// cached as a checkpoint, so repeated runs time the same state.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include <sys/resource.h>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "core/output_dir.hpp"
#include "io/provenance.hpp"
#include "control/stress_servo.hpp"
#include "schema/material.hpp"
#include "packing/servo_compaction.hpp"
#include "packing/text_packing.hpp"

namespace grainlab::cli {
namespace {

struct BenchCase {
  const char* name;
  double cu;
  std::size_t spheres;
  /// > 0: a periodic cell of tile³ copies of the cu1.1-2429 cell assembly (the scale cases:
  /// a loaded state of any size without preparing it, each copy at 400 kPa; built at every run,
  /// not cached). The copies start without contact history, like an exported packing.
  int tile = 0;
};
constexpr BenchCase bench_cases[] = {
    {"cu1.1-2429", 1.1, 2429},
    {"cu1.1-18k", 1.1, 18000},
    {"cu5-16k", 5.0, 16417},
    {"cu1.1-19k-tiled", 1.1, 2429, 2},
    {"cu1.1-1.2m-tiled", 1.1, 2429, 8},
};
constexpr const char* bench_case_names = "cu1.1-2429 | cu1.1-18k | cu5-16k | cu1.1-19k-tiled | cu1.1-1.2m-tiled";

// Peak resident memory of this process [bytes] (getrusage: the kernel's high-water mark).
double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) * 1024.0;
}

// tile³ copies of a periodic world's spheres in a cell tile times as large on each edge, with
// the same settings; the servo of the bench holds the copies at 400 kPa as it held the original.
Expected<dem::World> tiled(const dem::World& w, int tile) {
  const dem::ParticleStore& p = w.particles();
  std::vector<dem::SphereInit> s;
  s.reserve(p.size() * static_cast<std::size_t>(tile * tile * tile));
  const Mat3& h = w.cell().h;
  for (int a = 0; a < tile; ++a)
    for (int b = 0; b < tile; ++b)
      for (int c = 0; c < tile; ++c) {
        const Vec3 shift = h * Vec3{double(a), double(b), double(c)};
        for (std::size_t k = 0; k < p.size(); ++k)
          s.push_back({p.x[k] + shift, p.r[k], 1.0 / (p.inv_m[k] * (4.0 / 3.0 * std::numbers::pi * p.r[k] * p.r[k] * p.r[k])),
                       p.v[k], p.w[k]});
      }
  dem::PeriodicCell cell = w.cell();
  cell.h *= static_cast<double>(tile);
  dem::WorldDef def = w.def();
  def.density_scale = 1.0;  // the densities above are the effective ones already
  def.time_step = w.time_step();
  return dem::World::create(def, s, cell);
}

struct BenchOptions {
  std::string case_name = "cu1.1-2429";
  int threads = default_threads;
  std::uint64_t steps = 20000;
  std::uint64_t warmup_steps = 200;  ///< untimed steps before the timed loop
  bool json = false;
  bool nondeterministic = false;
  std::uint64_t seed = 1;
  std::string cache_dir = "build/bench-cache";
  std::string export_packing;
  std::string from_packing;
  std::string boundary = "walls";  ///< walls | periodic: the assembly's boundary
  std::string law = "linear";      ///< a registry law at its defaults (linear: the study's glass)
  double rolling_friction = 0;     ///< μ_r of rolling resistance in the timed loop (0: none)
  std::string out;                 ///< -o DIR: also write DIR/bench.json (never over an earlier one)
};

// The peer-comparison protocol (bench/peers): a text packing, zero velocities, no history, no
// damping, fixed walls, the study's contact law; exactly what bench/peers/liggghts_bench.in runs.
int run_peer_protocol(const BenchOptions& o) {
  auto tp = packing::read_text_packing(o.from_packing);
  if (!tp) {
    fmt::print(stderr, "grainlab bench: {}\n", tp.error().message);
    return exit_bad_input;
  }
  std::vector<dem::SphereInit> s(tp->radii.size());
  for (std::size_t k = 0; k < s.size(); ++k) s[k] = {tp->centres[k], tp->radii[k], 2500.0};
  dem::WorldDef def;
  // The study's glass-ball laws; no local damping and a fixed Δt, as the peers' inputs have.
  const schema::MaterialDef glass;
  def.particle_law = glass.particle_law;
  def.wall_law = glass.wall_law();
  def.time_step = 8.26e-8;
  def.threads = o.threads;
  def.deterministic = !o.nondeterministic;
  auto w = dem::World::create(def, s, tp->box);
  if (!w) {
    fmt::print(stderr, "grainlab bench: {}\n", w.error().message);
    return exit_bad_input;
  }
  const std::size_t contacts_start = w->measure().contacts;
  const auto t0 = std::chrono::steady_clock::now();
  if (auto r = w->step(o.steps); !r) {
    fmt::print(stderr, "grainlab bench: {}\n", r.error().message);
    return exit_failure;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const dem::Measures m = w->measure();
  nlohmann::json j = {{"code", "grainlab"}, {"particles", s.size()}, {"steps", o.steps}, {"threads", o.threads},
                      {"wall_s", secs},
                      {"particle_steps_per_s", static_cast<double>(s.size()) * static_cast<double>(o.steps) / secs},
                      {"contacts_start", contacts_start}, {"contacts", m.contacts}, {"wall_contacts", m.wall_contacts},
                      {"neighbor_pairs", w->neighbour_pairs()}, {"neighbor_builds", w->profile().pair_rebuilds},
                      {"dt_s", w->time_step()}, {"skin_m", w->skin()}};
  fmt::print("{}\n", j.dump());
  return exit_ok;
}

packing::DenseAssemblyDef assembly_def(const BenchCase& c, std::uint64_t seed, int threads, dem::Boundary boundary,
                                       const dem::ContactLaw& law) {
  packing::DenseAssemblyDef def;
  def.grading.d50_m = 0.9e-3;
  def.grading.cu = c.cu;
  def.spheres = c.spheres;
  def.seed = seed;
  schema::apply_material(schema::MaterialDef{}, def.world);  // the study's glass balls
  def.world.threads = threads;
  def.world.boundary = boundary;
  def.world.particle_law = law;
  def.world.wall_law = dem::without_rolling(dem::with_friction(law, 0.0));
  def.compaction.target_stress = 400e3;
  def.compaction.stress_tolerance = 0.01;
  def.compaction.unbalanced_tolerance = 2e-2;
  def.prep_friction = 0.1;  // denser than μ = 0.453 throughout (e ≈ 0.81), and settles faster
  // The benchmark needs a dense state held by the servo, not a specimen in equilibrium: wide
  // gradings keep a high max/mean unbalanced ratio (few-contact fines) for a long time.
  def.compaction.max_steps = 150000;
  def.restore_drawn_sizes = true;  // the benchmark's d50 is 0.9 mm
  return def;
}

// The options checked before anything is built or written: the case, the law, the -o folder.
struct BenchPlan {
  const BenchCase* bc = nullptr;
  dem::ContactLaw law;
};
std::optional<Failure> plan_bench(const BenchOptions& o, BenchPlan& p) {
  for (const auto& c : bench_cases)
    if (o.case_name == c.name) p.bc = &c;
  if (!p.bc) return Failure{exit_bad_input, fmt::format("unknown case '{}' (known: {})", o.case_name, bench_case_names)};
  if (p.bc->tile > 0 && o.boundary != "periodic")
    return Failure{exit_bad_input, fmt::format("case {} is a tiled periodic cell: give --boundary periodic", p.bc->name)};
  p.law = schema::MaterialDef{}.particle_law;  // the study's glass balls
  if (o.law != "linear") {
    auto l = dem::make_contact_law(o.law, {});
    if (!l) return Failure{exit_bad_input, "--law: " + l.error().message};
    p.law = *l;
  }
  // A folder that holds a result is refused before anything runs.
  if (!o.out.empty())
    if (auto d = prepare_output_dir(o.out, {"bench.json"}); !d) return Failure{exit_bad_input, d.error().message};
  return std::nullopt;
}

// The loaded assembly of the case: the cached one (built and cached on first use), tiled for a
// scale case; `prep_seconds` is what building and tiling took in this call.
std::optional<Failure> bench_world(const BenchOptions& o, const BenchPlan& p, std::optional<dem::World>& world,
                                   double& prep_seconds) {
  namespace fs = std::filesystem;
  const BenchCase& base = p.bc->tile > 0 ? bench_cases[0] : *p.bc;  // what is built and cached
  const dem::Boundary boundary = o.boundary == "periodic" ? dem::Boundary::Periodic : dem::Boundary::Walls;
  fs::create_directories(o.cache_dir);
  const fs::path cache = fs::path(o.cache_dir) / fmt::format("{}-seed{}{}{}-v{}.ckpt", base.name, o.seed,
                                                             o.boundary == "periodic" ? "-periodic" : "",
                                                             o.law == "linear" ? "" : "-" + o.law,
                                                             dem::checkpoint_format_version());
  if (fs::exists(cache)) {
    auto w = dem::World::load_checkpoint(cache);
    if (!w) return Failure{exit_failure, w.error().message};
    world.emplace(std::move(w.value()));
  } else {
    fmt::print(stderr, "bench: building the {} assembly (cached in {})...\n", base.name, cache.string());
    const auto t0 = std::chrono::steady_clock::now();
    auto a = packing::build_dense_assembly(assembly_def(base, o.seed, o.threads, boundary, p.law), [](std::uint64_t s, const dem::Measures& m) {
      if (s % 20000 == 0)
        fmt::print(stderr, "  step {:>8}  sigma = {:.0f} {:.0f} {:.0f} kPa  e = {:.3f}  unbalanced = {:.2e}\n", s,
                   m.boundary_stress.x / 1e3, m.boundary_stress.y / 1e3, m.boundary_stress.z / 1e3, m.void_ratio,
                   m.unbalanced_max_ratio);
    });
    if (!a) return Failure{exit_failure, a.error().message};
    prep_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (auto r = a->world.save_checkpoint(cache); !r) fmt::print(stderr, "bench: warning: {}\n", r.error().message);
    world.emplace(std::move(a->world));
  }
  if (p.bc->tile > 0) {
    const auto t0 = std::chrono::steady_clock::now();
    auto t = tiled(*world, p.bc->tile);
    if (!t) return Failure{exit_failure, fmt::format("tiling {}: {}", p.bc->name, t.error().message)};
    world.emplace(std::move(t.value()));
    prep_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return std::nullopt;
}

// The timed loop's settings on the assembly: threads, determinism, optional rolling resistance
// (switched on for the timed loop only, through the registry's key: the same state, the springs
// starting at zero, every contact paying for it) and the servo hold at 400 kPa of the loaded
// benchmark state (walls or cell: control::StressServo).
std::optional<Failure> set_up_timed_loop(const BenchOptions& o, dem::World& w) {
  w.set_threads(o.threads);
  w.set_deterministic(!o.nondeterministic);
  if (o.rolling_friction > 0) {
    dem::LawParams params = dem::contact_law_params(w.def().particle_law);
    params["rolling_friction"] = o.rolling_friction;
    auto law = dem::make_contact_law(dem::contact_law_name(w.def().particle_law), params);
    if (!law) return Failure{exit_bad_input, "--rolling-friction: " + law.error().message};
    if (auto r = w.set_particle_law(*law); !r) return Failure{exit_bad_input, "--rolling-friction: " + r.error().message};
  }
  auto servo = std::make_shared<control::StressServo>(control::StressServo::isotropic(400e3, control::ServoGains{}));
  w.clear_hooks();
  w.add_end_of_step_hook([servo](dem::World& wd) { servo->apply(wd); });
  return std::nullopt;
}

// The bench record (bench.json, --json) of the timed loop.
nlohmann::json bench_json(const BenchOptions& o, const BenchCase& bc, const dem::World& w, double secs,
                          double prep_seconds) {
  const dem::Measures m = w.measure();
  const double n = static_cast<double>(w.particles().size());
  nlohmann::json j = {{"case", bc.name},
                      {"particles", w.particles().size()},
                      {"boundary", dem::to_string(w.def().boundary)},
                      {"law", dem::contact_law_name(w.def().particle_law)},
                      {"rolling_friction", dem::rolling_resistance(w.def().particle_law).mu_r},
                      {"steps", o.steps},
                      {"warmup_steps", o.warmup_steps},
                      {"threads", o.threads},
                      {"deterministic", w.def().deterministic},
                      {"contacts", m.contacts},
                      {"wall_contacts", m.wall_contacts},
                      {"neighbour_pairs", w.neighbour_pairs()},
                      {"dt_s", w.time_step()},
                      {"wall_s", secs},
                      {"particle_steps_per_s", n * static_cast<double>(o.steps) / secs},
                      {"pair_rebuilds", w.profile().pair_rebuilds},
                      {"state_hash", fmt::format("{:016x}", w.state_hash())},  // same input, same bits
                      {"void_ratio", m.void_ratio},
                      {"coordination", m.coordination},
                      {"wall_stress_kPa", {m.boundary_stress.x / 1e3, m.boundary_stress.y / 1e3, m.boundary_stress.z / 1e3}},
                      {"preparation_s", prep_seconds},
                      {"peak_rss_MiB", peak_rss_bytes() / (1024.0 * 1024.0)},
                      {"peak_rss_bytes_per_sphere", peak_rss_bytes() / n},
                      {"provenance", io::provenance_json("grainlab bench")}};
  nlohmann::json stages;
  for (int s = 0; s < static_cast<int>(dem::Stage::Count); ++s)
    stages[dem::stage_name(static_cast<dem::Stage>(s))] = w.profile().seconds[s];
  j["stage_seconds"] = stages;
  return j;
}

void print_bench(const BenchOptions& o, const BenchCase& bc, const dem::World& w, double secs) {
  const dem::Measures m = w.measure();
  const double n = static_cast<double>(w.particles().size());
  fmt::print("case {}{}{}{}: {} spheres, {} contacts + {} wall contacts, dt = {:.3g} s, {} threads{}\n", bc.name,
             w.periodic() ? " (periodic cell)" : "", o.law == "linear" ? "" : ", " + o.law,
             o.rolling_friction > 0 ? fmt::format(", rolling mu_r = {}", o.rolling_friction) : "",
             w.particles().size(), m.contacts, m.wall_contacts, w.time_step(), o.threads,
             w.def().deterministic ? " (deterministic)" : "");
  fmt::print("{} steps in {:.3f} s: {:.3g} particle-steps/s\n", o.steps, secs, n * static_cast<double>(o.steps) / secs);
  for (int s = 0; s < static_cast<int>(dem::Stage::Count); ++s)
    fmt::print("  {:<18} {:6.1f} %\n", dem::stage_name(static_cast<dem::Stage>(s)), 100.0 * w.profile().seconds[s] / secs);
}

int run_bench(const BenchOptions& o) {
  if (!o.from_packing.empty()) return run_peer_protocol(o);
  auto fail = [](const Failure& f) {
    fmt::print(stderr, "grainlab bench: {}\n", f.message);
    return f.code;
  };
  BenchPlan plan;
  if (auto f = plan_bench(o, plan)) return fail(*f);
  double prep_seconds = 0;
  std::optional<dem::World> world;
  if (auto f = bench_world(o, plan, world, prep_seconds)) return fail(*f);
  dem::World& w = *world;
  if (!o.export_packing.empty())
    if (auto r = packing::write_text_packing(w, o.export_packing); !r) return fail({exit_failure, r.error().message});
  if (auto f = set_up_timed_loop(o, w)) return fail(*f);
  // Warm-up (first rebuild after the thread change, caches), then the timed loop.
  if (auto r = w.step(o.warmup_steps); !r) return fail({exit_failure, r.error().message});
  w.reset_profile();
  const auto t0 = std::chrono::steady_clock::now();
  if (auto r = w.step(o.steps); !r) return fail({exit_failure, r.error().message});
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json j = bench_json(o, *plan.bc, w, secs, prep_seconds);
  if (!o.out.empty())
    if (auto r = write_text_file_atomic(std::filesystem::path(o.out) / "bench.json", j.dump(2) + "\n"); !r)
      return fail({exit_failure, r.error().message});
  if (o.json) fmt::print("{}\n", j.dump(2));
  else print_bench(o, *plan.bc, w, secs);
  return exit_ok;
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto opts = std::make_shared<BenchOptions>();
  auto* sub = app.add_subcommand("bench", "Time the DEM step loop on a dense assembly confined at 400 kPa");
  sub->add_option("--case", opts->case_name, bench_case_names)->capture_default_str();
  sub->add_option("--threads", opts->threads, "OpenMP threads")->check(thread_count(1))->capture_default_str();
  sub->add_option("--steps", opts->steps, "timed steps")->check(CLI::PositiveNumber)->capture_default_str();
  sub->add_option("--warmup-steps", opts->warmup_steps,
                  "untimed steps before the timed loop (0: time from the first step, rebuild included)")
      ->check(CLI::Range(0.0, 1e9))  // an unsigned option would take "-5" as 2^64 − 5
      ->capture_default_str();
  sub->add_option("--seed", opts->seed, "seed of the assembly")->capture_default_str();
  sub->add_flag("--json", opts->json, "print the results as one JSON document");
  sub->add_option("-o,--output", opts->out, "also write the results to DIR/bench.json (refused if it exists)");
  sub->add_flag("--nondeterministic", opts->nondeterministic,
                "block-scatter force accumulation: reproducible only at a fixed thread count");
  sub->add_option("--boundary", opts->boundary, "walls | periodic: the assembly in a wall box or a periodic cell")
      ->check(CLI::IsMember({"walls", "periodic"}))
      ->capture_default_str();
  sub->add_option("--law", opts->law, "contact law of the assembly at the registry's defaults (linear: the study's glass)")
      ->check(CLI::IsMember(dem::contact_law_names()))
      ->capture_default_str();
  sub->add_option("--rolling-friction", opts->rolling_friction,
                  "rolling resistance mu_r in the timed loop (0: none), on the same cached assembly")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  sub->add_option("--cache", opts->cache_dir, "folder for the cached assemblies")->capture_default_str();
  sub->add_option("--export-packing", opts->export_packing, "also write the assembly as a text packing (x y z r)");
  sub->add_option("--from-packing", opts->from_packing,
                  "peer protocol: time this text packing from rest, undamped, fixed walls, dt = 8.26e-8 s "
                  "(what bench/peers/liggghts_bench.sh runs); prints one JSON line")
      ->check(CLI::ExistingFile);
  register_command(app, sub, [opts] { return run_bench(*opts); });
}

}  // namespace grainlab::cli
