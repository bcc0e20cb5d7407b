#pragma once
// Specimens asked for at a state, not at a number (docs/specimens.md §8).
//
// A built specimen can be asked for at one of
//   e0                the void ratio at p0' (SPEC §6, the box void ratio);
//   relative_density  D_r = (e_max − e0)/(e_max − e_min) against the grading's own numerical
//                     index void ratios (packing::index_void_ratios: e_min frictionless, e_max with
//                     μ = mu_high, both in the wall box), measured with the specimen's own grading,
//                     sphere count, box (the same N at the same solid fraction gives the same
//                     box-to-grain ratio), mass scaling and stiffness;
//   state_parameter   ψ = e0 − e_cs(p0') against the grading's critical state line (a CslFit).
// The target is turned into an e0 target here, before the specimen is prepared by the existing
// methods, and the realised e0, D_r and ψ are reported with the references used.
//
// Index void ratios cost millions of steps, so they are cached by their inputs: one folder per
// set of inputs, <cache>/index-<hash>/index.json, holding the inputs in full, the result, the
// grainlab version and the wall time. A cached record is used only when its inputs equal the
// request's exactly (the hash only names the folder), so changed inputs are computed afresh.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "analysis/critical_state_line.hpp"
#include "core/expected.hpp"
#include "packing/specimen.hpp"

