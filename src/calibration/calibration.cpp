#include "calibration/calibration.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <thread>

#include <fmt/core.h>

#include "core/hash.hpp"
#include "core/output_dir.hpp"
#include "io/provenance.hpp"
#include "labdata/history.hpp"
#include "packing/text_packing.hpp"
#include "plot/figure.hpp"

namespace grainlab::calibration {
namespace fs = std::filesystem;
using nlohmann::json;

std::string evaluation_key(const std::string& dem_fingerprint, const std::map<std::string, double>& values) {
  StateHasher h;
  h.add_bytes(dem_fingerprint.data(), dem_fingerprint.size());
  for (const auto& [name, v] : values) {
    h.add_bytes(name.data(), name.size());
    const std::uint64_t b = std::bit_cast<std::uint64_t>(v == 0.0 ? 0.0 : v);
    h.add_value(b);
  }
  return fmt::format("{:016x}", h.value());
}

namespace {

/// The tests of a calibration, drained first.
std::vector<const TestSetup*> tests_of(const CalibrationDef& d) {
  std::vector<const TestSetup*> t;
  if (d.drained) t.push_back(&*d.drained);
  if (d.undrained) t.push_back(&*d.undrained);
  return t;
}

Expected<analysis::TestCurve> read_curve(const fs::path& run_dir) {
  auto r = labdata::read_run(run_dir / "history.csv");
  if (!r) return r.error();
  return r->read.curve;
}

/// A run folder that is neither finished nor resumable (stopped before its first checkpoint)
/// is moved aside, never deleted, so that the test can start again.
Expected<void> clear_incomplete(const fs::path& run) {
  if (!fs::exists(run) || study::is_finished(run) || study::is_interrupted(run)) return {};
  std::error_code ec;
  const fs::path aside = unused_path(fs::path(run.string() + "-incomplete"));
  fs::rename(run, aside, ec);
  if (ec) return make_error("cannot move the incomplete run '{}' aside: {}", run.string(), ec.message());
  return {};
}

}  // namespace

Expected<DemObjective> DemObjective::create(const CalibrationDef& def, const fs::path& dir, Logger log,
                                            const std::atomic<bool>* stop) {
  DemObjective o;
  o.def_ = &def;
  o.dir_ = dir;
  o.log_ = std::move(log);
  o.stop_ = stop;
  if (def.mode == SpecimenMode::Rebuild) return o;
  // Fixed fabric: one consolidated packing per distinct specimen definition.
  std::map<std::string, fs::path> by_spec;  // spec JSON → packing
  for (const TestSetup* t : tests_of(def)) {
    const auto& s = t->spec.specimen;
    if (s.source == study::SpecimenSource::Packing) {
      o.packing_[t->name] = s.path;
      o.specimens_[t->name] = {{"source", "packing"}, {"file", s.path.string()}};
      continue;
    }
    const json spec = def.dem_json()[t->name]["specimen"];
    const std::string key = spec.dump();
    if (auto it = by_spec.find(key); it != by_spec.end()) {
      o.packing_[t->name] = it->second;
      o.specimens_[t->name] = {{"same_as", it->second.parent_path().filename().string()}};
      continue;
    }
    const fs::path sd = dir / "specimens" / t->name;
    const fs::path pack = sd / "packing.txt";
    by_spec[key] = pack;
    o.packing_[t->name] = pack;
    if (fs::exists(pack)) {  // built by an earlier run in this folder: only for the same definition
      auto facts_text = labdata::read_text(sd / "specimen.json");
      const json facts = facts_text ? json::parse(*facts_text, nullptr, false) : json();
      if (!facts.is_object() || facts.value("definition", json()) != spec)
        return make_error("'{}' holds a {} specimen built for another specimen definition ({}): choose another -o DIR",
                          sd.string(), t->name, (sd / "specimen.json").string());
      o.specimens_[t->name] = facts;
      if (o.log_) o.log_(fmt::format("{} specimen: reusing {}", t->name, pack.string()));
      continue;
    }
    if (auto r = prepare_output_dir(sd, {"packing.txt", "specimen.json"}); !r) return r.error();
    json facts;
    if (s.source == study::SpecimenSource::Checkpoint) {
      auto w = dem::World::load_checkpoint(s.path);
      if (!w) return w.error();
      if (auto r = packing::write_text_packing(*w, pack); !r) return r.error();
      facts = study::specimen_facts(*w);
      facts["preparation"] = {{"source", "checkpoint"}, {"file", s.path.string()}};
    } else {
      if (o.log_) o.log_(fmt::format("{} specimen: building {} spheres (seed {}), consolidating to {:.0f} kPa", t->name,
                                     s.spheres, s.seed, t->spec.consolidation.p0 / 1e3));
      auto sp = study::prepare_specimen(s, t->spec.consolidation, {}, t->name);
      if (!sp) return make_error("{} specimen: {}", t->name, sp.error().message);
      if (auto r = packing::write_text_packing(sp->world, pack); !r) return r.error();
      facts = sp->facts;
    }
    facts["law_during_preparation"] = io::law_json(s.world.particle_law);
    facts["definition"] = spec;
    if (auto r = write_text_file_atomic(sd / "specimen.json", facts.dump(2)); !r) return r.error();
    o.specimens_[t->name] = facts;
    if (o.log_) o.log_(fmt::format("{} specimen: e0 = {:.4f}, {}", t->name, facts.value("e0", 0.0), pack.string()));
  }
  return o;
}

// An evaluation's folder, made with its parameters (params.json) on first use.
Expected<fs::path> DemObjective::evaluation_dir(const std::map<std::string, double>& values,
                                                const dem::ContactLaw& law) const {
  const fs::path edir = dir_ / "evals" / evaluation_key(def_->dem_fingerprint(), values);
  std::error_code ec;
  fs::create_directories(edir, ec);
  if (ec) return make_error("cannot create '{}': {}", edir.string(), ec.message());
  json params = json::object();
  for (const auto& [k, v] : values) params[k] = v;
  if (!fs::exists(edir / "params.json"))
    if (auto r = write_text_file_atomic(edir / "params.json", json{{"params", params}, {"law", io::law_json(law)}}.dump(2)); !r)
      return r.error();
  return edir;
}

std::size_t DemObjective::test_count() const { return tests_of(*def_).size(); }

Expected<study::RunOutcome> DemObjective::run_test(const std::map<std::string, double>& values, std::size_t k) const {
  const CalibrationDef& def = *def_;
  auto law = law_with(def.law, values);
  if (!law) return law.error();
  auto edir = evaluation_dir(values, *law);
  if (!edir) return edir.error();
  const TestSetup& t = *tests_of(def).at(k);
  study::TestSpec spec = t.spec;
  spec.specimen.world.particle_law = *law;
  spec.specimen.world.wall_law = dem::without_rolling(dem::with_friction(*law, def.mu_wall));
  if (def.mode == SpecimenMode::FixedFabric) {
    spec.specimen.source = study::SpecimenSource::Packing;
    spec.specimen.path = packing_.at(t.name);
  }
  spec.command_line = "grainlab calibrate (evaluation " + edir->filename().string() + ")";
  spec.origin = {};
  spec.origin.calibration = def.name;
  spec.origin.params = values;
  const fs::path run = *edir / t.name;
  if (auto r = clear_incomplete(run); !r) return r.error();
  study::RunOptions ro;
  ro.resume = true;
  ro.stop = stop_;
  auto r = study::run_test(spec, run, ro);
  if (!r) return make_error("{} test ({}): {}", t.name, run.string(), r.error().message);
  return *r;
}

Expected<ObjectiveValue> DemObjective::evaluate(const std::map<std::string, double>& values) {
  const CalibrationDef& def = *def_;
  auto law = law_with(def.law, values);
  if (!law) return law.error();
  auto edir_made = evaluation_dir(values, *law);
  if (!edir_made) return edir_made.error();
  const fs::path edir = *edir_made;
  const fs::path folder = fs::path("evals") / edir.filename();

  const auto tests = tests_of(def);
  std::vector<std::optional<Error>> errors(tests.size());
  std::vector<study::RunOutcome> outcomes(tests.size());
  auto run_one = [&](std::size_t k) {
    auto r = run_test(values, k);
    if (!r) errors[k] = r.error();
    else outcomes[k] = *r;
  };
  const bool two = def.parallel && tests.size() == 2 && std::thread::hardware_concurrency() >= 2;
  if (two) {
    std::thread other(run_one, 0);
    run_one(1);
    other.join();
  } else {
    for (std::size_t k = 0; k < tests.size(); ++k) run_one(k);
  }
  for (std::size_t k = 0; k < tests.size(); ++k)
    if (errors[k]) return *errors[k];
  for (const auto& oc : outcomes)
    if (oc.status == study::RunOutcome::Status::Interrupted) {
      interrupted_ = true;
      return make_error("interrupted");
    }
  const GridCurve* dem[2] = {nullptr, nullptr};
  GridCurve grids[2];
  for (std::size_t k = 0; k < tests.size(); ++k) {
    auto c = read_curve(edir / tests[k]->name);
    if (!c) return c.error();
    auto g = resample(*c, def.grid, fmt::format("DEM {} run {}", tests[k]->name, (edir / tests[k]->name).string()));
    if (!g) return g.error();
    grids[k] = *g;
  }
  std::size_t k = 0;
  if (def.drained) dem[0] = &grids[k++];
  if (def.undrained) dem[1] = &grids[k++];
  const MisfitTerms m = misfit(def.drained ? &def.drained->lab.grid : nullptr, dem[0],
                               def.undrained ? &def.undrained->lab.grid : nullptr, dem[1], def.weights);
  ObjectiveValue v;
  v.total = m.total;
  v.terms = m.terms;
  v.folder = folder.string();
  json mj = {{"total", m.total}, {"terms", m.terms}};
  if (auto r = write_text_file_atomic(edir / "misfit.json", mj.dump(2)); !r) return r.error();
  return v;
}

Objective DemObjective::objective() {
  return [this](std::span<const double> x) -> Expected<ObjectiveValue> {
    std::map<std::string, double> values;
    const auto& ps = def_->space.params;
    for (std::size_t k = 0; k < ps.size(); ++k) values[ps[k].name] = x[k];
    return evaluate(values);
  };
}

Expected<DemObjective::Curves> DemObjective::curves(const std::string& folder) const {
  Curves c;
  if (def_->drained) {
    auto d = read_curve(dir_ / folder / "drained");
    if (!d) return d.error();
    c.drained = *d;
  }
  if (def_->undrained) {
    auto u = read_curve(dir_ / folder / "undrained");
    if (!u) return u.error();
    c.undrained = *u;
  }
  return c;
}

// ---- Figures and results --------------------------------------------------------------------

namespace {

/// A curve cut at ε_max (plotted part), y picked by `f`; x by `fx` (default ε_a in %).
plot::Series series(const std::string& name, const analysis::TestCurve& c, double eps_max,
                    const std::function<double(const analysis::TestCurve&, std::size_t)>& fx,
                    const std::function<double(const analysis::TestCurve&, std::size_t)>& fy) {
  plot::Series s;
  s.name = name;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.eps_a[i] > eps_max * (1 + 1e-3)) break;  // the row at the grid end, written a hair past it
    s.x.push_back(fx(c, i));
    s.y.push_back(fy(c, i));
  }
  return s;
}

}  // namespace

