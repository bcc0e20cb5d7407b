#include "packing/specimen.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/eta.hpp"
#include "control/stop_rules.hpp"
#include "core/output_dir.hpp"
#include "dem/region_measures.hpp"
#include "grading/sampler.hpp"
#include "packing/random_placement.hpp"

namespace grainlab::packing {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void say(const Logger& log, const std::string& s) {
  if (log) log(s);
}

double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// The placed cloud every preparation of one specimen starts from.
struct Cloud {
  std::vector<dem::SphereInit> spheres;  // placement radii
  dem::WallBox box;
  double size_scale = 1;                 // drawn sizes → final sizes (sizing a)
  grading::SampleReport sample;          // drawn diameters (before the size scale)
};

Expected<Cloud> make_cloud(const grading::GradingCurve& curve, std::size_t n, double e0, Sizing sizing,
                           double box_length, double phi_place, double density, std::uint64_t seed,
                           double mass_scaling_d = 0) {
  if (n < 2) return make_error("spheres: expected at least 2, got {}", n);
  if (!(e0 > 0 && e0 < 3)) return make_error("e0: expected a number in (0, 3), got {}", e0);
  if (!(phi_place > 0.01 && phi_place < 0.45))
    return make_error("placement solid fraction: expected a number in (0.01, 0.45), got {}", phi_place);
  if (1.0 / (1.0 + e0) <= phi_place)
    return make_error("placement solid fraction {} is not below the target's {:.4f}", phi_place, 1.0 / (1.0 + e0));
  Cloud c;
  c.sample = grading::sample_specimen(curve, n, seed);
  double vs = 0;
  for (double d : c.sample.diameters_m) vs += sphere_volume(0.5 * d);
  double L;
  if (sizing == Sizing::Box) {
    if (!(box_length > 0)) return make_error("box length: expected a number > 0, got {}", box_length);
    L = box_length;
    c.size_scale = std::cbrt(L * L * L / (1.0 + e0) / vs);
  } else {
    L = std::cbrt(vs * (1.0 + e0));
    c.size_scale = 1;
  }
  c.box.lo = {0, 0, 0};
  c.box.hi = {L, L, L};
  // Placement radii: final radii × k, k³ = φ_place (1 + e0).
  const double k = c.size_scale * std::cbrt(phi_place * (1.0 + e0));
  std::vector<double> radii(n);
  for (std::size_t i = 0; i < n; ++i) radii[i] = 0.5 * c.sample.diameters_m[i] * k;
  auto centres = place_randomly(radii, c.box, PlacementDef{.seed = seed});
  if (!centres) return centres.error();
  c.spheres.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    // Optional mass scaling of the fines (an explicit, recorded option): a sphere whose final
    // diameter is below d_ref gets the mass of a sphere of diameter d_ref.
    const double d_final = c.sample.diameters_m[i] * c.size_scale;
    const double rho = mass_scaling_d > 0 && d_final < mass_scaling_d ? density * std::pow(mass_scaling_d / d_final, 3)
                                                                     : density;
    c.spheres[i] = {(*centres)[i], radii[i], rho};
  }
  return c;
}


// What a compaction phase is aiming at, for its progress lines: a log that shows only where a
// run is leaves the reader guessing how far it has to go.
std::string servo_goal(double target_stress, const CompactionDef& d) {
  return fmt::format("(goal {:.0f} kPa ±{:.1f} %, unbalanced ≤ {:.0e}; cap {} steps)", target_stress / 1e3,
                     100 * d.stress_tolerance, d.unbalanced_tolerance, d.max_steps);
}

// The goal, step cap and ETA (core/eta.hpp) of the servo phase now running, for its progress
// lines. tick() is called at every check of a phase, so that a phase's clock starts with it (a
// new phase: its name changes or its step count falls); it returns text only when asked to print.
// The growth has no ETA: its stress rises steeply near jamming, with no trend to extrapolate.
class ServoProgress {
 public:
  std::string tick(const char* phase, std::uint64_t s, const dem::Measures& m, double target, const CompactionDef& d,
                   bool print) {
    if (phase_ != phase || s < s_last_) {
      phase_ = phase;
      t0_ = Clock::now();
      s0_ = s;
      eta_ = PhaseEta(d.max_steps > s ? d.max_steps - s : 0);
    }
    s_last_ = s;
    if (!print) return {};
    if (phase_ == "growth") return servo_goal(target, d);
    double worst = 0;
    for (double sg : {m.boundary_stress.x, m.boundary_stress.y, m.boundary_stress.z})
      worst = std::max(worst, std::abs(sg - target) / target);
    eta_.update(s - s0_, seconds_since(t0_), {worst / d.stress_tolerance, m.unbalanced_max_ratio / d.unbalanced_tolerance});
    return fmt::format("{} {}", servo_goal(target, d), eta_.text());
  }

 private:
  std::string phase_;
  std::uint64_t s0_ = 0, s_last_ = 0;
  Clock::time_point t0_{};
  PhaseEta eta_{0};
};

// Bracketed secant (Illinois) on g(x) = e0(x) − target, g increasing in x.
struct RootState {
  bool have_lo = false, have_hi = false;
  double x_lo = 0, g_lo = 0, x_hi = 0, g_hi = 0;
  int side = 0;  // Illinois: which end was kept last
  void add(double x, double g) {
    if (g < 0) {
      if (!have_lo || x > x_lo) {
        if (have_lo && side == -1) g_hi *= 0.5;  // lo replaced twice: halve the kept end
        x_lo = x, g_lo = g, have_lo = true, side = -1;
      }
    } else {
      if (!have_hi || x < x_hi) {
        if (have_hi && side == +1) g_lo *= 0.5;
        x_hi = x, g_hi = g, have_hi = true, side = +1;
      }
    }
  }
  bool bracketed() const { return have_lo && have_hi; }
  double next() const {
    const double x = x_lo - g_lo * (x_hi - x_lo) / (g_hi - g_lo);
    const double lo = std::min(x_lo, x_hi), hi = std::max(x_lo, x_hi);
    if (!(x > lo && x < hi)) return 0.5 * (x_lo + x_hi);
    return x;
  }
};

