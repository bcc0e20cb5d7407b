// grainlab shape IMAGE...: grain shape beta = L_M / L_m from photographs (SPEC §10, the study's
// Figs. 2-3). docs/shape.md.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "core/output_dir.hpp"
#include "plot/figure.hpp"
#include "shape/analysis.hpp"
#include "shape/report.hpp"

namespace grainlab::cli {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

struct ShapeArgs {
  std::vector<std::string> images;
  double min_area = 50;
  double pixel_size = 0;
  double threshold = 0;
  bool have_pixel_size = false, have_threshold = false;  // options given on the command line
  bool invert = false;
  bool separate = false;
  double separate_depth = 2.0;
  bool json_out = false;
  bool no_overlay = false;
  std::string out_dir;
};

std::string safe_stem(const std::string& file) {
  std::string s = fs::path(file).stem().string();
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return s.empty() ? "image" : s;
}



// The output names (one overlay per image, numbered where stems repeat), so that an existing
// result is refused before any work is done.
std::optional<Failure> output_names(const ShapeArgs& a, const fs::path& out_dir, std::vector<std::string>& overlay_names,
                                    std::vector<std::string>& files) {
  std::set<std::string> used;
  for (const auto& img : a.images) {
    std::string n = "overlay_" + safe_stem(img), cand = n + ".png";
    for (int k = 2; used.count(cand); ++k) cand = fmt::format("{}-{}.png", n, k);
    used.insert(cand);
    overlay_names.push_back(cand);
  }
  files = {"grains.csv", "summary.json", "beta_histogram.csv", "beta_histogram.svg"};
  if (!a.no_overlay) files.insert(files.end(), overlay_names.begin(), overlay_names.end());
  {
    std::error_code ec;
    for (const auto& f : files)
      if (fs::exists(out_dir / f, ec)) {
        return Failure{exit_bad_input, fmt::format("'{}' already exists: grainlab never overwrites results; choose another -o DIR", (out_dir / f).string())};
      }
  }
  return std::nullopt;
}

// The images read and analysed, each with its facts for summary.json and its overlay.
struct Analysed {
  std::vector<shape::ImageShapes> results;
  std::vector<shape::RgbImage> overlays;
  json images = json::array();
};

std::optional<Failure> analyse_images(const ShapeArgs& a, const shape::ShapeOptions& opt,
                                      const std::vector<std::string>& overlay_names, Analysed& an) {
  auto& [results, overlays, images] = an;
  for (std::size_t i = 0; i < a.images.size(); ++i) {
    const auto& file = a.images[i];
    auto img = shape::read_image(file);
    if (!img) {
      return Failure{exit_bad_input, fmt::format("{}", img.error().message)};
    }
    auto r = shape::analyse_image(*img, opt, file);
    if (!r) {
      return Failure{exit_bad_input, fmt::format("{}", r.error().message)};
    }
    fmt::print(stderr, "{}: {}x{} px, {}-bit; threshold {:.1f} ({}), grains are the {} phase; {} objects, "
               "{} specks < {} px and {} on the border dropped; {} grains\n",
               file, r->width, r->height, r->bit_depth, r->phase.threshold_level, r->phase.otsu ? "Otsu" : "fixed",
               r->phase.grains_bright ? "bright" : "dark", r->cleaning.objects, r->cleaning.dropped_small,
               a.min_area, r->cleaning.dropped_border, r->grains.size());
    json ij = {{"file", file},
               {"width_px", r->width},
               {"height_px", r->height},
               {"bit_depth", r->bit_depth},
               {"threshold", {{"method", r->phase.otsu ? "otsu" : "fixed"},
                              {"level", r->phase.threshold_level},
                              {"fraction_of_full_scale", r->phase.threshold_level / img->max_value}}},
               {"grains_phase", r->phase.grains_bright ? "bright" : "dark"},
               {"border_bright_fraction", r->phase.border_bright_fraction},
               {"holes_filled_px", r->holes_filled_px},
               {"objects", r->cleaning.objects},
               {"dropped_small", r->cleaning.dropped_small},
               {"dropped_border", r->cleaning.dropped_border},
               {"grains", r->grains.size()}};
    if (!a.no_overlay) {
      ij["overlay"] = overlay_names[i];
      overlays.push_back(shape::overlay_image(*img, *r));
    }
    images.push_back(std::move(ij));
    results.push_back(std::move(r.value()));
  }
  return std::nullopt;
}

// Every grain, the β statistics and histogram, written with the overlays and summary.json.
std::optional<Failure> write_results(const ShapeArgs& a, const shape::ShapeOptions& opt, const Analysed& an,
                                     const fs::path& out_dir, const std::vector<std::string>& files,
                                     const std::vector<std::string>& overlay_names,
                                     std::chrono::steady_clock::time_point t0) {
  const auto& [results, overlays, images] = an;
  std::vector<double> betas, minors;
  json grains = json::array();
  for (const auto& r : results)
    for (const auto& g : r.grains) {
      betas.push_back(g.beta);
      minors.push_back(g.length_minor_px);
      json gj = shape::grain_json(g, opt.pixel_size_mm);
      gj["image"] = r.source;
      grains.push_back(std::move(gj));
    }
  if (betas.empty()) {
    return Failure{exit_failure,
                   fmt::format("no grain found in {} image(s): every object touches the border or is smaller than "
                               "--min-area {} px (see the counts above; try --invert if the wrong phase was taken)",
                               a.images.size(), a.min_area)};
  }
  const auto s = shape::summarise(betas, minors);
  const auto h = shape::beta_histogram(betas);
  json summary = shape::summary_json(s);
  json hist = shape::histogram_json(h);
  json options = {{"min_area_px", opt.min_area_px},
                  {"threshold", opt.threshold ? json(*opt.threshold) : json("otsu")},
                  {"invert", opt.invert},
                  {"separate", opt.separate},
                  {"separate_depth_px", opt.separation_depth_px},
                  {"pixel_size_mm", opt.pixel_size_mm ? json(*opt.pixel_size_mm) : json(nullptr)},
                  {"connectivity", "grains 8-connected, background 4-connected"}};

  auto dir = prepare_output_dir(out_dir, files);
  if (!dir) return Failure{exit_bad_input, dir.error().message};
  json doc = {{"schema", "grainlab.shape/1"},
              {"output_dir", dir->string()},
              {"options", options},
              {"images", images},
              {"summary", summary},
              {"histogram", hist},
              {"files", files},
              {"grains", grains}};
  auto fail = [](const Error& e) { return Failure{exit_failure, e.message}; };
  if (auto w = write_text_file_atomic(*dir / "grains.csv", shape::grains_csv(results, opt.pixel_size_mm)); !w)
    return fail(w.error());
  if (auto w = write_text_file_atomic(*dir / "beta_histogram.csv", shape::histogram_csv(h)); !w) return fail(w.error());
  if (auto w = plot::write_svg(shape::beta_figure(h, s.count), *dir / "beta_histogram.svg"); !w) return fail(w.error());
  for (std::size_t i = 0; i < overlays.size(); ++i)
    if (auto w = shape::write_png(overlays[i], *dir / overlay_names[i]); !w) return fail(w.error());
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  doc["elapsed_s"] = secs;
  if (auto w = write_text_file_atomic(*dir / "summary.json", doc.dump(2) + "\n"); !w) return fail(w.error());

  if (a.json_out) {
    fmt::print("{}\n", doc.dump(2));
  } else {
    fmt::print("grains: {}   beta mean {:.3f}, median {:.3f}, std {:.3f}, range {:.3f}-{:.3f}\n", s.count,
               s.beta_mean, s.beta_median, s.beta_std, s.beta_min, s.beta_max);
    fmt::print("fraction with 1.0 <= beta <= 1.4: {:.1f} %\n", 100.0 * s.fraction_beta_1_to_1_4);
    if (s.count_minor_below_30px)
      fmt::print("{} grain(s) have L_m < 30 px: their beta is less accurate (docs/shape.md)\n",
                 s.count_minor_below_30px);
    fmt::print("files in {}: {}\n", dir->string(), fmt::join(files, ", "));
  }
  fmt::print(stderr, "shape: {} image(s) in {:.2f} s\n", a.images.size(), secs);
  return std::nullopt;
}

int run_shape(const ShapeArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  auto fail = [](const Failure& f) {
    fmt::print(stderr, "grainlab shape: {}\n", f.message);
    return f.code;
  };
  shape::ShapeOptions opt;
  opt.min_area_px = a.min_area;
  if (a.have_pixel_size) opt.pixel_size_mm = a.pixel_size;
  if (a.have_threshold) opt.threshold = a.threshold;
  opt.invert = a.invert;
  opt.separate = a.separate;
  opt.separation_depth_px = a.separate_depth;
  if (auto v = opt.validate(); !v) return fail({exit_bad_input, v.error().message});
  const fs::path out_dir = a.out_dir.empty() ? unused_path("shape-results") : fs::path(a.out_dir);
  std::vector<std::string> overlay_names, files;
  if (auto f = output_names(a, out_dir, overlay_names, files)) return fail(*f);
  Analysed an;
  if (auto f = analyse_images(a, opt, overlay_names, an)) return fail(*f);
  if (auto f = write_results(a, opt, an, out_dir, files, overlay_names, t0)) return fail(*f);
  return exit_ok;
}

}  // namespace