Expected<std::vector<std::string>> write_fit_figures(const CalibrationDef& def, const DemObjective::Curves& best,
                                                     const DemObjective::Curves* start, const fs::path& out) {
  std::vector<std::string> files;
  const double emax = def.grid.end;
  auto eps_pct = [](const analysis::TestCurve& c, std::size_t i) { return 100 * c.eps_a[i]; };
  auto q_kpa = [](const analysis::TestCurve& c, std::size_t i) { return c.q[i] / 1e3; };
  auto p_kpa = [](const analysis::TestCurve& c, std::size_t i) { return c.p[i] / 1e3; };
  auto ev_pct = [](const analysis::TestCurve& c, std::size_t i) { return 100 * c.eps_v[i]; };
  using Fn = std::function<double(const analysis::TestCurve&, std::size_t)>;
  struct Spec {
    const char* file;
    const char* title;
    const char* xl;
    const char* yl;
    bool drained;
    Fn fx, fy;
  };
  const Spec specs[] = {
      {"fit_drained_q.svg", "Drained: q–ε_a", "ε_a (%)", "q (kPa)", true, eps_pct, q_kpa},
      {"fit_drained_eps_v.svg", "Drained: ε_v–ε_a (contraction positive)", "ε_a (%)", "ε_v (%)", true, eps_pct, ev_pct},
      {"fit_undrained_q.svg", "Undrained: q–ε_a", "ε_a (%)", "q (kPa)", false, eps_pct, q_kpa},
      {"fit_undrained_path.svg", "Undrained: stress path q–p′", "p′ (kPa)", "q (kPa)", false, p_kpa, q_kpa},
  };
  for (const Spec& s : specs) {
    const auto& setup = s.drained ? def.drained : def.undrained;
    const auto& dem = s.drained ? best.drained : best.undrained;
    if (!setup || !dem) continue;
    plot::Figure f;
    f.title = fmt::format("{} (calibration '{}')", s.title, def.name);
    f.x.label = s.xl;
    f.y.label = s.yl;
    auto lab = series("lab: " + setup->lab.file.filename().string(), setup->lab.curve, emax, s.fx, s.fy);
    lab.style = plot::SeriesStyle::Markers;
    lab.color = "#000000";
    f.series.push_back(lab);
    if (start) {
      const auto& sc = s.drained ? start->drained : start->undrained;
      if (sc) {
        auto st = series("DEM, start point", *sc, emax, s.fx, s.fy);
        st.dashed = true;
        st.color = "#888888";
        f.series.push_back(st);
      }
    }
    auto b = series("DEM, best fit", *dem, emax, s.fx, s.fy);
    b.color = "#d62728";
    b.width = 2.0;
    f.series.push_back(b);
    if (auto r = plot::write_svg(f, out / s.file); !r) return r.error();
    files.push_back(s.file);
  }
  return files;
}

