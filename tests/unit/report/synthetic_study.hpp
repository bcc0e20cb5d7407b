#pragma once
// A small synthetic study folder in the documented layout (docs/analysis.md): one folder per
// test with history.csv and summary.json. The curves are analytic (not DEM): loose-like
// undrained responses: monotone for Cu < 2, a first peak and softening for wider gradings
// (as the study found), and one drained test.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/rng.hpp"
#include "labdata/history.hpp"

namespace grainlab::report::testing {

/// The undrained response of a synthetic test: the default (as above), p′ falling to zero
/// (liquefied), or p′ rising from the start (dilative, q to about 15 MPa).
enum class SyntheticShape { Default, Liquefied, Dilative };

struct SyntheticTest {
  int index;
  double cu, e0;
  bool drained;
  int n_spheres;
  double box_mm;
  SyntheticShape shape = SyntheticShape::Default;
  nlohmann::json state = nullptr;  ///< /specimen/state; left out when null (an older summary)
  nlohmann::json size = nullptr;   ///< /specimen/size; left out when null
  std::string grading;             ///< /study/grading; left out when empty
};

inline void write_synthetic_run(const std::filesystem::path& dir, const SyntheticTest& t, std::uint64_t seed) {
  std::filesystem::create_directories(dir);
  Rng rng(seed);
  const double p0 = 400;  // kPa
  std::string csv;
  for (const auto& c : labdata::history_columns()) csv += (csv.empty() ? "" : ",") + c;
  csv += "\n";
  // Undrained: q = A·x·e^(1−x) + B·ε², x = ε/0.015; larger Cu → weaker first peak, less recovery.
  const double A = 420 - 40 * t.cu, B = 2.5e4 / t.cu;
  for (int i = 0; i <= 400; ++i) {
    const double ea = 0.0005 * i;
    double q, p, ev = 0;
    if (t.drained) {
      q = 900 * (1 - std::exp(-ea / 0.02));
      p = p0 + q / 3;
      ev = 0.01 * (ea / 0.03) * std::exp(1 - ea / 0.03) - 0.05 * ea;
    } else if (t.shape == SyntheticShape::Liquefied) {
      p = p0 * std::max(0.003, 1 - ea / 0.03);
      q = 1.1 * p * (1 - std::exp(-ea / 0.002));
    } else if (t.shape == SyntheticShape::Dilative) {
      q = 15000 * (1 - std::exp(-ea / 0.03));
      p = p0 + 0.6 * q;
    } else {
      const double x = ea / 0.015;
      // Narrow gradings (Cu < 2) harden monotonically; wide ones peak, soften, then recover.
      q = t.cu < 2 ? 350 * (1 - std::exp(-ea / 0.01)) + 2500 * ea : A * x * std::exp(1 - x) + B * ea * ea;
      p = p0 * (1 - (0.25 + 0.06 * t.cu) * (ea / 0.04) * std::exp(1 - ea / 0.04)) + 0.15 * q;
    }
    q += 1.0 * rng.normal();
    const double s3 = p - q / 3, s1 = s3 + q, du = t.drained ? 0 : p0 - s3;
    const double e = t.e0 - (1 + t.e0) * ev;
    csv += fmt::format("{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.4g},{:.3g},{:.3g},{:.3g},{:.3g},{:.6g},{:.6g},{:.3g}\n",
                       0.01 * i, ea, ev, ea - ev / 3, s1, s3, s3, q, p, du, e, 4.6 - 0.5 * ea, 2e-3, 3e-4, 2e-4, 1e-7,
                       q * 1.01, p * 0.99, 0.01);
  }
  std::ofstream(dir / "history.csv") << csv;
  // Grading: a log-linear curve with d50 = 0.9 mm and the given Cu.
  nlohmann::json curve = {{"d_mm", nlohmann::json::array()}, {"passing", nlohmann::json::array()}};
  const double s = 2 * std::log(t.cu);  // ln d linear in passing: Cu = d60/d10 = e^(s/2)
  for (int k = 0; k <= 10; ++k) {
    const double P = 0.05 + 0.09 * k;
    curve["d_mm"].push_back(0.9 * std::exp(s * (P - 0.5)));
    curve["passing"].push_back(P);
  }
  nlohmann::json j = {
      {"schema", labdata::summary_schema},
      {"test", {{"name", fmt::format("test{}", t.index)}, {"index", t.index}, {"loading", t.drained ? "CIDC" : "CIUC"},
                {"p0_kPa", p0}, {"final_strain", 0.2}, {"strain_rate_per_s", 0.5}}},
      {"specimen", {{"n_spheres", t.n_spheres}, {"box_mm", {t.box_mm, t.box_mm, t.box_mm}}, {"e0", t.e0}, {"z0", 4.6},
                    {"e_max", 0.55 + 0.45 * std::exp(-0.35 * t.cu)}, {"e_min", 0.30 + 0.30 * std::exp(-0.35 * t.cu)},
                    {"grading", {{"cu", t.cu}, {"d10_mm", 0.9 * std::exp(s * -0.4)}, {"d50_mm", 0.9},
                                 {"d60_mm", 0.9 * std::exp(s * 0.1)}, {"curve", curve}}}}},
      {"numerics", {{"time_step_s", 8e-8}, {"damping", 0.628}, {"density_scale", 1.0},
                    {"particle_law", {{"law", "linear"}, {"kn_N_per_m", 3e7}, {"ks_N_per_m", 1e7}, {"mu", 0.453}}},
                    {"mass_scaling_d_mm", 0.0}, {"seed", seed}, {"max_inertial_number", 4e-4}}},
      {"provenance", {{"version", "synthetic"}, {"git_revision", "test"}, {"started_utc", "2026-01-01T00:00:00Z"}}},
      {"wall_time_s", 100.0 * t.index}};
  if (!t.state.is_null()) j["specimen"]["state"] = t.state;
  if (!t.size.is_null()) j["specimen"]["size"] = t.size;
  if (!t.grading.empty()) j["study"] = {{"study", "synthetic"}, {"grading", t.grading}};
  std::ofstream(dir / "summary.json") << j.dump(2);
}

/// The study's Table 2 cases (Cu, e0, loading, spheres, box) as synthetic runs under `root`.
inline void write_synthetic_study(const std::filesystem::path& root) {
  const SyntheticTest tests[] = {{1, 1.1, 0.691, true, 2429, 12, SyntheticShape::Default, nullptr, nullptr, ""},
                                 {2, 1.1, 0.660, false, 2429, 12, SyntheticShape::Default, nullptr, nullptr, ""},
                                 {3, 1.4, 0.635, false, 10364, 20, SyntheticShape::Default, nullptr, nullptr, ""},
                                 {4, 2.5, 0.539, false, 18122, 16, SyntheticShape::Default, nullptr, nullptr, ""},
                                 {5, 5.0, 0.443, false, 16417, 10, SyntheticShape::Default, nullptr, nullptr, ""}};
  for (const auto& t : tests) write_synthetic_run(root / fmt::format("test{}", t.index), t, 100 + t.index);
}

}  // namespace grainlab::report::testing
