#include "study/specimen_state.hpp"

#include <limits>
#include <chrono>
#include <cmath>
#include <fstream>

#include <fmt/format.h>

#include "analysis/critical_state_line.hpp"
#include "core/hash.hpp"
#include "core/output_dir.hpp"
#include "core/version.hpp"
#include "grading/grading.hpp"
#include "io/provenance.hpp"
#include "study/runner.hpp"

namespace grainlab::study {
namespace fs = std::filesystem;
using nlohmann::json;

std::string_view state_key(StateKind k) {
  switch (k) {
    case StateKind::VoidRatio: return "e0";
    case StateKind::RelativeDensity: return "relative_density";
    case StateKind::StateParameter: return "state_parameter";
  }
  return "e0";
}

packing::IndexVoidRatioDef index_request(const grading::GradingCurve& grading, std::size_t spheres, double density,
                                         const dem::WorldDef& world, const IndexSettings& st) {
  packing::IndexVoidRatioDef d;
  d.grading = grading;
  d.spheres = st.spheres > 0 ? st.spheres : spheres;
  d.stress = st.stress;
  d.compaction_stress = st.compaction_stress;
  d.mu_high = st.mu_high;
  d.density = density;
  // Every sphere is at least d_min (the packing scales d < d_m only): a scale at or below it
  // is the unscaled computation, under the unscaled key.
  d.mass_scaling_d_m = st.mass_scaling_d_m > grading.d_min() ? st.mass_scaling_d_m : 0.0;
  d.seed = st.seed;
  d.world = world;
  d.settle_inertial_times = st.settle_inertial_times;
  d.settle_e_change = st.settle_e_change;
  d.growth_inertial_number = st.growth_inertial_number;
  d.max_steps = st.max_steps;
  return d;
}

Expected<packing::IndexVoidRatioDef> index_request(const SpecimenSpec& s, const IndexSettings& st, int threads) {
  if (s.source != SpecimenSource::Build)
    return make_error("index void ratios need a specimen built from a grading (not a checkpoint or packing)");
  dem::WorldDef w = s.world;
  w.threads = std::max(1, threads);
  if (s.curve) return index_request(*s.curve, s.spheres, s.density, w, st);
  auto c = grading::make_grading(s.grading);
  if (!c) return c.error();
  return index_request(*c, s.spheres, s.density, w, st);
}

json index_inputs_json(const packing::IndexVoidRatioDef& d) {
  json dm = json::array(), pass = json::array();
  for (double x : d.grading.diameters()) dm.push_back(x);
  for (double x : d.grading.passing()) pass.push_back(x);
  const auto& w = d.world;
  // Bump "method" when index_void_ratios changes in a way that changes its results: old records
  // are then never taken for new ones.
  json j = {{"method", "grainlab.index_void_ratios/1"},
          {"grading", {{"d_m", dm}, {"passing", pass}}},
          {"spheres", d.spheres},
          {"seed", d.seed},
          {"stress_Pa", d.stress},
          {"compaction_stress_Pa", d.compaction_stress},
          {"mu_high", d.mu_high},
          {"density_kg_per_m3", d.density},
          {"mass_scaling_d_m", d.mass_scaling_d_m},
          {"loose_void_ratio", d.loose_void_ratio},
          {"with_e_max", d.with_e_max},
          {"growth_inertial_number", d.growth_inertial_number},
          {"settle_inertial_times", d.settle_inertial_times},
          {"settle_e_change", d.settle_e_change},
          {"max_steps", d.max_steps},
          {"particle_law", io::law_json(w.particle_law)},
          {"wall_law", io::law_json(w.wall_law)},
          {"time_step_s", w.time_step},
          {"time_step_safety", w.time_step_safety},
          {"local_damping", w.local_damping},
          {"density_scale", w.density_scale},
          {"skin_m", w.skin},
          {"resort_every", w.resort_every}};
  // A periodic cell's index void ratios are its own (no wall layers); the key says so only for
  // it, so that the records of wall-box specimens keep the names they had.
  if (w.boundary == dem::Boundary::Periodic) j["boundary"] = "periodic";
  return j;
}

json index_result_json(const packing::IndexVoidRatios& r) {
  return {{"e_min", r.e_min},
          {"e_max", r.e_max},
          {"e_min_end", r.e_min_end},
          {"e_max_end", r.e_max_end},
          {"e_min_measurement_sphere", r.e_min_measurement_sphere},
          {"e_max_measurement_sphere", r.e_max_measurement_sphere},
          {"e_min_creep_rate_per_s", r.e_min_creep_rate},
          {"e_max_creep_rate_per_s", r.e_max_creep_rate},
          {"e_min_creep_steps", r.e_min_creep_steps},
          {"e_max_creep_steps", r.e_max_creep_steps},
          {"e_min_change_per_settle_window", r.e_min_change_per_window},
          {"e_max_change_per_settle_window", r.e_max_change_per_window},
          {"e_min_unbalanced_max_ratio", r.e_min_unbalanced},
          {"e_max_unbalanced_max_ratio", r.e_max_unbalanced},
          {"e_min_coordination_no_rattlers", r.e_min_coordination},
          {"e_max_coordination_no_rattlers", r.e_max_coordination},
          {"settle_window_steps", r.settle_window},
          {"box_mm", r.box_length * 1e3},
          {"d_max_mm", r.d_max * 1e3},
          {"d50_mm", r.d50 * 1e3},
          {"box_over_d_max", r.d_max > 0 ? r.box_length / r.d_max : 0.0},
          {"box_over_d50", r.d50 > 0 ? r.box_length / r.d50 : 0.0},
          {"time_step_s", r.time_step},
          {"steps", r.steps},
          {"wall_time_s", r.wall_seconds}};
}

Expected<packing::IndexVoidRatios> parse_index_result_json(const json& j, std::string_view source) {
  packing::IndexVoidRatios r;
  try {
    r.e_min = j.at("e_min").get<double>();
    r.e_max = j.at("e_max").get<double>();
    r.e_min_end = j.at("e_min_end").get<std::string>();
    r.e_max_end = j.at("e_max_end").get<std::string>();
    // null: the box held no measurement sphere (NaN; records before this wrote 0).
    auto number_or_nan = [](const json& v) {
      return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
    };
    r.e_min_measurement_sphere = number_or_nan(j.at("e_min_measurement_sphere"));
    r.e_max_measurement_sphere = number_or_nan(j.at("e_max_measurement_sphere"));
    r.e_min_creep_rate = j.at("e_min_creep_rate_per_s").get<double>();
    r.e_max_creep_rate = j.at("e_max_creep_rate_per_s").get<double>();
    r.e_min_creep_steps = j.at("e_min_creep_steps").get<std::uint64_t>();
    r.e_max_creep_steps = j.at("e_max_creep_steps").get<std::uint64_t>();
    r.e_min_change_per_window = j.at("e_min_change_per_settle_window").get<double>();
    r.e_max_change_per_window = j.at("e_max_change_per_settle_window").get<double>();
    r.e_min_unbalanced = j.at("e_min_unbalanced_max_ratio").get<double>();
    r.e_max_unbalanced = j.at("e_max_unbalanced_max_ratio").get<double>();
    // (absent from records written before it was kept)
    r.e_min_coordination = j.value("e_min_coordination_no_rattlers", std::numeric_limits<double>::quiet_NaN());
    r.e_max_coordination = j.value("e_max_coordination_no_rattlers", std::numeric_limits<double>::quiet_NaN());
    r.settle_window = j.at("settle_window_steps").get<std::uint64_t>();
    r.box_length = j.at("box_mm").get<double>() * 1e-3;
    r.d_max = j.at("d_max_mm").get<double>() * 1e-3;
    r.d50 = j.at("d50_mm").get<double>() * 1e-3;
    r.time_step = j.at("time_step_s").get<double>();
    r.steps = j.at("steps").get<std::uint64_t>();
    r.wall_seconds = j.at("wall_time_s").get<double>();
  } catch (const std::exception& e) {
    return make_error("{}: not an index void ratio record ({})", source, e.what());
  }
  if (!(std::isfinite(r.e_min) && std::isfinite(r.e_max) && r.e_min > 0 && r.e_max > r.e_min))
    return make_error("{}: e_min {} and e_max {}: expected 0 < e_min < e_max", source, r.e_min, r.e_max);
  r.phi_max = 1.0 / (1.0 + r.e_min);
  r.phi_min = 1.0 / (1.0 + r.e_max);
  return r;
}

std::string index_cache_name(const json& inputs) {
  const std::string text = inputs.dump();
  StateHasher h;
  h.add_bytes(text.data(), text.size());
  return fmt::format("index-{:016x}", h.value());
}

std::vector<fs::path> default_index_libraries() {
#ifdef GRAINLAB_INDEX_LIBRARY
  std::error_code ec;
  if (fs::is_directory(GRAINLAB_INDEX_LIBRARY, ec)) return {fs::path(GRAINLAB_INDEX_LIBRARY)};
#endif
  return {};
}

namespace {

// A record of exactly these inputs (the folder name is only a hash), or an error naming the file.
Expected<json> read_index_record(const fs::path& file, const json& inputs, const char* what) {
  std::ifstream in(file);
  json rec;
  try {
    rec = json::parse(in);
  } catch (const std::exception& e) {
    return make_error("{}: unreadable {} record ({}); remove it to recompute", file.string(), what, e.what());
  }
  if (!rec.contains("inputs") || rec["inputs"] != inputs)
    return make_error("{}: the {} record's inputs differ from this request's (hash collision or an edited file); "
                      "remove the folder to recompute",
                      file.string(), what);
  return rec;
}

}  // namespace

Expected<std::optional<CachedIndex>> lookup_index_void_ratios(const packing::IndexVoidRatioDef& def,
                                                              const fs::path& cache_dir, const packing::Logger& log,
                                                              const std::vector<fs::path>& libraries) {
  const auto t0 = std::chrono::steady_clock::now();
  CachedIndex out;
  out.inputs = index_inputs_json(def);
  const std::string name = index_cache_name(out.inputs);
  const fs::path folder = cache_dir / name;
  out.file = folder / "index.json";
  auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  if (fs::exists(out.file)) {
    auto rec = read_index_record(out.file, out.inputs, "cache");
    if (!rec) return rec.error();
    auto v = parse_index_result_json(rec->value("result", json::object()), out.file.string());
    if (!v) return v.error();
    out.values = *v;
    out.from_cache = true;
    if (rec->contains("copied_from") && (*rec)["copied_from"].is_string())
      out.library = (*rec)["copied_from"].get<std::string>();
    out.lookup_seconds = since();
    if (log)
      log(fmt::format("index void ratios from the cache {}: e_min {:.4f}, e_max {:.4f} (computed in {:.0f} s)",
                      out.file.string(), out.values.e_min, out.values.e_max, out.values.wall_seconds));
    return std::optional<CachedIndex>(std::move(out));
  }
  for (const fs::path& lib : libraries) {
    const fs::path file = lib / name / "index.json";
    if (!fs::exists(file)) continue;
    auto rec = read_index_record(file, out.inputs, "index library");
    if (!rec) return rec.error();
    auto v = parse_index_result_json(rec->value("result", json::object()), file.string());
    if (!v) return v.error();
    out.values = *v;
    out.library = file;
    // Into the cache, so that the study folder holds every reference it used (and a worker of an
    // MPI run reads it there); the record keeps its own provenance and says where it came from.
    (*rec)["copied_from"] = file.string();
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) return make_error("cannot create '{}': {}", folder.string(), ec.message());
    if (auto r = write_text_file_atomic(out.file, rec->dump(1) + "\n"); !r) return r.error();
    out.lookup_seconds = since();
    if (log) {
      const json prov = rec->value("provenance", json::object());
      log(fmt::format("index void ratios from the index library {}: e_min {:.4f} ({}), e_max {:.4f} ({}) (computed in "
                      "{:.0f} s by grainlab {} on {}, {})",
                      file.string(), out.values.e_min, out.values.e_min_end, out.values.e_max, out.values.e_max_end,
                      out.values.wall_seconds, prov.value("git_revision", "?"), prov.value("host", "?"),
                      prov.value("started_utc", "?")));
    }
    return std::optional<CachedIndex>(std::move(out));
  }
  return std::optional<CachedIndex>{};
}

