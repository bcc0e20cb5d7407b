// Google Benchmark micro-benchmarks of the engine's kernels. Whole-process figures (the loaded
// assemblies of docs/performance.md, side by side with peers) are `grainlab bench`; these time
// the pieces: the contact law on its own, and World::step on a small dense assembly at 1 and 2
// threads (items = particle-steps, so items_per_second is comparable with grainlab bench).
//   build/bench/engine_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <vector>

#include "core/rng.hpp"
#include "dem/contact_law.hpp"
#include "dem/world.hpp"
#include "support/scenes.hpp"

namespace {

using namespace grainlab;

// The linear spring–Coulomb law on a fixed set of contact geometries (half of them sliding).
void BM_LinearSpringCoulombForce(benchmark::State& state) {
  const dem::LinearSpringCoulomb law;  // the study's glass balls
  Rng rng(7);
  std::vector<dem::ContactGeom> g(4096);
  std::vector<Vec3> fs(g.size());
  for (std::size_t k = 0; k < g.size(); ++k) {
    g[k] = {rng.uniform(1e-7, 1e-5), Vec3{0, 0, 1}, rng.uniform(-1e-3, 1e-3),
            Vec3{rng.uniform(-1e-2, 1e-2), rng.uniform(-1e-2, 1e-2), 0}, 1e-6, 8e-8};
    fs[k] = Vec3{rng.uniform(-1.0, 1.0), 0, 0};
  }
  double sink = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < g.size(); ++k) sink += law.force(g[k], fs[k]).fn;
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(g.size()));
}
BENCHMARK(BM_LinearSpringCoulombForce);

// World::step on a dense assembly (solid fraction 0.60, every sphere in contact), deterministic
// mode. Arguments: spheres, threads.
void BM_WorldStep(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  // Radii 0.36–0.54 mm placed at a solid fraction of 0.3, then grown to 0.60.
  const double mean_volume = 4.0 / 3.0 * 3.14159265358979 * 0.45e-3 * 0.45e-3 * 0.45e-3;
  const double side = std::cbrt(static_cast<double>(n) * mean_volume / 0.3);
  auto box = test::cube_box(side);
  auto cloud = test::random_cloud(n, 0.36e-3, 0.54e-3, box, 11, 2500.0);
  dem::WorldDef def;
  def.local_damping = 0.628;
  def.threads = 1;
  static std::map<std::size_t, dem::World> assemblies;  // grown once per size, copied per run
  auto it = assemblies.find(cloud.size());
  if (it == assemblies.end())
    it = assemblies.emplace(cloud.size(), test::grown_assembly(def, cloud, box, 0.60, 5e-5, 500)).first;
  dem::World w = it->second;
  w.set_threads(static_cast<int>(state.range(1)));
  for (auto _ : state)
    if (!w.step(100)) state.SkipWithError("step failed");
  state.SetItemsProcessed(state.iterations() * 100 * static_cast<std::int64_t>(w.particles().size()));
  state.counters["spheres"] = static_cast<double>(w.particles().size());
  state.counters["contacts"] = static_cast<double>(w.measure().contacts);
}
BENCHMARK(BM_WorldStep)->Args({500, 1})->Args({2000, 1})->Args({2000, 2})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