std::string temp_checkpoint_path() {
  static std::atomic<int> counter{0};
  return (std::filesystem::temp_directory_path() /
          fmt::format("grainlab_prep_{}_{}_{}.ckpt", static_cast<long>(::getpid()),
                      Clock::now().time_since_epoch().count(), counter++))
      .string();
}

void fill_facts(SpecimenFacts& f, const dem::World& w, const SpecimenDef& def, const Cloud& c) {
  const dem::Measures m = w.measure();
  std::vector<double> d(w.particles().size());
  for (std::size_t k = 0; k < d.size(); ++k) d[k] = 2.0 * w.particles().r[k];
  f.realised = grading::realised_characteristics(d);
  const auto tc = def.grading.characteristics();
  f.target_d50 = tc.d50 * c.size_scale;
  f.target_cu = tc.cu;
  f.max_passing_error = c.sample.max_passing_error;
  f.size_scale = c.size_scale;
  f.boundary = std::string(dem::to_string(w.def().boundary));
  f.box_lengths = {control::boundary_length(w, 0), control::boundary_length(w, 1), control::boundary_length(w, 2)};
  f.wall_stress = m.boundary_stress;
  f.love_weber_diagonal = {m.love_weber_stress(0, 0), m.love_weber_stress(1, 1), m.love_weber_stress(2, 2)};
  f.p = (m.boundary_stress.x + m.boundary_stress.y + m.boundary_stress.z) / 3.0;
  f.coordination = m.coordination;
  f.coordination_no_rattlers = m.coordination_no_rattlers;
  f.rattlers = m.rattlers;
  f.sliding_fraction = m.sliding_fraction;
  f.unbalanced_max_ratio = m.unbalanced_max_ratio;
  f.unbalanced_mean_ratio = m.unbalanced_mean_ratio;
  f.e0 = m.void_ratio;
  const MeasurementSphere ms = measurement_sphere(w);
  f.measurement_sphere_radius = ms.radius;
  f.e_measurement_sphere = ms.void_ratio;
  f.time_step = w.time_step();
  f.threads = w.def().threads;
  f.spheres = w.particles().size();
}

}  // namespace

MeasurementSphere measurement_sphere(const dem::World& w) {
  const dem::SphereRegion region = dem::central_sphere_region(w);
  MeasurementSphere ms;
  if (region.radius > 0) ms = {region.radius, dem::porosity_in_sphere(w, region.centre, region.radius).void_ratio};
  return ms;
}

Expected<PrepMethod> parse_prep_method(std::string_view name) {
  if (name == "study") return PrepMethod::Study;
  if (name == "friction" || name == "friction-adjusted") return PrepMethod::FrictionAdjusted;
  return make_error("unknown preparation method '{}' (expected \"study\" or \"friction\")", name);
}
std::string_view prep_method_name(PrepMethod m) {
  return m == PrepMethod::Study ? "study" : "friction";
}

double relative_density(double e, double e_max, double e_min) { return (e_max - e) / (e_max - e_min); }

SizeCheck check_size(double side, double d_max, double d50, const SizeRule& rule) {
  SizeCheck c;
  c.box_over_d_max = d_max > 0 ? side / d_max : 0;
  c.box_over_d50 = d50 > 0 ? side / d50 : 0;
  c.representative = c.box_over_d_max >= rule.min_box_over_d_max && c.box_over_d50 >= rule.min_box_over_d50;
  return c;
}

std::size_t spheres_for_size_rule(double d_max, double d50, double mean_volume, double e, const SizeRule& rule) {
  const double side = std::max(rule.min_box_over_d_max * d_max, rule.min_box_over_d50 * d50);
  return static_cast<std::size_t>(std::ceil(side * side * side / (1.0 + e) / mean_volume));
}

Expected<std::uint64_t> expand_to_void_ratio(dem::World& world, double e_target, double rate,
                                             std::optional<double> snapshot_at,
                                             const std::function<Expected<void>(dem::World&)>& on_snapshot) {
  if (!(rate > 0 && rate < 0.1)) return make_error("expansion rate: expected a number in (0, 0.1), got {}", rate);
  const double V = world.volume();
  double vs = world.measure().solid_volume;
  const double vs_target = V / (1.0 + e_target);
  if (vs_target < vs * (1 - 1e-12))
    return make_error("expansion: the cloud (e = {:.4f}) is already denser than e_pre = {:.4f}", V / vs - 1, e_target);
  bool snapped = false;
  std::uint64_t steps = 0;
  const double g3 = std::pow(1.0 + rate, 3);
  while (vs < vs_target * (1 - 1e-15)) {
    if (snapshot_at && !snapped && V / vs - 1 <= *snapshot_at) {
      snapped = true;
      if (on_snapshot)
        if (auto r = on_snapshot(world); !r) return r.error();
    }
    const double factor = vs * g3 >= vs_target ? std::cbrt(vs_target / vs) : 1.0 + rate;
    if (auto r = world.scale_radii(factor); !r) return r.error();
    vs *= factor * factor * factor;
    if (auto r = world.step(); !r) return r.error();
    ++steps;
  }
  return steps;
}


