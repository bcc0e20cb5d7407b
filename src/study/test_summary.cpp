#include "study/test_summary.hpp"

#include <fstream>
#include <stdexcept>

#include <fmt/core.h>

#include "analysis/results_json.hpp"
#include "labdata/history.hpp"

namespace grainlab::study {
namespace {

using nlohmann::json;

// null (a value that does not exist) is NaN.
double number_or_nan(const json& j, const char* key) {
  if (!j.contains(key) || j.at(key).is_null()) return analysis::nan;
  return j.at(key).get<double>();
}

ConsolidationEnd consolidation_end(const json& c) {
  return {c.at("converged").get<bool>(), c.at("ended").get<std::string>(), c.at("unbalanced_max").get<double>()};
}

StateKind state_kind_from(const std::string& key) {
  for (StateKind k : {StateKind::VoidRatio, StateKind::RelativeDensity, StateKind::StateParameter})
    if (state_key(k) == key) return k;
  throw std::invalid_argument("state.target.kind: unknown value '" + key + "'");
}

}  // namespace

Expected<SpecimenRecord> specimen_record_from_json(const json& j, std::string_view source) {
  SpecimenRecord r;
  try {
    r.n_spheres = j.at("n_spheres").get<std::size_t>();
    const json& box = j.at("box_mm");
    for (std::size_t k = 0; k < 3; ++k) r.box_mm[k] = box.at(k).get<double>();
    r.e0 = j.at("e0").get<double>();
    r.z0 = j.at("z0").get<double>();
    r.cu = j.at("grading").at("cu").get<double>();
    if (j.contains("target_e0")) r.target_e0 = j.at("target_e0").get<double>();
    r.source = j.at("preparation").at("source").get<std::string>();
    if (j.contains("state")) {
      const json& st = j.at("state");
      StateRecord s;
      s.target.kind = state_kind_from(st.at("target").at("kind").get<std::string>());
      s.target.value = st.at("target").at("value").get<double>();
      s.d_r = number_or_nan(st, "D_r");
      s.psi = number_or_nan(st, "psi");
      r.state = s;
    }
    r.consolidation = consolidation_end(j.at("consolidation"));
    if (j.contains("reconsolidation")) r.reconsolidation = consolidation_end(j.at("reconsolidation"));
    if (j.contains("rest_check")) {
      const json& rc = j.at("rest_check");
      r.rest_check = RestCheckRecord{rc.at("relaxation").get<double>(), rc.at("inertial_times").get<double>(),
                                     rc.at("sliding_fraction_end").get<double>()};
    }
    if (j.contains("size")) {  // absent in records written before the size rule
      const json& size = j.at("size");
      r.size = SizeRecord{size.at("representative").get<bool>(), size.at("rule").get<std::string>(),
                          size.at("box_over_d_max").get<double>(), size.at("box_over_d50").get<double>()};
    }
  } catch (const std::exception& e) {
    return make_error("{}: not a specimen record: {}", source, e.what());
  }
  r.document = j;
  return r;
}

Expected<TestSummary> summary_from_json(const json& j, std::string_view source) {
  TestSummary s;
  try {
    if (!labdata::summary_schema_accepted(j.at("schema")))
      return make_error("{}: schema '{}', expected '{}' (or the older 'grainlab.summary/1')", source,
                        j.at("schema").get<std::string>(), labdata::summary_schema);
    const json& t = j.at("test");
    s.name = t.at("name").get<std::string>();
    auto loading = triaxial::parse_drainage(t.at("loading").get<std::string>());
    if (!loading) return make_error("{}: test.loading: {}", source, loading.error().message);
    s.loading = *loading;
    s.p0 = t.at("p0_kPa").get<double>() * 1e3;
    s.strain_rate = t.at("strain_rate_per_s").get<double>();
    s.max_inertial_number = j.at("numerics").at("max_inertial_number").get<double>();
    const json& c = j.at("checks");
    s.checks = {c.at("max_abs_eps_v").get<double>(), c.at("max_sigma3_error").get<double>(),
                c.at("mean_sigma3_error").get<double>(), c.at("max_love_weber_p_deviation").get<double>()};
    for (const auto& w : j.at("warnings")) s.warnings.push_back(w.get<std::string>());
    s.wall_time_s = j.at("wall_time_s").get<double>();
    const json& res = j.at("results");
    if (res.value("status", "") == "failed") {
      s.results_error = res.value("error", "");
    } else {
      auto r = analysis::results_from_json(res, fmt::format("{}: results", source));
      if (!r) return r.error();
      s.results = std::move(*r);
    }
    auto sp = specimen_record_from_json(j.at("specimen"), fmt::format("{}: specimen", source));
    if (!sp) return sp.error();
    s.specimen = std::move(*sp);
  } catch (const std::exception& e) {
    return make_error("{}: not a test summary: {}", source, e.what());
  }
  s.document = j;
  return s;
}

Expected<TestSummary> read_summary(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return make_error("cannot read '{}'", file.string());
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception& e) {
    return make_error("{}: {}", file.string(), e.what());
  }
  return summary_from_json(j, file.string());
}

}  // namespace grainlab::study