void add_shape_command(CLI::App& app) {
  auto args = std::make_shared<ShapeArgs>();
  auto* sub = app.add_subcommand("shape", "Grain shape beta = L_M/L_m from images (SPEC §10; docs/shape.md)");
  sub->add_option("IMAGE", args->images, "PNG or JPEG images (8/16-bit, grey or colour)")->required();
  sub->add_option("--min-area", args->min_area, "drop specks and grains smaller than this [px]")
      ->capture_default_str();
  sub->add_option("--pixel-size", args->pixel_size, "side of one pixel [mm]: lengths also in mm");
  sub->add_option("--threshold", args->threshold,
                  "fixed threshold as a fraction of full scale, 0..1 (default: Otsu)");
  sub->add_flag("--invert", args->invert, "take the other phase as grains than the automatic choice");
  sub->add_flag("--separate", args->separate, "split touching grains (distance-transform watershed)");
  sub->add_option("--separate-depth", args->separate_depth,
                  "with --separate: minimum neck depth that splits two grains [px]")
      ->capture_default_str();
  sub->add_flag("--no-overlay", args->no_overlay, "do not write the overlay images");
  sub->add_flag("--json", args->json_out, "print the results as one JSON document");
  sub->add_option("-o,--output", args->out_dir, "folder for the results (default: a new ./shape-results)");
  register_command(app, sub, [args, sub] {
    args->have_pixel_size = sub->count("--pixel-size") > 0;
    args->have_threshold = sub->count("--threshold") > 0;
    return run_shape(*args);
  });
}

}  // namespace grainlab::cli