Expected<FrictionCompactionReport> compact_with_friction(dem::World& world, double mu_prep, double stress,
                                                 const control::GrowthDef& growth, const CompactionDef& prep_phase,
                                                 const CompactionDef& compaction,
                                                 const CompactionProgress& progress) {
  const dem::ContactLaw test_law = world.def().particle_law;
  if (auto r = world.set_particle_law(dem::with_friction(test_law, mu_prep)); !r) return r.error();
  control::GrowthDef g = growth;
  g.target_stress = stress;
  if (!g.stop) g.stop = compaction.stop;  // an interruption ends the growth as it ends the compaction
  // The growth is arrested too where it passes the target: a wide grading compacted with a
  // small μ_prep passes e0 before the stress reaches p0' (Table 2 test 4: e = 0.5305 < 0.539
  // at the end of a μ_prep = 0.05 growth), and growing on would only take the trial denser.
  g.stop_void_ratio = prep_phase.stop_void_ratio;
  auto grown = control::grow_to_stress(world, g);
  if (!grown) return grown.error();
  const dem::Measures after_growth = world.measure();
  if (progress) progress("growth", *grown, after_growth);
  const bool growth_arrested = prep_phase.stop_void_ratio > 0 && after_growth.void_ratio <= prep_phase.stop_void_ratio;
  auto report = [&](const char* phase) {
    return [&progress, phase](std::uint64_t s, const dem::Measures& m) {
      if (progress) progress(phase, s, m);
    };
  };
  CompactionReport first;
  if (growth_arrested) {
    first.stopped_at_void_ratio = true;
  } else {
    CompactionDef c1 = prep_phase;
    c1.target_stress = stress;
    auto c = control::consolidate(world, c1, report("servo"));
    if (!c) return c.error();
    first = *c;
  }
  const double e_at_restore = world.measure().void_ratio;
  if (auto r = world.set_particle_law(test_law); !r) return r.error();
  CompactionDef c2 = compaction;
  c2.target_stress = stress;
  auto second = control::consolidate(world, c2, report("servo-restored"));
  if (!second) return second.error();
  second->steps += first.steps + *grown;
  second->wall_seconds += first.wall_seconds;
  second->stopped_at_void_ratio = first.stopped_at_void_ratio;  // the μ_prep phase was arrested
  FrictionCompactionReport out;
  static_cast<CompactionReport&>(out) = std::move(*second);
  out.void_ratio_at_restore = e_at_restore;
  return out;
}

namespace {

// One preparation of a specimen to a target e0 (prepare_specimen): the placed cloud, the trials
// (each a compaction from the shared loose start, with its own e_pre or μ_prep), the root search
// over them, and the best trial kept. The loose start is saved once to a temporary checkpoint
// that every later trial starts from.
class Preparation {
 public:
  Preparation(const SpecimenDef& d, const Logger& logger, Cloud placed)
      : def(d), log(logger), cloud(std::move(placed)), ckpt(temp_checkpoint_path()), guard{ckpt} {
    comp = def.compaction;
    comp.target_stress = def.p0;
    mu_test = dem::friction(def.world.particle_law);
    facts.method = std::string(prep_method_name(def.method));
    facts.seed = def.seed;
    facts.e0_target = def.e0;
    facts.e_tolerance = def.e_tolerance;
    facts.mu_test = mu_test;
    facts.mu_prep = mu_test;
    facts.mass_scaling_d = def.mass_scaling_d_m;
  }

  // The root search of the definition's method; then the facts of the best trial.
  Expected<Specimen> run(Clock::time_point t0) {
    if (auto r = def.method == PrepMethod::Study ? search_pre_void_ratio() : search_friction(); !r) return r.error();
    if (!done) note_limit();
    fill_facts(facts, *best, def, cloud);
    facts.e0_within_tolerance = std::abs(facts.e0 - def.e0) <= def.e_tolerance;
    if (def.method == PrepMethod::Study)
      facts.e_pre = best_it.parameter;
    else
      facts.mu_prep = best_it.parameter;
    facts.creep_rate = best_it.creep_rate;
    facts.creep_steps = best_it.creep_steps;
    facts.steps = total_steps;
    facts.wall_seconds = seconds_since(t0);
    return Specimen{std::move(*best), facts};
  }

 private:
  using Trial = std::pair<PrepIteration, dem::World>;

  const SpecimenDef& def;
  const Logger& log;
  const Cloud cloud;
  CompactionDef comp;
  double mu_test = 0;
  SpecimenFacts facts;
  std::optional<dem::World> best;
  double best_err = 1e300;
  PrepIteration best_it;
  RootState root;
  std::uint64_t total_steps = 0;
  bool done = false, insensitive = false;
  const std::string ckpt;
  bool have_ckpt = false;
  double ckpt_e = 0;
  struct CkptGuard {
    std::string path;
    ~CkptGuard() { std::error_code ec; std::filesystem::remove(path, ec); }
  } guard;

  // What a trial's compaction ended with (the study method's is never arrested: its compaction
  // has no stop_void_ratio).
  static void take_compaction(PrepIteration& it, const CompactionReport& c, std::uint64_t steps) {
    it.converged = c.converged;
    it.settled = c.settled;
    it.creep_rate = c.creep_rate;
    it.creep_steps = c.creep_steps;
    it.arrested = c.stopped_at_void_ratio;
    it.e0 = c.final.void_ratio;
    it.steps = steps;
  }

  // Every trial starts from the shared checkpoint when there is one, else from the cloud.
  Expected<void> start_world(std::optional<dem::World>& w, bool from_checkpoint) {
    auto made = from_checkpoint ? dem::World::load_checkpoint(ckpt)
                                : dem::World::create(def.world, cloud.spheres, cloud.box);
    if (!made) return made.error();
    w.emplace(std::move(made.value()));
    return {};
  }

  // The study's method: expansion to e_pre = x, fixed-wall cycling, then the servo to p0'.
  Expected<Trial> trial_pre_void_ratio(double x) {
    PrepIteration it;
    it.parameter = x;
    const double snap_e = def.e0 + 0.15;
    std::optional<dem::World> w;
    if (auto r = start_world(w, have_ckpt && ckpt_e >= x); !r) return r.error();
    const std::uint64_t s0 = w->step_count();
    auto on_snap = [&](dem::World& sw) -> Expected<void> {
      std::error_code ec;
      std::filesystem::remove(ckpt, ec);
      if (auto r = sw.save_checkpoint(ckpt); !r) return r;
      have_ckpt = true;
      ckpt_e = sw.volume() / sw.measure().solid_volume - 1;
      return {};
    };
    auto ex = expand_to_void_ratio(*w, x, def.expansion_rate,
                                   have_ckpt ? std::optional<double>{} : std::optional<double>{snap_e}, on_snap);
    if (!ex) return ex.error();
    auto rel = control::relax_fixed_walls(*w, def.relax_unbalanced, def.relax_max_steps, def.check_every);
    if (!rel) return rel.error();
    it.relax_steps = rel->steps;
    it.relax_unbalanced = rel->unbalanced;
    say(log, fmt::format("    expanded to e_pre = {:.5f} in {} steps; fixed-wall cycling: {} steps, unbalanced {:.2e}, "
                         "wall stress {:.0f} kPa", x, *ex, rel->steps, rel->unbalanced,
                         w->measure().boundary_stress.x / 1e3));
    ServoProgress sp;
    auto c = control::consolidate(*w, comp, [&](std::uint64_t s, const dem::Measures& m) {
      const std::string tail = sp.tick("servo", s, m, comp.target_stress, comp, s % 20000 == 0);
      if (!tail.empty())
        say(log, fmt::format("    servo step {}: sigma {:.1f} {:.1f} {:.1f} kPa, e = {:.5f}, unbalanced {:.2e} {}", s,
                             m.boundary_stress.x / 1e3, m.boundary_stress.y / 1e3, m.boundary_stress.z / 1e3, m.void_ratio,
                             m.unbalanced_max_ratio, tail));
    });
    if (!c) return c.error();
    take_compaction(it, *c, w->step_count() - s0);
    return std::pair{it, std::move(*w)};
  }

