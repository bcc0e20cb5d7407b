// grainlab grading: characteristic sizes of a grading (sieve CSV or d50 + Cu + family), a
// specimen's realised grading (N spheres drawn by number), the lab mix sheet, CSV + SVG files.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "core/output_dir.hpp"
#include "core/version.hpp"
#include "grading/grading.hpp"
#include "grading/mix_sheet.hpp"
#include "grading/sampler.hpp"
#include "plot/figure.hpp"

namespace grainlab::cli {
namespace {

namespace gg = grainlab::grading;
using nlohmann::json;

struct GradingArgs {
  std::vector<std::string> files;
  std::optional<double> d50_mm, cu, dmin_mm, dmax_mm;
  std::string family = "log-linear";
  std::optional<std::size_t> n;
  std::uint64_t seed = 1;
  std::string method = "mass-balanced";
  double jitter = 0.0;
  bool mix = false;
  double diameter_mm = 100.0, height_mm = 200.0, gs = 2.65;
  std::optional<double> e, dr, emax, emin;
  std::vector<double> sieves_mm;
  bool json_out = false;
  std::string out_dir;
};

struct Entry {
  std::string name, source;
  gg::GradingCurve curve;
  std::optional<gg::SampleReport> sample;
  std::optional<gg::MixSheet> mix;
};

bool finite(const gg::Characteristics& c) {
  return std::isfinite(c.d10) && std::isfinite(c.d30) && std::isfinite(c.d50) && std::isfinite(c.d60) &&
         std::isfinite(c.cu) && std::isfinite(c.cc) && std::isfinite(c.d_min) && std::isfinite(c.d_max);
}

std::string number_name(double v) {
  std::string s = fmt::format("{:g}", v);
  return s;
}

std::string row(const std::string& label, const gg::Characteristics& c) {
  return fmt::format("{:<34} {:>8.4f} {:>8.4f} {:>8.4f} {:>8.4f} {:>7.3f} {:>6.3f} {:>8.4f} {:>8.4f}\n", label,
                     c.d10 * 1e3, c.d30 * 1e3, c.d50 * 1e3, c.d60 * 1e3, c.cu, c.cc, c.d_min * 1e3,
                     c.d_max * 1e3);
}

Failure bad_input(std::string message) { return {exit_bad_input, std::move(message)}; }

// The gradings asked for: one from --d50/--cu/--family, or one per sieve FILE.
std::optional<Failure> read_entries(const GradingArgs& a, bool parametric, std::vector<Entry>& out) {
  if (parametric) {
    auto fam = gg::parse_family(a.family);
    if (!fam) return bad_input(fam.error().message);
    gg::FamilyDef def;
    def.family = fam.value();
    def.d50_m = *a.d50_mm * 1e-3;
    def.cu = *a.cu;
    if (a.dmin_mm) def.d_min_m = *a.dmin_mm * 1e-3;
    if (a.dmax_mm) def.d_max_m = *a.dmax_mm * 1e-3;
    auto c = gg::make_grading(def);
    if (!c) return bad_input(c.error().message);
    const std::string name = fmt::format("{}_d50-{}mm_cu-{}", def.family == gg::Family::LogLinear ? "loglinear" : "lognormal",
                                         number_name(*a.d50_mm), number_name(*a.cu));
    out.push_back({name, c->description(), std::move(c.value()), {}, {}});
  } else {
    for (const auto& f : a.files) {
      auto c = gg::read_sieve_csv(f);
      if (!c) return bad_input(c.error().message);
      std::string name = std::filesystem::path(f).stem().string();
      for (const auto& e : out)
        if (e.name == name) name += fmt::format("-{}", out.size() + 1);
      out.push_back({name, f, std::move(c.value()), {}, {}});
    }
  }
  return std::nullopt;
}

// The mix sheet's definition (--mix), checked; its options without --mix are an error.
std::optional<Failure> read_mix(const GradingArgs& a, gg::MixDef& out) {
  if (a.mix) {
    out.diameter_m = a.diameter_mm * 1e-3;
    out.height_m = a.height_mm * 1e-3;
    out.e = a.e;
    out.dr = a.dr;
    out.e_max = a.emax;
    out.e_min = a.emin;
    out.gs = a.gs;
    for (double s : a.sieves_mm) out.sieves_m.push_back(s * 1e-3);
    if (auto v = out.validate(); !v) return bad_input(v.error().message);
  } else if (a.e || a.dr || a.emax || a.emin || !a.sieves_mm.empty()) {
    return bad_input("--e, --dr, --emax, --emin and --sieves-mm belong to the mix sheet: add --mix");
  }
  return std::nullopt;
}

// Each grading's realised specimen (--n spheres) and mix sheet, checked for finite values.
std::optional<Failure> sample_and_mix(const GradingArgs& a, gg::SamplingMethod method, const gg::MixDef& mixdef,
                                      std::vector<Entry>& entries) {
  for (auto& e : entries) {
    if (a.n) {
      gg::SamplerOptions opt;
      opt.method = method;
      opt.jitter = a.jitter;
      e.sample = gg::sample_specimen(e.curve, *a.n, a.seed, opt);
      if (!finite(e.sample->realised) || !std::isfinite(e.sample->max_passing_error)) {
        return Failure{exit_failure, fmt::format("non-finite realised grading for {}", e.name)};
      }
    }
    if (a.mix) {
      auto m = gg::make_mix_sheet(e.curve, mixdef);
      if (!m) return bad_input(fmt::format("{}: {}", e.name, m.error().message));
      e.mix = std::move(m.value());
    }
    if (!finite(e.curve.characteristics())) {
      return Failure{exit_failure, fmt::format("non-finite characteristic sizes for {}", e.name)};
    }
  }
  return std::nullopt;
}

// The CSV curves, grading.svg and summary.json into `dir`; `doc` is summary.json.
std::optional<Failure> write_files(const GradingArgs& a, gg::SamplingMethod method, const std::vector<Entry>& entries,
                                   const std::filesystem::path& dir, json& doc) {
  // Files.
  std::vector<std::string> files;
  for (const auto& e : entries) {
    files.push_back(e.name + "_target.csv");
    if (e.sample) {
      files.push_back(e.name + "_realised.csv");
      files.push_back(e.name + "_diameters.csv");
    }
    if (e.mix) files.push_back(e.name + "_mix.csv");
  }
  files.push_back("grading.svg");
  files.push_back("summary.json");
  if (auto prepared = prepare_output_dir(dir, files); !prepared) return Failure{exit_failure, prepared.error().message};

  std::optional<Failure> failed;
  auto write = [&](const std::string& name, const std::string& text) -> bool {
    auto r = write_text_file_atomic(dir / name, text);
    if (!r) failed = Failure{exit_failure, r.error().message};
    return bool(r);
  };

  plot::Figure fig;
  fig.title = "Grain size distributions";
  fig.x.label = "Grain size d (mm)";
  fig.x.scale = plot::Scale::Log10;
  fig.y.label = "Percent passing by mass (%)";
  fig.y.min = 0.0;
  fig.y.max = 100.0;
  fig.width_px = 720;
  fig.height_px = 480;

  doc = json::object();
  doc["command"] = "grading";
  doc["version"] = version_string;
  doc["git_revision"] = git_revision;
  doc["output_dir"] = dir.string();
  json jg = json::array();
  std::size_t k = 0;
  for (const auto& e : entries) {
    const std::string color = plot::palette_color(k++);
    const auto ch = e.curve.characteristics();
    json j = {{"name", e.name}, {"source", e.source}, {"target", to_json(ch)}};
    // The target as a sieve table: its own nodes plus the R10 sieves inside its range.
    const auto table = e.curve.diameters().size() <= 40 ? e.curve.with_points_at(gg::r10_sieves_m()) : e.curve;
    if (!write(e.name + "_target.csv", gg::curve_to_csv(table))) return *failed;

    plot::Series target;
    target.name = fmt::format("Cu = {:.3g}{}", ch.cu, entries.size() > 1 ? "" : " (target)");
    if (entries.size() > 1) target.name = fmt::format("{} (Cu = {:.3g})", e.name, ch.cu);
    target.color = color;
    target.width = 2.0;
    // Dense points so that the straight-in-log(d) segments are drawn as such on the log axis.
    for (std::size_t i = 0; i < e.curve.diameters().size(); ++i) {
      target.x.push_back(e.curve.diameters()[i] * 1e3);
      target.y.push_back(e.curve.passing()[i] * 100.0);
    }
    fig.series.push_back(std::move(target));

    if (e.sample) {
      const auto& s = *e.sample;
      j["sample"] = {{"n", s.diameters_m.size()},
                     {"seed", a.seed},
                     {"method", std::string(gg::sampling_method_name(method))},
                     {"jitter", a.jitter},
                     {"max_passing_error", s.max_passing_error},
                     {"realised", to_json(s.realised)}};
      const auto rc = gg::realised_curve(s.diameters_m);
      std::string csv = "diameter_mm,passing_percent\n";
      plot::Series real;
      real.name = fmt::format("realised, N = {}", s.diameters_m.size());
      real.color = entries.size() > 1 ? color : std::string("#000000");
      real.width = 1.2;
      real.dashed = true;
      real.style = plot::SeriesStyle::Steps;
      real.x.push_back(rc.d_m.front() * 1e3);
      real.y.push_back(0.0);
      for (std::size_t i = 0; i < rc.d_m.size(); ++i) {
        csv += fmt::format("{:.9g},{:.9g}\n", rc.d_m[i] * 1e3, rc.passing[i] * 100.0);
        // The plot keeps a step every 0.1 % passing (under a pixel); the CSV keeps them all.
        if (i + 1 == rc.d_m.size() || rc.passing[i] * 100.0 - real.y.back() >= 0.1) {
          real.x.push_back(rc.d_m[i] * 1e3);
          real.y.push_back(rc.passing[i] * 100.0);
        }
      }
      fig.series.push_back(std::move(real));
      if (!write(e.name + "_realised.csv", csv)) return *failed;
      std::string dcsv = "diameter_m\n";
      for (double d : s.diameters_m) dcsv += fmt::format("{:.17g}\n", d);
      if (!write(e.name + "_diameters.csv", dcsv)) return *failed;
    }
    if (e.mix) {
      const auto& m = *e.mix;
      json fr = json::array();
      std::string csv = "d_lo_mm,d_hi_mm,mass_percent,mass_g\n";
      for (const auto& f : m.fractions) {
        fr.push_back({{"d_lo_mm", f.d_lo_m * 1e3}, {"d_hi_mm", f.d_hi_m * 1e3},
                      {"mass_fraction", f.mass_fraction}, {"mass_g", f.mass_kg * 1e3}});
        csv += fmt::format("{:.6g},{:.6g},{:.6f},{:.4f}\n", f.d_lo_m * 1e3, f.d_hi_m * 1e3,
                           f.mass_fraction * 100.0, f.mass_kg * 1e3);
      }
      j["mix"] = {{"diameter_mm", a.diameter_mm}, {"height_mm", a.height_mm},
                  {"volume_m3", m.volume_m3},     {"void_ratio", m.void_ratio},
                  {"gs", m.gs},                   {"solid_volume_m3", m.solid_volume_m3},
                  {"dry_mass_g", m.dry_mass_kg * 1e3}, {"fractions", fr}};
      if (m.dr) j["mix"]["dr"] = *m.dr;
      if (!write(e.name + "_mix.csv", csv)) return *failed;
    }
    jg.push_back(std::move(j));
  }
  doc["gradings"] = std::move(jg);
  json jf = json::array();
  for (const auto& f : files) jf.push_back((dir / f).string());
  doc["files"] = jf;

  if (auto r = plot::write_svg(fig, dir / "grading.svg"); !r) return Failure{exit_failure, r.error().message};
  if (!write("summary.json", doc.dump(2) + "\n")) return *failed;
  return std::nullopt;
}

// The table of characteristic sizes, the sampling errors and the mix sheets, on stdout.
void print_tables(const GradingArgs& a, gg::SamplingMethod method, const std::vector<Entry>& entries) {
  fmt::print("{:<34} {:>8} {:>8} {:>8} {:>8} {:>7} {:>6} {:>8} {:>8}\n", "grading", "d10 mm", "d30 mm",
             "d50 mm", "d60 mm", "Cu", "Cc", "dmin mm", "dmax mm");
  for (const auto& e : entries) {
    fmt::print("{}", row(e.name, e.curve.characteristics()));
    if (e.sample)
      fmt::print("{}", row(fmt::format("  realised, N = {}", e.sample->diameters_m.size()), e.sample->realised));
  }
  for (const auto& e : entries)
    if (e.sample)
      fmt::print("{}: max |P_realised - P_target| = {:.3f} % passing (N = {}, seed {}, {})\n", e.name,
                 e.sample->max_passing_error * 100.0, e.sample->diameters_m.size(), a.seed,
                 gg::sampling_method_name(method));
  for (const auto& e : entries) {
    if (!e.mix) continue;
    const auto& m = *e.mix;
    fmt::print("\nMix sheet for {}: cylinder {:g} mm x {:g} mm, V = {:.2f} cm3, e = {:.4g}{}, G_s = {:g}\n",
               e.name, a.diameter_mm, a.height_mm, m.volume_m3 * 1e6, m.void_ratio,
               m.dr ? fmt::format(" (D_r = {:.1f} %)", *m.dr * 100.0) : std::string{}, m.gs);
    fmt::print("  total dry mass: {:.2f} g\n", m.dry_mass_kg * 1e3);
    fmt::print("  {:>10} {:>10} {:>9} {:>10}\n", "from mm", "to mm", "share %", "mass g");
    for (const auto& f : m.fractions)
      fmt::print("  {:>10.4g} {:>10.4g} {:>9.3f} {:>10.2f}\n", f.d_lo_m * 1e3, f.d_hi_m * 1e3,
                 f.mass_fraction * 100.0, f.mass_kg * 1e3);
  }
}

int run_grading(const GradingArgs& a) {
  auto fail = [](const Failure& f) {
    fmt::print(stderr, "grainlab grading: error: {}\n", f.message);
    return f.code;
  };
  const bool parametric = a.d50_mm || a.cu;
  if (parametric && !a.files.empty()) return fail(bad_input("give either grading FILEs or --d50/--cu, not both"));
  if (!parametric && a.files.empty())
    return fail(bad_input("give a grading FILE (sieve CSV) or --d50 D_MM --cu C --family F"));
  if (parametric && !(a.d50_mm && a.cu)) return fail(bad_input("--d50 and --cu go together"));
  if (!parametric && (a.dmin_mm || a.dmax_mm)) return fail(bad_input("--dmin-mm/--dmax-mm apply to --family lognormal only"));
  if (a.n && *a.n == 0) return fail(bad_input("--n must be at least 1"));
  auto method = gg::parse_sampling_method(a.method);
  if (!method) return fail(bad_input(method.error().message));
  if (!(a.jitter >= 0 && a.jitter <= 1)) return fail(bad_input(fmt::format("--jitter must be in [0, 1], got {}", a.jitter)));

  std::vector<Entry> entries;
  if (auto f = read_entries(a, parametric, entries)) return fail(*f);
  gg::MixDef mixdef;
  if (auto f = read_mix(a, mixdef)) return fail(*f);
  if (auto f = sample_and_mix(a, *method, mixdef, entries)) return fail(*f);
  const std::filesystem::path dir =
      a.out_dir.empty() ? unused_path("grainlab-grading") : std::filesystem::path(a.out_dir);
  json doc;
  if (auto f = write_files(a, *method, entries, dir, doc)) return fail(*f);
  if (a.json_out) {
    fmt::print("{}\n", doc.dump(2));
    return exit_ok;
  }
  print_tables(a, *method, entries);
  fmt::print(stderr, "files written to {}\n", dir.string());
  return exit_ok;
}

}  // namespace

void add_grading_command(CLI::App& app) {
  auto args = std::make_shared<GradingArgs>();
  auto* sub = app.add_subcommand(
      "grading",
      "Grading curve: d10, d30, d50, d60, Cu, Cc; a specimen's realised grading (N spheres by number); "
      "the lab mix sheet. Writes CSV curves and an SVG plot (percent passing vs log grain size).");
  sub->add_option("FILE", args->files,
                  "sieve CSV(s): a size column (diameter_m, size_mm, ...) and fraction_passing or percent_passing");
  sub->add_option("--d50", args->d50_mm, "median size by mass d50 [mm] (with --cu and --family)");
  sub->add_option("--cu", args->cu, "coefficient of uniformity d60/d10");
  sub->add_option("--family", args->family, "log-linear (default) or lognormal")->capture_default_str();
  sub->add_option("--dmin-mm", args->dmin_mm, "lognormal: truncate at this size [mm] (default 3 sigma)");
  sub->add_option("--dmax-mm", args->dmax_mm, "lognormal: truncate at this size [mm] (default 3 sigma)");
  sub->add_option("--n", args->n, "draw N sphere diameters by number and report their mass-based grading");
  sub->add_option("--seed", args->seed, "random seed of the draw")->capture_default_str();
  sub->add_option("--method", args->method, "mass-balanced (default), stratified or random")->capture_default_str();
  sub->add_option("--jitter", args->jitter, "mass-balanced: seeded spread of sizes in [0, 1]")->capture_default_str();
  sub->add_flag("--mix", args->mix, "print and write the lab mix sheet (dry mass per sieve fraction)");
  sub->add_option("--diameter-mm", args->diameter_mm, "mix: specimen diameter [mm]")->capture_default_str();
  sub->add_option("--height-mm", args->height_mm, "mix: specimen height [mm]")->capture_default_str();
  sub->add_option("--e", args->e, "mix: target void ratio");
  sub->add_option("--dr", args->dr, "mix: target relative density as a fraction (0.42 for 42 %), with --emax --emin");
  sub->add_option("--emax", args->emax, "mix: maximum void ratio e_max");
  sub->add_option("--emin", args->emin, "mix: minimum void ratio e_min");
  sub->add_option("--gs", args->gs, "mix: specific gravity of the solids G_s")->capture_default_str();
  sub->add_option("--sieves-mm", args->sieves_mm, "mix: sieve sizes [mm], comma separated (default: R10 series)")
      ->delimiter(',');
  sub->add_flag("--json", args->json_out, "print the results as one JSON document on stdout");
  sub->add_option("-o,--output", args->out_dir, "output folder (default: a new ./grainlab-grading[-N])");
  register_command(app, sub, [args] { return run_grading(*args); });
}

}  // namespace grainlab::cli