Expected<CachedIndex> cached_index_void_ratios(const packing::IndexVoidRatioDef& def, const fs::path& cache_dir,
                                               const packing::Logger& log, const std::vector<fs::path>& libraries) {
  const auto t0 = std::chrono::steady_clock::now();
  auto found = lookup_index_void_ratios(def, cache_dir, log, libraries);
  if (!found) return found.error();
  if (*found) return **found;
  CachedIndex out;
  out.inputs = index_inputs_json(def);
  const fs::path folder = cache_dir / index_cache_name(out.inputs);
  out.file = folder / "index.json";
  auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  if (log)
    log(fmt::format("index void ratios: computing for {} spheres (cached in {})", def.spheres, folder.string()));
  auto v = packing::index_void_ratios(def, log);
  if (!v) return v.error();
  out.values = *v;
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return make_error("cannot create '{}': {}", folder.string(), ec.message());
  json rec = {{"schema", "grainlab.index_void_ratios/1"},
              {"inputs", out.inputs},
              {"result", index_result_json(out.values)},
              {"provenance", io::provenance_json("index void ratios")}};
  if (auto r = write_text_file_atomic(out.file, rec.dump(1) + "\n"); !r) return r.error();
  out.lookup_seconds = since();
  return out;
}

double void_ratio_at_relative_density(double d_r, double e_max, double e_min) {
  return e_max - d_r * (e_max - e_min);
}