  // Friction-adjusted: x = sqrt(μ_prep).
  Expected<Trial> trial_friction(double x) {
    PrepIteration it;
    it.parameter = x;
    // A shared loose start, then growth with μ_prep.
    const double e_loose = def.e0 + def.friction_loose_offset;
    std::optional<dem::World> w;
    if (auto r = start_world(w, have_ckpt); !r) return r.error();
    if (!have_ckpt) {
      const double e_place = 1.0 / def.placement_solid_fraction - 1.0;
      if (e_loose < e_place) {
        auto ex = expand_to_void_ratio(*w, e_loose, def.expansion_rate);
        if (!ex) return ex.error();
        // The fast expansion leaves the cloud agitated, with a dynamic wall stress (Table 2
        // test 2: 2.9 MPa at e = 1.01). Growing from there, the stress falls through the target
        // on its way down and the growth stops at once in a loose cloud (test 4: e ≈ 0.83), which
        // the servo then compacts at its speed cap. So the trials start from a quiet cloud: the
        // velocities are zeroed and the cloud cycled with the walls fixed (as the study method).
        for (auto& v : w->particles_mutable().v) v = Vec3{};
        for (auto& om : w->particles_mutable().w) om = Vec3{};
        auto rel = control::relax_fixed_walls(*w, def.relax_unbalanced, def.relax_max_steps, def.check_every);
        if (!rel) return rel.error();
        const auto m = w->measure();
        say(log, fmt::format("    loose start: e = {:.4f} after {} expansion steps; fixed-wall cycling {} steps, "
                             "wall stress {:.1f} kPa, Z = {:.2f}", m.void_ratio, *ex, rel->steps,
                             m.boundary_stress.x / 1e3, m.coordination));
      }
      if (auto r = w->save_checkpoint(ckpt); !r) return r.error();
      have_ckpt = true;
    }
    it.parameter = x * x;  // reported as μ_prep; the search variable is sqrt(μ_prep)
    const std::uint64_t s0 = w->step_count();
    CompactionDef prep_phase = comp;
    prep_phase.unbalanced_tolerance = std::max(comp.unbalanced_tolerance, def.prep_unbalanced);
    prep_phase.max_steps = x <= 0.0 ? std::max(def.prep_max_steps, def.creep_max_steps) : def.prep_max_steps;
    prep_phase.stop_void_ratio = def.e0 + def.arrest_offset;  // arrested where it passes the target
    ServoProgress sp;
    auto c = compact_with_friction(*w, x * x, def.p0, def.growth, prep_phase, comp,
                                   [&](const char* phase, std::uint64_t s, const dem::Measures& m) {
                                     // The μ_prep phase has its own cap; the restored-μ phase the compaction's.
                                     const bool restored = std::string_view(phase) == "servo-restored";
                                     const std::string tail =
                                         sp.tick(phase, s, m, def.p0, restored ? comp : prep_phase,
                                                 s % 20000 == 0 || std::string_view(phase) == "growth");
                                     if (!tail.empty())
                                       say(log, fmt::format("    {} step {}: sigma {:.1f} {:.1f} {:.1f} kPa, e = {:.5f}, "
                                                            "unbalanced {:.2e} {}", phase, s, m.boundary_stress.x / 1e3,
                                                            m.boundary_stress.y / 1e3, m.boundary_stress.z / 1e3,
                                                            m.void_ratio, m.unbalanced_max_ratio, tail));
                                   });
    if (!c) return c.error();
    take_compaction(it, *c, w->step_count() - s0);
    it.e_restored = c->void_ratio_at_restore;
    return std::pair{it, std::move(*w)};
  }

  // The variable the root search runs on: e_pre (Study) or sqrt(μ_prep) (FrictionAdjusted).
  double search_variable(const PrepIteration& it) const {
    return def.method == PrepMethod::Study ? it.parameter : std::sqrt(it.parameter);
  }

  // Logs a trial, keeps it if it is the best so far, feeds the root search; true: within tolerance.
  bool record(Trial&& r) {
    PrepIteration it = r.first;
    total_steps += it.steps;
    facts.iterations.push_back(it);
    say(log, fmt::format("  preparation {}: {} = {:.5f} -> e0 = {:.5f} ({:+.5f}){}, {} steps, creep {:.2e} /s over the last {} steps{}{}{}",
                         facts.iterations.size(), def.method == PrepMethod::Study ? "e_pre" : "mu_prep",
                         it.parameter, it.e0, it.e0 - def.e0,
                         std::isfinite(it.e_restored) ? fmt::format(" (test friction restored at e = {:.5f})", it.e_restored) : "",
                         it.steps, it.creep_rate, it.creep_steps,
                         it.converged ? "" : it.settled ? " (servo not converged: settled)" : " (servo not converged)", it.arrested ? " (arrested at the target)" : "",
                         def.method == PrepMethod::Study && it.relax_unbalanced >= def.relax_unbalanced
                             ? fmt::format(" (fixed-wall cycling ended at unbalanced {:.2e})", it.relax_unbalanced)
                             : ""));
    const double err = std::abs(it.e0 - def.e0);
    if (err < best_err) {
      best_err = err;
      best_it = it;
      best.reset();
      best.emplace(std::move(r.second));
    }
    root.add(search_variable(it), it.e0 - def.e0);
    return err <= def.e_tolerance;
  }