namespace grainlab::study {

struct SpecimenSpec;

enum class StateKind { VoidRatio, RelativeDensity, StateParameter };
/// The key that asks for it in a specimen table: "e0", "relative_density", "state_parameter".
std::string_view state_key(StateKind k);

struct StateTarget {
  StateKind kind = StateKind::VoidRatio;
  double value = -1;  ///< e0, D_r or ψ; < 0 with VoidRatio: no target
};

/// How index void ratios are measured (the [index] table; docs/specimens.md §4). Defaults are the
/// ones measured in the fourth to seventh sessions.
struct IndexSettings {
  /// Also for specimens asked for at an e0 (their D_r is then reported); D_r targets always
  /// compute them.
  bool compute = false;
  std::size_t spheres = 0;              ///< 0 = the specimen's own sphere count
  /// Index stress [Pa]. 400 kPa, the study's p0', rather than the lab's near-zero stress: the
  /// grains are in the rigid limit at both (k_n/(σ d) = 8e4 and 3e6), so e differs by the
  /// overlaps only (≈ 1e-5), but a μ = 1 packing unloaded from 400 to 10 kPa and held there by
  /// the servo creeps on at a steady rate with an unbalanced ratio of 0.05–0.3 (1100 spheres of
  /// Cu 1.1: e 0.879 → 0.871 over 3.4 M steps, never settling; docs/specimens.md §8), so the
  /// 10 kPa value depends on how long one waits. At 400 kPa it is measured where the specimens are.
  double stress = 400e3;
  double compaction_stress = 400e3;     ///< compacted here, then unloaded to `stress` [Pa]
  double mu_high = 1.0;                 ///< friction of the e_max compaction (tan 45°)
  double settle_inertial_times = 100;
  double settle_e_change = 1e-4;
  double growth_inertial_number = 1e-3;
  std::uint64_t seed = 1;               ///< one reference per grading, shared by specimens of any seed
  std::uint64_t max_steps = 5'000'000;  ///< servo steps at most per compaction phase
  /// Mass scaling of the index compactions [m]: spheres finer than this get the mass of one this
  /// size. 0 (the default) = true masses, whatever the specimen's own mass scaling: the μ = 1
  /// e_max packing creeps by rolling, and how far depends on the fines' inertia (Cu 2.5, 800
  /// spheres, scaled below 0.5 mm: e_max 0.6905 against 0.6611 unscaled, docs/triaxial.md §6f),
  /// so a scaled index would move every D_r target with a numerical lever.
  double mass_scaling_d_m = 0;
};

/// The index void ratio request of a built specimen (its grading before any box scaling: index
/// void ratios of rigid spheres do not change when all sizes are scaled by one factor).
Expected<packing::IndexVoidRatioDef> index_request(const SpecimenSpec& s, const IndexSettings& settings, int threads);
/// The same from its parts (grainlab prepare): the target grading, N, solid density and the
/// world's laws and numerics. The mass scaling is the settings' own (not the specimen's); one at
/// or below the grading's d_min scales no sphere and is written as 0, so that it shares the
/// unscaled record.
packing::IndexVoidRatioDef index_request(const grading::GradingCurve& grading, std::size_t spheres, double density,
                                         const dem::WorldDef& world, const IndexSettings& settings);

/// Everything that decides the result, as canonical JSON (the cache key). Threads are left out:
/// the engine is deterministic across thread counts.
nlohmann::json index_inputs_json(const packing::IndexVoidRatioDef& d);
nlohmann::json index_result_json(const packing::IndexVoidRatios& r);
Expected<packing::IndexVoidRatios> parse_index_result_json(const nlohmann::json& j, std::string_view source);

struct CachedIndex {
  packing::IndexVoidRatios values;
  nlohmann::json inputs;
  std::filesystem::path file;  ///< the cache record
  bool from_cache = false;
  std::filesystem::path library;  ///< the library record it was copied from (empty: none)
  double lookup_seconds = 0;   ///< the time this call took (the computation's own is in values)
};
/// The folder name of a request in the cache: "index-" + 16 hex digits of FNV-1a over the inputs.
std::string index_cache_name(const nlohmann::json& inputs);

/// The index library: read-only folders of index records laid out like a cache (data/index-library
/// in the source tree, data/index-library/README.md), looked up after the cache and before a
/// computation. Index void ratios converged at the quick study's sizes take 15 minutes of one core
/// per grading (docs/specimens.md §4); the library ships them for the built-in studies, so that
/// the main job measures D_r against converged ones without computing them. A record is used only
/// for exactly the same inputs (the cache key), and is copied into the cache with its origin.
/// The built-in library (the source tree's data/index-library, where it exists).
std::vector<std::filesystem::path> default_index_libraries();

/// Reads the record of `def` from `cache_dir`; else copies it from the first library that holds
/// it; else nothing (std::nullopt). An unreadable record or one of other inputs is an error
/// naming its file. A study calls this for every request before computing any, so that a bad
/// record stops it at once, not after the other requests' computations.
Expected<std::optional<CachedIndex>> lookup_index_void_ratios(const packing::IndexVoidRatioDef& def,
                                                              const std::filesystem::path& cache_dir,
                                                              const packing::Logger& log = {},
                                                              const std::vector<std::filesystem::path>& libraries = default_index_libraries());

/// lookup_index_void_ratios, else computes the record and writes it to the cache atomically.
Expected<CachedIndex> cached_index_void_ratios(const packing::IndexVoidRatioDef& def,
                                               const std::filesystem::path& cache_dir,
                                               const packing::Logger& log = {},
                                               const std::vector<std::filesystem::path>& libraries = default_index_libraries());

/// A specimen asked for at a D_r is prepared to within this of it: its e tolerance is at most
/// this × (e_max − e_min) (0.02 × 0.1–0.15 = 0.002–0.003, the e0 tolerance of the e0 targets).
inline constexpr double relative_density_tolerance = 0.02;

/// e0 of a relative density: e_max − D_r (e_max − e_min).
double void_ratio_at_relative_density(double d_r, double e_max, double e_min);

/// A grading's critical state line as the study uses it: the fit, read once from the record that
/// csl.json holds (a line fitted now and one read from the cache are the same record, so the same
/// bits), and the record itself for the files that report it (summary.json specimen.state.csl).
struct CriticalStateLine {
  analysis::CslFit fit;
  std::string warning;                ///< the points that were not a critical state ("": none)
  nlohmann::json record;              ///< csl.json's object (analysis::csl_json + grading, tests, ...)
};
/// The line of a csl.json object; the error names `source` and the key.
Expected<CriticalStateLine> critical_state_line(const nlohmann::json& record, std::string_view source);

/// The state reference of a specimen: what its target was, the e0 it asks for, and the index
/// void ratios and CSL it was measured against (specimen.json / summary.json "state").
struct StateReference {
  StateTarget target;
  double e0_target = -1;
  std::optional<CachedIndex> index;
  std::optional<CriticalStateLine> csl;  ///< the grading's line
  double p0 = 0;                      ///< [Pa]
};
/// Sets s.target_e0 and ref.e0_target from the target and the references (an error when a
/// reference it needs is missing or the e0 it gives is not positive).
Expected<void> resolve_target(SpecimenSpec& s, StateReference& ref);
/// The "state" record: target, references, and the realised e0, D_r and ψ.
nlohmann::json state_json(const StateReference& ref, double e0_realised);

}  // namespace grainlab::study
