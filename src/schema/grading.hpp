#pragma once
// A grading ([gradings.NAME] in a study, [grading] in a prepare config), one of:
//
//   family = "log-linear"   d50_mm = 0.9, cu = 1.1     a family by its d50 and Cu; lognormal may add
//   (or "lognormal")        dmin_mm, dmax_mm           truncation sizes
//   file = "cu_5.csv"                                  a sieve CSV (relative to the config file)
//   d_mm = [...], passing_percent = [...]              the curve's points
//
// A tabulated curve (file or points) has no family keys; its d50 and Cu are its own.
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "core/expected.hpp"
#include "grading/grading.hpp"

namespace grainlab::schema {

struct GradingDef {
  grading::FamilyDef family{.family = grading::Family::LogLinear, .d50_m = 0.9e-3, .cu = 1.1, .d_min_m = {}, .d_max_m = {}};
  std::optional<grading::GradingCurve> curve;  ///< a sieve file or points: replaces the family

  /// The curve: the tabulated one, or the family's.
  Expected<grading::GradingCurve> make_curve() const;
  /// d50 [m] and Cu of the grading (the curve's own when tabulated).
  grading::FamilyDef summary() const;
};

/// The table's keys (family, d50_mm, cu, dmin_mm, dmax_mm; or the curve's points as d_mm and
/// passing_percent, a sieve file's too), every value written: a record of what defines it.
nlohmann::json grading_json(const GradingDef& g);

/// Reads the grading of table `table`; a relative file is taken from `base_dir`. Errors name
/// FILE:LINE, the key and what is expected.
Expected<GradingDef> read_grading(config::Config& c, const std::string& table, const std::filesystem::path& base_dir);

}  // namespace grainlab::schema