  Expected<void> search_pre_void_ratio() {
  double x = def.e0 + def.first_pre_offset;
  for (int k = 0; k < def.max_iterations && !done; ++k) {
    auto r = trial_pre_void_ratio(x);
    if (!r) return r.error();
    const double g = r->first.e0 - def.e0;
    done = record(std::move(r.value()));
    if (done) break;
    // e0 insensitive to e_pre (the expansion jams at one structure whatever e_pre, and the
    // servo unloads it back there): further iterations cannot help.
    if (const auto& its = facts.iterations; its.size() >= 2) {
      const auto& a = its[its.size() - 2];
      const auto& b = its.back();
      if (std::abs(b.e0 - a.e0) < 0.2 * std::abs(b.parameter - a.parameter) &&
          std::abs(b.e0 - def.e0) > 2 * std::abs(b.e0 - a.e0) + def.e_tolerance) {
        insensitive = true;
        break;
      }
    }
    if (root.bracketed()) {
      x = root.next();
    } else {
      // Not bracketed yet: a secant on the last two points when its slope is sane, else the
      // unit-slope step (e0 ≈ e_pre + rebound); at most 0.05 per step.
      double step = -g;
      const auto& its = facts.iterations;
      if (its.size() >= 2) {
        const auto& a = its[its.size() - 2];
        const auto& b = its.back();
        const double slope = (b.e0 - a.e0) / (b.parameter - a.parameter);
        if (std::isfinite(slope) && slope > 0.2) step = -g / slope;
      }
      x += std::clamp(step, -0.05, 0.05);
    }
  }
    return {};
  }

  Expected<void> search_friction() {
  // The search runs on s = sqrt(μ_prep): e0 is close to linear in it (docs/specimens.md §3).
  // First a guess, then secant steps (the first with the prior slope) clamped to
  // [0, sqrt(μ_max)] (μ_max = friction_max, by default μ_test); once the root is bracketed, Illinois. A step that lands on a bound
  // evaluates the bound: if the target is still beyond it, it cannot be reached.
  const double s_max = std::sqrt(def.friction_max >= 0 ? std::max(def.friction_max, 0.0) : mu_test);
  double x = std::clamp(std::sqrt(def.friction_first_guess), 0.0, s_max);
  for (int k = 0; k < def.max_iterations && !done; ++k) {
    auto r = trial_friction(x);
    if (!r) return r.error();
    const double g = r->first.e0 - def.e0;
    done = record(std::move(r.value()));
    if (done) break;
    if (root.bracketed()) {
      x = root.next();
      continue;
    }
    const bool at_low = x <= 0.0, at_high = x >= s_max;
    if ((g > 0 && at_low) || (g < 0 && at_high)) break;  // beyond the densest / loosest state
    double slope = def.friction_prior_slope;
    if (const auto& its = facts.iterations; its.size() >= 2) {
      const auto& a = its[its.size() - 2];
      const auto& b = its.back();
      const double sl = (b.e0 - a.e0) / (search_variable(b) - search_variable(a));
      if (std::isfinite(sl) && sl > 0.02) slope = sl;
    }
    x = std::clamp(x - g / slope, 0.0, s_max);
  }
    return {};
  }

  // What the method reached and by how much the target is missed (facts.limit_note).
  void note_limit() {
    double lo = 1e300, hi = -1e300;
    for (const auto& it : facts.iterations) lo = std::min(lo, it.e0), hi = std::max(hi, it.e0);
    // Creep after the restore explains trials that scatter around the target (then the
    // non-monotone clause, which points at the search, is left out).
    const std::string creep = restored_creep_note(facts.iterations, def.e0, def.e_tolerance);
    facts.limit_note = fmt::format(
        "target e0 = {:.4f} not reached within ±{:.4f} in {} preparations; closest e0 = {:.4f} ({:+.4f}); "
        "e0 reached by this method ranged over [{:.4f}, {:.4f}]{}{}{}",
        def.e0, def.e_tolerance, facts.iterations.size(), best_it.e0, best_it.e0 - def.e0, lo, hi,
        def.e0 < lo ? fmt::format(": the target is {:.4f} denser than the densest state reached", lo - def.e0)
        : def.e0 > hi ? fmt::format(": the target is {:.4f} looser than the loosest state reached", def.e0 - hi)
        : creep.empty() ? non_monotone_trials_note(facts.iterations, def.e_tolerance,
                                                   def.method == PrepMethod::Study ? "e_pre" : "mu_prep")
                        : std::string(),
        creep, insensitive ? "; e0 at p0' hardly depends on e_pre with this friction (the expansion jams at one "
                      "structure and the servo unloads it back there), so no e_pre reaches the target"
                    : "");
    say(log, facts.limit_note);
  }
};

}  // namespace

std::string non_monotone_trials_note(const std::vector<PrepIteration>& its, double tolerance, std::string_view parameter) {
  std::size_t ia = 0, ib = 0;
  double worst = tolerance;  // the largest inversion beyond the tolerance
  for (std::size_t a = 0; a < its.size(); ++a)
    for (std::size_t b = 0; b < its.size(); ++b)
      if (its[a].parameter < its[b].parameter && its[a].e0 - its[b].e0 > worst)
        worst = its[a].e0 - its[b].e0, ia = a, ib = b;
  if (ia == ib) return "";
  return fmt::format(": the target lies inside that range, but e0 is not monotone in {} at this size ({:.4f} gave "
                     "e0 {:.4f}, {:.4f} gave {:.4f}), so nearby trials differ by more than the tolerance; more "
                     "spheres, another seed or a wider e_tolerance",
                     parameter, its[ia].parameter, its[ia].e0, its[ib].parameter, its[ib].e0);
}

