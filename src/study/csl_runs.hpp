#pragma once
// The critical state line of a grading from drained tests (docs/specimens.md §8, the [csl]
// table): for every grading a built test uses, CIDC tests on specimens of that grading (the same
// sphere count, material and numerics as the study's first test of it) at an initial state
// (D_r or e0) from several p0', run to a large strain; each test's critical-state point (the
// analysis rule of SPEC §8: the last cs_window of ε_a, mean p' and e over it) and the fit
// e_cs = e_Γ − λ·(p'/p_a)^ξ (analysis::fit_critical_state_line). The state parameter of every
// test specimen of that grading is then ψ = e0 − e_cs(p0'), and a specimen can be asked for at
// a ψ.
//
// Cached like the index void ratios: the drained tests run in <cache>/csl-<hash>/<grading>-p<kPa>
// (ordinary, resumable test folders, never recomputed once finished), the fit and its figure are
// <cache>/csl-<hash>/csl.json and csl.svg; the hash is over the tests' full inputs.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/expected.hpp"
#include "study/runner.hpp"

namespace grainlab::study {

struct CslSettings {
  bool compute = false;
  std::vector<double> p0{100e3, 400e3, 1600e3};  ///< consolidation stresses of the drained tests [Pa]
  StateTarget initial{StateKind::RelativeDensity, 0.42};
  double final_strain = 0.30;
  double strain_rate = 0;      ///< [1/s]; 0 = the study's [shear] rate
  double output_interval = 0;  ///< 0 = the study's
};

struct CslRecord {
  std::string grading;
  CriticalStateLine line;          ///< the fit and csl.json's record (analysis::csl_json, "grading", "tests")
  std::filesystem::path dir;       ///< <cache>/csl-<hash>
  bool from_cache = false;         ///< csl.json was there already
  double wall_seconds = 0;         ///< of this call (the tests' own times are in their summaries)
};

/// The drained tests of one grading's line, built from `base` (a test of that grading).
std::vector<TestSpec> csl_tests(const TestSpec& base, const CslSettings& s, const std::string& grading);

/// Runs (or reads from the cache) the line of every grading in `gradings` (name → a test that
/// uses it). `resolve` gives the drained tests their e0 targets (the study's index machinery).
using ResolveFn = std::function<Expected<std::vector<TestSpec>>(std::vector<TestSpec>)>;
Expected<std::map<std::string, CslRecord>> run_csls(const std::map<std::string, TestSpec>& gradings,
                                                    const CslSettings& s, const std::filesystem::path& cache,
                                                    int jobs, const ResolveFn& resolve, const RunOptions& o);

}  // namespace grainlab::study