Expected<void> resolve_target(SpecimenSpec& s, StateReference& ref) {
  switch (ref.target.kind) {
    case StateKind::VoidRatio:
      ref.e0_target = s.target_e0;
      return {};
    case StateKind::RelativeDensity: {
      if (!ref.index) return make_error("relative_density: no index void ratios were computed");
      const auto& v = ref.index->values;
      if (!(v.e_max > v.e_min)) return make_error("relative_density: e_max {} is not above e_min {}", v.e_max, v.e_min);
      s.target_e0 = ref.e0_target = void_ratio_at_relative_density(ref.target.value, v.e_max, v.e_min);
      // The tolerance in e that keeps D_r within ±relative_density_tolerance of the target.
      s.e_tolerance = std::min(s.e_tolerance, relative_density_tolerance * (v.e_max - v.e_min));
      return {};
    }
    case StateKind::StateParameter: {
      if (!ref.csl) return make_error("state_parameter: no critical state line for this grading");
      const double e_cs = ref.csl->fit(ref.p0);
      s.target_e0 = ref.e0_target = e_cs + ref.target.value;
      if (!(s.target_e0 > 0)) return make_error("state_parameter {}: e0 = e_cs {} + psi is not positive", ref.target.value, e_cs);
      return {};
    }
  }
  return {};
}

