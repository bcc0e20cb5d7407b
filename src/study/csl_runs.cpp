#include "study/csl_runs.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>

#include <fmt/format.h>

#include "analysis/critical_state_line.hpp"
#include "core/hash.hpp"
#include "core/output_dir.hpp"
#include "io/provenance.hpp"
#include "labdata/history.hpp"
#include "plot/figure.hpp"
#include "report/csl_figure.hpp"
#include "study/work_pool.hpp"

namespace grainlab::study {
namespace fs = std::filesystem;
using nlohmann::json;

std::vector<TestSpec> csl_tests(const TestSpec& base, const CslSettings& s, const std::string& grading) {
  std::vector<TestSpec> out;
  for (double p0 : s.p0) {
    TestSpec t = base;
    t.name = fmt::format("{}-p{:g}", grading, p0 / 1e3);
    t.shear.drainage = triaxial::Drainage::Drained;
    t.shear.p0 = p0;
    t.shear.final_strain = s.final_strain;
    if (s.strain_rate > 0) {
      t.shear.strain_rate = s.strain_rate;
      t.shear.inertial_number = 0;
    }
    if (s.output_interval > 0) t.shear.output_interval = s.output_interval;
    t.consolidation.p0 = p0;
    t.snapshot_strains.clear();
    t.contact_network = false;
    SpecimenSpec& sp = t.specimen;
    sp.method = SpecimenSpec::Method::Prepared;
    sp.state = s.initial;
    sp.target_e0 = s.initial.kind == StateKind::VoidRatio ? s.initial.value : -1;
    sp.state_ref.reset();
    t.origin = TestOrigin{};
    t.origin.csl = t.origin.grading = grading;
    t.request = nullptr;  // the cache folder's name is the hash of its inputs (test_inputs_json)
    out.push_back(std::move(t));
  }
  return out;
}

namespace {

// Everything that decides a drained test's result (its folder name in the cache).
json test_inputs_json(const TestSpec& t) {
  const SpecimenSpec& s = t.specimen;
  json g;
  if (s.curve) {
    g = {{"d_m", s.curve->diameters()}, {"passing", s.curve->passing()}};
  } else {
    g = {{"family", std::string(grading::family_name(s.grading.family))}, {"d50_m", s.grading.d50_m}, {"cu", s.grading.cu}};
  }
  json key = {{"grading", g},
          {"spheres", s.spheres},
          {"seed", s.seed},
          {"density", s.density},
          {"mass_scaling_d_m", s.mass_scaling_d_m},
          {"method", std::string(packing::prep_method_name(s.prep_method))},
          {"state", {{"kind", std::string(state_key(s.state.kind))}, {"value", s.state.value}}},
          {"e0_target", s.target_e0},
          {"box_m", s.box_length},
          {"particle_law", io::law_json(s.world.particle_law)},
          {"wall_law", io::law_json(s.world.wall_law)},
          {"damping", s.world.local_damping},
          {"density_scale", s.world.density_scale},
          {"time_step_safety", s.world.time_step_safety},
          {"p0_Pa", t.shear.p0},
          {"final_strain", t.shear.final_strain},
          {"strain_rate", t.shear.strain_rate},
          {"inertial_number", t.shear.inertial_number},
          {"output_interval", t.shear.output_interval},
          {"consolidation",
           {{"stress_tolerance", t.consolidation.stress_tolerance},
            {"unbalanced_tolerance", t.consolidation.unbalanced_tolerance},
            {"max_steps", t.consolidation.max_steps}}}};
  // A periodic cell's line is its own; only its key names the boundary, so wall-box records keep
  // their names.
  if (s.world.boundary == dem::Boundary::Periodic) key["boundary"] = "periodic";
  return key;
}

std::string hash_name(const char* prefix, const json& j) {
  const std::string text = j.dump();
  StateHasher h;
  h.add_bytes(text.data(), text.size());
  return fmt::format("{}-{:016x}", prefix, h.value());
}

// The line of one grading from its finished drained tests: points, fit, JSON and figure.
Expected<json> fit_line(const std::string& grading, const std::vector<TestSpec>& tests, const fs::path& dir) {
  std::vector<analysis::CslPoint> points;
  std::vector<report::CslPath> paths;
  for (const TestSpec& t : tests) {
    auto run = labdata::read_run(dir / t.name);
    if (!run) return make_error("critical state line of {}: {}", grading, run.error().message);
    auto pt = analysis::critical_state_point(run->read.curve);
    if (!pt) return make_error("critical state line of {}: {}", grading, pt.error().message);
    pt->label = t.name;
    points.push_back(*pt);
    if (auto path = report::csl_path(run->read.curve); path) {
      path->label = t.name;
      paths.push_back(*path);
    }
  }
  auto fit = analysis::fit_critical_state_line(points);
  if (!fit) return make_error("critical state line of {}: {}", grading, fit.error().message);
  json j = analysis::csl_json(*fit, points);
  j["grading"] = grading;
  j["tests"] = json::array();
  for (const TestSpec& t : tests) j["tests"].push_back((dir / t.name).string());
  const plot::Figure f = report::csl_figure(fmt::format("Critical state line, grading {}", grading), paths, points, *fit);
  if (auto r = plot::write_svg(f, dir / "csl.svg"); !r) return r.error();
  return j;
}

}  // namespace

Expected<std::map<std::string, CslRecord>> run_csls(const std::map<std::string, TestSpec>& gradings,
                                                    const CslSettings& s, const fs::path& cache, int jobs,
                                                    const ResolveFn& resolve, const RunOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  std::map<std::string, CslRecord> out;
  // A line whose tests had not all reached a critical state says so in the log (and csl.json).
  auto warn_if_not_stationary = [&](const std::string& g, const CriticalStateLine& line) {
    if (!line.warning.empty() && o.progress) o.progress({g, "csl", 0, 0, 0, -1, "critical state line: " + line.warning});
  };
  // The line from csl.json's record, fitted now or cached: the same reader gives the same bits.
  auto adopt = [](CslRecord& rec, const json& record) -> Expected<void> {
    auto line = critical_state_line(record, (rec.dir / "csl.json").string());
    if (!line) return line.error();
    rec.line = std::move(*line);
    return {};
  };
  struct Job {
    std::string grading;
    TestSpec spec;
    fs::path dir;
    std::optional<Error> error;
  };
  std::vector<Job> jobs_list;
  std::map<std::string, std::vector<TestSpec>> per_grading;
  for (const auto& [g, base] : gradings) {
    auto tests = resolve(csl_tests(base, s, g));
    if (!tests) return tests.error();
    json inputs = json::array();
    for (const TestSpec& t : *tests) inputs.push_back(test_inputs_json(t));
    const fs::path dir = cache / hash_name("csl", {{"method", "grainlab.csl_runs/1"}, {"tests", inputs}});
    CslRecord rec;
    rec.grading = g;
    rec.dir = dir;
    if (fs::exists(dir / "csl.json")) {
      std::ifstream in(dir / "csl.json");
      json cached;
      try {
        cached = json::parse(in);
      } catch (const std::exception& e) {
        return make_error("{}: unreadable ({}); remove it to refit", (dir / "csl.json").string(), e.what());
      }
      rec.from_cache = true;
      // A line fitted before its points recorded whether they were a critical state: refit it
      // from its (finished, cached) tests, which gives the same line and adds that record.
      if (!cached.contains("n_not_stationary")) {
        auto j = fit_line(g, *tests, dir);
        if (!j) return j.error();
        (*j)["provenance"] = cached.value("provenance", json());
        if (auto r = write_text_file_atomic(dir / "csl.json", j->dump(1) + "\n"); !r) return r.error();
        cached = *j;
      }
      if (auto r = adopt(rec, cached); !r) return r.error();
      warn_if_not_stationary(g, rec.line);
      out[g] = rec;
      continue;
    }
    out[g] = rec;
    per_grading[g] = *tests;
    for (const TestSpec& t : *tests) jobs_list.push_back({g, t, dir, {}});
  }
  // Every drained test of a line costs about the same (same grains, same strain): run them in
  // (grading, p0') order, `jobs` at a time.
  const int workers = std::max(1, std::min<int>(jobs, static_cast<int>(jobs_list.size())));
  std::vector<std::size_t> order(jobs_list.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  run_in_parallel(order, workers, o.stop, [&](std::size_t k) {
    Job& j = jobs_list[k];
    TestSpec spec = j.spec;
    spec.threads = std::max(1, jobs / workers);
    std::error_code ec;
    fs::create_directories(j.dir, ec);
    auto r = run_test(spec, j.dir / spec.name, o);
    if (!r) j.error = r.error();
    else if (r->status == RunOutcome::Status::Interrupted) j.error = Error{"interrupted"};
  });
  if (o.stop && o.stop->load()) return out;  // the caller sees the stop flag
  for (const Job& j : jobs_list)
    if (j.error) return make_error("critical state line of {}: test {}: {}", j.grading, j.spec.name, j.error->message);
  for (auto& [g, tests] : per_grading) {
    CslRecord& rec = out[g];
    auto j = fit_line(g, tests, rec.dir);
    if (!j) return j.error();
    (*j)["provenance"] = io::provenance_json("critical state line");
    if (auto r = write_text_file_atomic(rec.dir / "csl.json", j->dump(1) + "\n"); !r) return r.error();
    if (auto r = adopt(rec, *j); !r) return r.error();
    warn_if_not_stationary(g, rec.line);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (auto& [g, rec] : out) rec.wall_seconds = wall;
  return out;
}

}  // namespace grainlab::study