std::string restored_creep_note(const std::vector<PrepIteration>& its, double target, double tolerance) {
  double lo = 1e300, hi = -1e300, e_lo = 1e300, e_hi = -1e300;
  std::size_t crept = 0, moving = 0, restored = 0, lost = 0;
  for (const auto& it : its) {
    if (!std::isfinite(it.e_restored)) continue;
    ++restored;
    const double c = it.e_restored - it.e0;
    if (c <= tolerance) continue;
    ++crept;
    if (!it.converged && !it.settled) ++moving;  // ended by the step cap, not at rest
    // At (or looser than) the target when μ_test came back, denser than it once at p0'.
    if (it.e_restored >= target - tolerance && it.e0 < target - tolerance) ++lost;
    lo = std::min(lo, c), hi = std::max(hi, c);
    e_lo = std::min(e_lo, it.e0), e_hi = std::max(e_hi, it.e0);
  }
  if (crept == 0) return "";
  return fmt::format("; with the test friction restored, {} of {} trials compacted on by {:.4f}-{:.4f} (to e0 {:.4f}-{:.4f}; "
                     "{} of them still moving when their servo stopped), more than the tolerance{}",
                     crept, restored, lo, hi, e_lo, e_hi, moving,
                     lost > 0 ? fmt::format(": {} reached the target with mu_prep and lost it with the test friction, so "
                                            "e0 is set by that creep, not by mu_prep: this box does not keep the state it "
                                            "is prepared in once the test friction is back (a larger specimen, or a denser "
                                            "target)",
                                            lost)
                              : std::string());
}

Expected<Specimen> prepare_specimen(const SpecimenDef& def, const Logger& log) {
  const auto t0 = Clock::now();
  if (auto r = def.world.validate(); !r) return r.error();
  if (!(def.p0 > 0)) return make_error("p0: expected a number > 0 Pa, got {}", def.p0);
  if (!(def.e_tolerance > 0)) return make_error("e tolerance: expected a number > 0, got {}", def.e_tolerance);
  if (def.max_iterations < 1) return make_error("max iterations: expected ≥ 1, got {}", def.max_iterations);
  auto cloud = make_cloud(def.grading, def.spheres, def.e0, def.sizing, def.box_length,
                          def.placement_solid_fraction, def.density, def.seed, def.mass_scaling_d_m);
  if (!cloud) return cloud.error();
  const double L = cloud->box.length(0);
  say(log, fmt::format("{} spheres placed in a {:.4g} mm cube (size scale {:.4f}), target e0 = {:.4f} at {:.0f} kPa, "
                       "method {}", def.spheres, L * 1e3, cloud->size_scale, def.e0, def.p0 / 1e3,
                       prep_method_name(def.method)));
  Preparation prep(def, log, std::move(*cloud));
  return prep.run(t0);
}

nlohmann::json rest_check_json(const control::RestCheck& r) {
  return {{"inertial_times", r.inertial_times},   {"steps", r.steps},
                            {"p_start_kPa", r.p_start / 1e3},       {"p_end_kPa", r.p_end / 1e3},
                            {"relaxation", r.relaxation},           {"sliding_fraction_start", r.sliding_start},
                            {"sliding_fraction_end", r.sliding_end}, {"wall_s", r.wall_seconds}};
}

Expected<IndexVoidRatios> index_void_ratios(const IndexVoidRatioDef& def, const Logger& log) {
  const auto t0 = Clock::now();
  // Sizes as the grading gives them; a box for a nominal e = 0.6 (the box is only the start).
  auto cloud = make_cloud(def.grading, def.spheres, 0.6, Sizing::Grading, 0, 0.30, def.density, def.seed,
                          def.mass_scaling_d_m);
  if (!cloud) return cloud.error();
  auto created = dem::World::create(def.world, cloud->spheres, cloud->box);
  if (!created) return created.error();
  dem::World w0 = std::move(created.value());
  // Placement e = 1/0.3 − 1 ≈ 2.33 (relative to e = 0.6 sizes); expand to the loose start.
  auto ex = expand_to_void_ratio(w0, def.loose_void_ratio, 5e-5);
  if (!ex) return ex.error();
  const std::string ckpt = temp_checkpoint_path();
  if (auto r = w0.save_checkpoint(ckpt); !r) return r.error();
  IndexVoidRatios out;
  out.steps = *ex;
  const double sigma_c = std::max(def.stress, def.compaction_stress);
  CompactionDef comp;
  comp.max_steps = def.max_steps;
  comp.stop = def.stop;
  {
    const auto [r_mean, rho] = dem::mean_size_and_density(w0);
    // The inertial time of the final state (radii grow by ≈ (1.5 + 1)/(0.6 + 1) in volume, so
    // d̄ by ≈ 1.16; the estimate need not be closer than that).
    const double t_inertial = 1.16 * 2 * r_mean * std::sqrt(rho / sigma_c);
    comp.settle_window = static_cast<std::uint64_t>(
        std::max(10000.0, std::ceil(def.settle_inertial_times * t_inertial / w0.time_step())));
    comp.settle_e_change = def.settle_e_change;
  }
  control::GrowthDef growth;
  growth.inertial_number = def.growth_inertial_number;
  growth.stop = def.stop;
  for (int pass = 0; pass < (def.with_e_max ? 2 : 1); ++pass) {
    auto loaded = dem::World::load_checkpoint(ckpt);
    if (!loaded) return loaded.error();
    dem::World w = std::move(loaded.value());
    const double mu = pass == 0 ? 0.0 : def.mu_high;
    // The law's μ is the one restored at the end: keep the compaction friction throughout.
    if (auto r = w.set_particle_law(dem::with_friction(w.def().particle_law, mu)); !r) return r.error();
    ServoProgress sp;
    auto tell = [&](const char* phase, std::uint64_t s, const dem::Measures& m) {
      const bool unload = std::string_view(phase) == "unload";
      const std::string tail = sp.tick(phase, s, m, unload ? def.stress : sigma_c, comp,
                                       s % 200000 == 0 || std::string_view(phase) == "growth");
      if (!tail.empty())
        say(log, fmt::format("    {} {} step {}: sigma {:.2f} {:.2f} {:.2f} kPa, e = {:.5f}, unbalanced {:.2e} {}",
                             pass == 0 ? "e_min" : "e_max", phase, s, m.boundary_stress.x / 1e3, m.boundary_stress.y / 1e3,
                             m.boundary_stress.z / 1e3, m.void_ratio, m.unbalanced_max_ratio, tail));
    };
    auto c = compact_with_friction(w, mu, sigma_c, growth, comp, comp, tell);
    if (!c) return c.error();
    if (sigma_c > def.stress) {  // unload to the index stress
      CompactionDef unload = comp;
      unload.target_stress = def.stress;
      auto u = control::consolidate(w, unload, [&](std::uint64_t s, const dem::Measures& m) { tell("unload", s, m); });
      if (!u) return u.error();
      const std::uint64_t before = c->steps;
      static_cast<CompactionReport&>(*c) = *u;
      c->steps += before;
    }
    out.steps += c->steps;
    const double e = c->final.void_ratio;
    const double e_ms = measurement_sphere(w).void_ratio;
    (pass == 0 ? out.e_min : out.e_max) = e;
    (pass == 0 ? out.e_min_measurement_sphere : out.e_max_measurement_sphere) = e_ms;
    const char* end = c->converged ? "equilibrium" : c->settled ? "settled" : "step cap";
    (pass == 0 ? out.e_min_end : out.e_max_end) = end;
    // How far from rest: e = V/V_s − 1, so de/dt = −(1 + e)·ε̇_v.
    const double de_window = (1 + e) * c->creep_rate * static_cast<double>(comp.settle_window) * w.time_step();
    (pass == 0 ? out.e_min_creep_rate : out.e_max_creep_rate) = c->creep_rate;
    (pass == 0 ? out.e_min_creep_steps : out.e_max_creep_steps) = c->creep_steps;
    (pass == 0 ? out.e_min_change_per_window : out.e_max_change_per_window) = de_window;
    (pass == 0 ? out.e_min_unbalanced : out.e_max_unbalanced) = c->final.unbalanced_max_ratio;
    (pass == 0 ? out.e_min_coordination : out.e_max_coordination) = c->final.coordination_no_rattlers;
    if (pass == 0) {
      out.box_length = control::boundary_length(w, 0);
      double dmax = 0;
      std::vector<double> dd(w.particles().size());
      for (std::size_t k = 0; k < dd.size(); ++k) dmax = std::max(dmax, dd[k] = 2 * w.particles().r[k]);
      out.d_max = dmax;
      out.d50 = grading::realised_characteristics(dd).d50;
      out.time_step = w.time_step();
    }
    // (A periodic cell has no walls and no measurement sphere: its e is the interior's.)
    const std::string inside = w.periodic()            ? std::string("no walls")
                               : std::isnan(e_ms) ? std::string("no measurement sphere (box side at most 2 d_max)")
                                                  : fmt::format("{:.4f} in the measurement sphere", e_ms);
    say(log, fmt::format("  {} with mu = {}: e = {:.4f} at {:.1f} kPa (compacted at {:.0f} kPa), {} ({} steps, "
                         "ended: {}; unbalanced max {:.2e}, mean {:.2e}; Z without rattlers {:.3f}; settle window {} steps)",
                         pass == 0 ? "e_min" : "e_max", mu, e, def.stress / 1e3, sigma_c / 1e3, inside, c->steps, end,
                         c->final.unbalanced_max_ratio, c->final.unbalanced_mean_ratio, c->final.coordination_no_rattlers,
                         comp.settle_window));
  }
  std::error_code ec;
  std::filesystem::remove(ckpt, ec);
  out.settle_window = comp.settle_window;
  out.phi_max = 1.0 / (1.0 + out.e_min);
  out.phi_min = def.with_e_max ? 1.0 / (1.0 + out.e_max) : 0.0;
  out.wall_seconds = seconds_since(t0);
  return out;
}