Expected<void> write_history_figure(const std::vector<Evaluation>& seq, const fs::path& file) {
  plot::Figure f;
  f.title = "Misfit history";
  f.x.label = "evaluation";
  f.y.label = "misfit J";
  f.y.scale = plot::Scale::Log10;
  plot::Series all{"each evaluation", {}, {}, plot::SeriesStyle::Markers, "#1f77b4"};
  plot::Series best{"best so far", {}, {}, plot::SeriesStyle::Steps, "#d62728"};
  double b = std::numeric_limits<double>::infinity();
  double floor_v = std::numeric_limits<double>::infinity();
  for (const auto& e : seq)
    if (e.total > 0) floor_v = std::min(floor_v, e.total);
  if (!std::isfinite(floor_v)) floor_v = 1e-12;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const double v = std::max(seq[k].total, floor_v * 1e-3);  // J = 0 (exact twin) drawn at the floor
    b = std::min(b, v);
    all.x.push_back(static_cast<double>(k + 1));
    all.y.push_back(v);
    best.x.push_back(static_cast<double>(k + 1));
    best.y.push_back(b);
  }
  f.series = {all, best};
  return plot::write_svg(f, file);
}

Expected<ResultFiles> write_results(const CalibrationDef& def, const DemObjective& obj, const OptimiseResult& r,
                                    const EvaluationLog& log, const fs::path& out, const json& extra) {
  ResultFiles rf;
  const std::vector<std::string> files = {"best.json", "misfit_history.svg", "fit_drained_q.svg",
                                          "fit_drained_eps_v.svg", "fit_undrained_q.svg", "fit_undrained_path.svg"};
  if (auto d = prepare_output_dir(out, files); !d) return d.error();
  const auto names = def.space.names();
  auto eval_json = [&](const Evaluation& e) {
    json p = json::object();
    for (std::size_t k = 0; k < names.size(); ++k) p[names[k]] = e.x[k];
    return json{{"params", p}, {"total", e.total}, {"terms", e.terms}, {"index", e.index}, {"folder", e.folder},
                {"wall_time_s", e.wall_time_s}};
  };
  const Evaluation* best = nullptr;
  for (const auto& e : r.sequence)
    if (!best || e.total < best->total) best = &e;
  if (!best) return make_error("no evaluation to report");
  json fixed = json::object();
  const dem::LawParams law_params = dem::contact_law_params(def.law);
  for (const auto& n : parameter_names(def.law))
    if (def.space.find(n) < 0 && law_params.count(n)) fixed[n] = std::get<double>(law_params.at(n));  // (rolling keys: only when on)
  json bounds = json::object();
  for (const auto& p : def.space.params) bounds[p.name] = {{"lo", p.lo}, {"hi", p.hi}, {"log", p.log}};
  double total_wall = 0;
  for (const auto& e : log.entries()) total_wall += e.wall_time_s;
  json b = {{"schema", "grainlab.calibration/1"},
            {"name", def.name},
            {"best", eval_json(*best)},
            {"start", eval_json(r.sequence.front())},
            {"fixed", fixed},
            {"bounds", bounds},
            {"optimiser", {{"algorithm", std::string(algorithm_name(def.optimiser.algorithm))},
                           {"max_evaluations", def.optimiser.max_evaluations},
                           {"xtol", def.optimiser.xtol},
                           {"initial_step", def.optimiser.initial_step},
                           {"stop_reason", r.stop_reason}}},
            {"evaluations", r.evaluations},
            {"computed_this_run", r.computed},
            {"replayed_from_log", r.replayed},
            {"evaluation_wall_time_s_all", total_wall},
            {"objective_fingerprint", def.fingerprint()},
            {"specimens", obj.specimens()}};
  for (const auto& [k, v] : extra.items()) b[k] = v;
  auto bc = obj.curves(best->folder);
  if (!bc) return bc.error();
  auto sc = obj.curves(r.sequence.front().folder);
  auto figs = write_fit_figures(def, *bc, sc ? &*sc : nullptr, out);
  if (!figs) return figs.error();
  if (auto h = write_history_figure(r.sequence, out / "misfit_history.svg"); !h) return h.error();
  b["figures"] = *figs;
  b["figures"].push_back("misfit_history.svg");
  if (auto w = write_text_file_atomic(out / "best.json", b.dump(2)); !w) return w.error();
  rf.files = *figs;
  rf.files.push_back("misfit_history.svg");
  rf.files.push_back("best.json");
  rf.best = *best;
  rf.document = std::move(b);
  return rf;
}

}  // namespace grainlab::calibration
