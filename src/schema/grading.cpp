#include "schema/grading.hpp"

#include <vector>

#include <fmt/format.h>

namespace grainlab::schema {

using config::Range;

Expected<grading::GradingCurve> GradingDef::make_curve() const {
  if (curve) return *curve;
  return grading::make_grading(family);
}

grading::FamilyDef GradingDef::summary() const {
  grading::FamilyDef f = family;
  if (curve) {
    const auto ch = curve->characteristics();
    f.d50_m = ch.d50;
    f.cu = ch.cu;
  }
  return f;
}

nlohmann::json grading_json(const GradingDef& g) {
  if (g.curve) {
    std::vector<double> d, p;
    for (double v : g.curve->diameters()) d.push_back(v * 1e3);
    for (double v : g.curve->passing()) p.push_back(v * 100);
    return {{"d_mm", d}, {"passing_percent", p}};
  }
  nlohmann::json j = {{"family", std::string(grading::family_name(g.family.family))},
                      {"d50_mm", g.family.d50_m * 1e3},
                      {"cu", g.family.cu}};
  if (g.family.d_min_m) j["dmin_mm"] = *g.family.d_min_m * 1e3;
  if (g.family.d_max_m) j["dmax_mm"] = *g.family.d_max_m * 1e3;
  return j;
}

Expected<GradingDef> read_grading(config::Config& c, const std::string& table, const std::filesystem::path& base_dir) {
  const std::string t = table + ".";
  GradingDef g;
  auto file = c.optional_string(t + "file");
  if (!file) return file.error();
  const bool points = c.has(t + "d_mm") || c.has(t + "passing_percent");
  if (*file && points)
    return make_error("{}: [{}]: give file or d_mm/passing_percent, not both", c.origin(t + "file"), table);
  if (*file) {
    std::filesystem::path p = **file;
    if (p.is_relative()) p = base_dir / p;
    auto curve = grading::read_sieve_csv(p);
    if (!curve) return make_error("{}: {}file: {}", c.origin(t + "file"), t, curve.error().message);
    g.curve = *curve;
    return g;
  }
  if (points) {
    auto dmm = c.numbers(t + "d_mm", {}, Range::positive());
    if (!dmm) return dmm.error();
    auto pp = c.numbers(t + "passing_percent", {}, Range::closed(0, 100));
    if (!pp) return pp.error();
    if (dmm->size() != pp->size() || dmm->size() < 2)
      return make_error("{}: {}d_mm and passing_percent: expected two lists of the same length (≥ 2), got {} and {}",
                        c.origin(t + "d_mm"), t, dmm->size(), pp->size());
    std::vector<double> d = *dmm, q = *pp;
    for (auto& v : d) v *= 1e-3;
    for (auto& v : q) v *= 0.01;
    auto curve = grading::GradingCurve::from_points(d, q);
    if (!curve) return make_error("{}: [{}]: {}", c.origin(t + "d_mm"), table, curve.error().message);
    g.curve = *curve;
    return g;
  }
  auto fam = c.choice(t + "family", "log-linear", {"log-linear", "lognormal"});
  if (!fam) return fam.error();
  g.family.family = grading::parse_family(*fam).value();
  auto d50 = c.number(t + "d50_mm", g.family.d50_m * 1e3, Range::positive());
  if (!d50) return d50.error();
  g.family.d50_m = *d50 * 1e-3;
  auto cu = c.number(t + "cu", g.family.cu, Range::closed(1, 1e3));
  if (!cu) return cu.error();
  g.family.cu = *cu;
  for (const auto& [key, out] : {std::pair<const char*, std::optional<double>*>{"dmin_mm", &g.family.d_min_m},
                                 std::pair<const char*, std::optional<double>*>{"dmax_mm", &g.family.d_max_m}}) {
    auto v = c.optional_number(t + key, Range::positive());
    if (!v) return v.error();
    if (*v) *out = **v * 1e-3;
  }
  if (auto v = g.family.validate(); !v) {
    // A truncation size is the likelier culprit when one is given (e.g. for the log-linear family).
    const std::string key = c.has(t + "dmin_mm") ? t + "dmin_mm" : c.has(t + "dmax_mm") ? t + "dmax_mm" : t + "cu";
    return make_error("{}: [{}]: {}", c.origin(key), table, v.error().message);
  }
  return g;
}

}  // namespace grainlab::schema