// ---- Saving -------------------------------------------------------------------------------

namespace {
nlohmann::json vec_json(const Vec3& v, double scale) { return {v.x * scale, v.y * scale, v.z * scale}; }
}  // namespace

nlohmann::json facts_json(const SpecimenFacts& f) {
  nlohmann::json its = nlohmann::json::array();
  for (const auto& it : f.iterations)
    its.push_back({{"parameter", it.parameter}, {"e0", it.e0}, {"steps", it.steps}, {"servo_converged", it.converged},
                   {"relax_unbalanced_max_ratio", it.relax_unbalanced}, {"relax_steps", it.relax_steps}, {"arrested", it.arrested},
                   {"servo_settled", it.settled},
                   {"creep_rate_per_s", it.creep_rate}, {"creep_steps", it.creep_steps},
                   {"e_restored", std::isfinite(it.e_restored) ? nlohmann::json(it.e_restored) : nlohmann::json(nullptr)}});
  nlohmann::json j = {
      {"method", f.method},
      {"boundary", f.boundary},
      {"seed", f.seed},
      {"spheres", f.spheres},
      {"e0_target", f.e0_target},
      {"e0", f.e0},
      {"e_tolerance", f.e_tolerance},
      {"e0_within_tolerance", f.e0_within_tolerance},
      {"limit_note", f.limit_note},
      {"e_measurement_sphere", f.e_measurement_sphere},
      {"measurement_sphere_radius_mm", f.measurement_sphere_radius * 1e3},
      {"size_scale", f.size_scale},
      {"grading_target", {{"d50_mm", f.target_d50 * 1e3}, {"cu", f.target_cu}}},
      {"grading_realised",
       {{"d10_mm", f.realised.d10 * 1e3}, {"d30_mm", f.realised.d30 * 1e3}, {"d50_mm", f.realised.d50 * 1e3},
        {"d60_mm", f.realised.d60 * 1e3}, {"cu", f.realised.cu}, {"cc", f.realised.cc},
        {"d_min_mm", f.realised.d_min * 1e3}, {"d_max_mm", f.realised.d_max * 1e3},
        {"max_passing_error", f.max_passing_error}}},
      {"box_mm", vec_json(f.box_lengths, 1e3)},
      {"wall_stress_kPa", vec_json(f.wall_stress, 1e-3)},
      {"love_weber_stress_kPa", vec_json(f.love_weber_diagonal, 1e-3)},
      {"p_kPa", f.p * 1e-3},
      {"coordination", f.coordination},
      {"coordination_no_rattlers", f.coordination_no_rattlers},
      {"rattlers", f.rattlers},
      {"sliding_fraction", f.sliding_fraction},
      {"unbalanced_max_ratio", f.unbalanced_max_ratio},
      {"unbalanced_mean_ratio", f.unbalanced_mean_ratio},
      {"creep_rate_per_s", f.creep_rate},
      {"creep_steps", f.creep_steps},
      {"mu_test", f.mu_test},
      {"mu_prep", f.mu_prep},
      {"e_pre", f.e_pre},
      {"iterations", its},
      {"steps", f.steps},
      {"wall_s", f.wall_seconds},
      {"time_step_s", f.time_step},
      {"mass_scaling_d_mm", f.mass_scaling_d * 1e3},
      {"threads", f.threads}};
  return j;
}

