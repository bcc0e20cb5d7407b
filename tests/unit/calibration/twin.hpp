#pragma once
// The twin test: curves made by grainlab itself with known parameters are the "lab" data, and
// the calibration must recover the parameters. One small fixed-fabric specimen (built once,
// fixed seed, frictionless preparation and consolidation), the drained and undrained tests
// sheared from it; only the contact parameters of the tests vary.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "calibration/calibration.hpp"
#include "config/config.hpp"
#include "support.hpp"

namespace grainlab::calibration::testing {

inline std::string twin_config(const std::string& lab_d, const std::string& lab_u, const std::string& params,
                               int max_evaluations) {
  return fmt::format(R"([calibration]
name = "twin"
specimen_mode = "fixed-fabric"
[drained]
lab = "{}"
[undrained]
lab = "{}"
[material]
kn_N_per_m = 3.0e7
ks_N_per_m = 1.0e7
mu = 0.453
damping = 0.628
[grading]
cu = 1.3
d50_mm = 0.9
[specimen]
spheres = 200
seed = 3
prep_friction = 0.0
fabric_friction = 0.0
[consolidation]
unbalanced_tolerance = 0.01
[shear]
p0_kPa = 400.0
strain_rate_per_s = 5.0
output_interval = 0.0005
[misfit]
eps_end = 0.02
points = 41
[optimiser]
max_evaluations = {}
{}
)", lab_d, lab_u, max_evaluations, params);
}

inline Expected<CalibrationDef> parse_twin(const std::filesystem::path& dir, const std::string& text) {
  write_file(dir / "twin.toml", text);
  auto c = config::Config::load(dir / "twin.toml");
  if (!c) return c.error();
  return parse_calibration(*c, dir);
}

struct TwinOutcome {
  OptimiseResult result;
  double wall_s = 0;
  int dem_calls = 0;
  int dem_calls_on_replay = 0;
};

/// Makes the "lab" curves at `truth` (same specimen, same numerics), then calibrates `params`.
inline TwinOutcome run_twin(const std::string& name, const std::map<std::string, double>& truth,
                            const std::string& params, int max_evaluations) {
  TwinOutcome out;
  const auto t0 = std::chrono::steady_clock::now();
  const std::filesystem::path dir = temp_dir(name);
  // Placeholder lab curves for the run that makes the twin data (they do not enter the DEM).
  write_file(dir / "boot_d.csv", synthetic_history(0.03, 0.001, [](double e) { return 3e7 * e; },
                                                   [](double e) { return 0.1 * e; }, [](double e) { return 4e5 + 1e7 * e; }));
  write_file(dir / "boot_u.csv", synthetic_history(0.03, 0.001, [](double e) { return 3e7 * e; }, [](double) { return 0.0; },
                                                   [](double e) { return 4e5 + 1e7 * e; }));
  const std::filesystem::path run = dir / "run";
  std::string truth_folder;
  {
    auto def = parse_twin(dir, twin_config("boot_d.csv", "boot_u.csv", params, max_evaluations));
    EXPECT_TRUE(def) << def.error().message;
    if (!def) return out;
    auto obj = DemObjective::create(*def, run);
    EXPECT_TRUE(obj) << obj.error().message;
    if (!obj) return out;
    auto v = obj->evaluate(truth);
    EXPECT_TRUE(v) << v.error().message;
    if (!v) return out;
    truth_folder = v->folder;
  }
  auto def = parse_twin(dir, twin_config("run/" + truth_folder + "/drained", "run/" + truth_folder + "/undrained",
                                         params, max_evaluations));
  EXPECT_TRUE(def) << def.error().message;
  if (!def) return out;
  auto obj = DemObjective::create(*def, run);  // reuses the specimen built above
  EXPECT_TRUE(obj) << obj.error().message;
  if (!obj) return out;
  auto counted = [&, inner = obj->objective()](std::span<const double> x) {
    ++out.dem_calls;
    return inner(x);
  };
  {
    auto log = EvaluationLog::open(run / "evaluations.jsonl", def->space.names(), def->fingerprint());
    EXPECT_TRUE(log) << log.error().message;
    if (!log) return out;
    auto r = optimise(def->space, def->optimiser, *log, counted);
    EXPECT_TRUE(r) << r.error().message;
    if (!r) return out;
    out.result = *r;
    auto files = write_results(*def, *obj, *r, *log, run / "result", {});
    EXPECT_TRUE(files) << files.error().message;
    if (files) {
      for (const auto& f : files->files) EXPECT_TRUE(std::filesystem::exists(run / "result" / f)) << f;
      // The typed best is the optimiser's, and best.json says the same.
      EXPECT_EQ(files->best.total, r->best_total);
      EXPECT_EQ(files->best.x, r->best_x);
      EXPECT_EQ(files->document["best"]["total"].get<double>(), files->best.total);
    }
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Resumed (here: repeated) on the same log: nothing is recomputed.
  {
    const int before = out.dem_calls;
    auto log = EvaluationLog::open(run / "evaluations.jsonl", def->space.names(), def->fingerprint());
    EXPECT_TRUE(log) << log.error().message;
    if (!log) return out;
    auto r = optimise(def->space, def->optimiser, *log, counted);
    EXPECT_TRUE(r) << r.error().message;
    if (r) {
      EXPECT_EQ(r->best_x, out.result.best_x);
    }
    out.dem_calls_on_replay = out.dem_calls - before;
  }
  std::printf("[twin %s] best:", name.c_str());
  for (std::size_t k = 0; k < out.result.best_x.size(); ++k)
    std::printf(" %s = %.6g", def->space.params[k].name.c_str(), out.result.best_x[k]);
  std::printf("  J = %.4g; %zu evaluations (%zu computed), wall %.1f s; results in %s\n", out.result.best_total,
              out.result.evaluations, out.result.computed, out.wall_s, (run / "result").c_str());
  return out;
}

}  // namespace grainlab::calibration::testing