Expected<CriticalStateLine> critical_state_line(const json& record, std::string_view source) {
  auto fit = analysis::parse_csl_json(record, source);
  if (!fit) return fit.error();
  CriticalStateLine line{*fit, {}, record};
  if (record.contains("warning") && record.at("warning").is_string()) line.warning = record.at("warning").get<std::string>();
  return line;
}

json state_json(const StateReference& ref, double e0) {
  json j = {{"target", {{"kind", std::string(state_key(ref.target.kind))}, {"value", ref.target.value}}},
            {"e0_target", ref.e0_target},
            {"e0", e0}};
  if (ref.index) {
    const auto& v = ref.index->values;
    j["D_r"] = (v.e_max - e0) / (v.e_max - v.e_min);
    j["index_void_ratios"] = index_result_json(v);
    j["index_void_ratios"]["cache_file"] = ref.index->file.string();
    j["index_void_ratios"]["from_cache"] = ref.index->from_cache;
    if (!ref.index->library.empty()) j["index_void_ratios"]["from_index_library"] = ref.index->library.string();
    j["index_void_ratios"]["lookup_time_s"] = ref.index->lookup_seconds;
    j["index_void_ratios"]["inputs"] = ref.index->inputs;
  } else {
    j["D_r"] = nullptr;
  }
  if (ref.csl) {
    j["e_cs_at_p0"] = ref.csl->fit(ref.p0);
    j["psi"] = ref.csl->fit.state_parameter(e0, ref.p0);
    j["csl"] = ref.csl->record;
  } else {
    j["psi"] = nullptr;
  }
  return j;
}

}  // namespace grainlab::study