Expected<SpecimenFacts> parse_facts_json(std::string_view text, std::string_view source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return make_error("{}: invalid JSON: {}", source, e.what());
  }
  return facts_from_json(j, source);
}

Expected<SpecimenFacts> facts_from_json(const nlohmann::json& j, std::string_view source) {
  SpecimenFacts f;
  try {
    auto v3 = [&](const char* k, double s) {
      const auto& a = j.at(k);
      return Vec3{a.at(0).get<double>() * s, a.at(1).get<double>() * s, a.at(2).get<double>() * s};
    };
    f.method = j.at("method").get<std::string>();
    f.boundary = j.value("boundary", std::string("walls"));  // absent in older files: walls
    f.seed = j.at("seed").get<std::uint64_t>();
    f.spheres = j.at("spheres").get<std::size_t>();
    f.e0_target = j.at("e0_target").get<double>();
    f.e0 = j.at("e0").get<double>();
    f.e_tolerance = j.at("e_tolerance").get<double>();
    f.e0_within_tolerance = j.at("e0_within_tolerance").get<bool>();
    f.limit_note = j.at("limit_note").get<std::string>();
    // Absent in older files; null where the box holds no measurement sphere (older files wrote 0).
    f.e_measurement_sphere = j.contains("e_measurement_sphere") && j["e_measurement_sphere"].is_number()
                                 ? j["e_measurement_sphere"].get<double>()
                                 : std::numeric_limits<double>::quiet_NaN();
    f.measurement_sphere_radius = j.value("measurement_sphere_radius_mm", 0.0) * 1e-3;
    f.size_scale = j.at("size_scale").get<double>();
    f.target_d50 = j.at("grading_target").at("d50_mm").get<double>() * 1e-3;
    f.target_cu = j.at("grading_target").at("cu").get<double>();
    const auto& g = j.at("grading_realised");
    f.realised = {g.at("d10_mm").get<double>() * 1e-3, g.at("d30_mm").get<double>() * 1e-3,
                  g.at("d50_mm").get<double>() * 1e-3, g.at("d60_mm").get<double>() * 1e-3,
                  g.at("cu").get<double>(), g.at("cc").get<double>(), g.at("d_min_mm").get<double>() * 1e-3,
                  g.at("d_max_mm").get<double>() * 1e-3};
    f.max_passing_error = g.at("max_passing_error").get<double>();
    f.box_lengths = v3("box_mm", 1e-3);
    f.wall_stress = v3("wall_stress_kPa", 1e3);
    f.love_weber_diagonal = v3("love_weber_stress_kPa", 1e3);
    f.p = j.at("p_kPa").get<double>() * 1e3;
    f.coordination = j.at("coordination").get<double>();
    f.coordination_no_rattlers = j.at("coordination_no_rattlers").get<double>();
    f.rattlers = j.at("rattlers").get<std::size_t>();
    f.sliding_fraction = j.value("sliding_fraction", 0.0);  // absent in files written before the field existed
    f.unbalanced_max_ratio = j.at("unbalanced_max_ratio").get<double>();
    f.unbalanced_mean_ratio = j.at("unbalanced_mean_ratio").get<double>();
    f.creep_rate = j.value("creep_rate_per_s", 0.0);
    f.creep_steps = j.value("creep_steps", std::uint64_t{0});
    f.mu_test = j.at("mu_test").get<double>();
    f.mu_prep = j.at("mu_prep").get<double>();
    f.e_pre = j.at("e_pre").get<double>();
    for (const auto& it : j.at("iterations"))
      f.iterations.push_back({it.at("parameter").get<double>(), it.at("e0").get<double>(),
                              it.at("steps").get<std::uint64_t>(), it.at("servo_converged").get<bool>(),
                              it.at("relax_unbalanced_max_ratio").get<double>(),
                              it.at("relax_steps").get<std::uint64_t>(), it.value("arrested", false),
                              it.value("servo_settled", false), it.value("creep_rate_per_s", 0.0),
                              it.value("creep_steps", std::uint64_t{0}),
                              // absent (files before it) or null (the study method): NaN; any
                              // other non-number is an error like every other field's
                              it.contains("e_restored") && !it.at("e_restored").is_null()
                                  ? it.at("e_restored").get<double>()
                                  : std::numeric_limits<double>::quiet_NaN()});
    f.steps = j.at("steps").get<std::uint64_t>();
    f.wall_seconds = j.at("wall_s").get<double>();
    f.time_step = j.at("time_step_s").get<double>();
    f.mass_scaling_d = j.value("mass_scaling_d_mm", 0.0) * 1e-3;
    f.threads = j.at("threads").get<int>();
  } catch (const nlohmann::json::exception& e) {
    return make_error("{}: not a specimen facts file: {}", source, e.what());
  }
  return f;
}

Expected<void> save_specimen(const Specimen& s, const std::filesystem::path& dir) {
  const auto ck = dir / "specimen.ckpt";
  const auto js = dir / "specimen.json";
  for (const auto& p : {ck, js})
    if (std::filesystem::exists(p))
      return make_error("'{}' already exists: grainlab never overwrites results", p.string());
  if (auto r = s.world.save_checkpoint(ck); !r) return r;
  return write_text_file_atomic(js, facts_json(s.facts).dump(2) + "\n");
}

Expected<Specimen> load_specimen(const std::filesystem::path& dir) {
  auto w = dem::World::load_checkpoint(dir / "specimen.ckpt");
  if (!w) return w.error();
  const auto js = dir / "specimen.json";
  std::ifstream in(js, std::ios::binary);
  if (!in) return make_error("{}: cannot open the file", js.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  auto f = parse_facts_json(ss.str(), js.string());
  if (!f) return f.error();
  return Specimen{std::move(w.value()), std::move(f.value())};
}

}  // namespace grainlab::packing
