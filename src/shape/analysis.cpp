#include "shape/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace grainlab::shape {

Expected<void> ShapeOptions::validate() const {
  if (!(min_area_px >= 0) || !std::isfinite(min_area_px))
    return make_error("--min-area {} must be a finite number >= 0 (pixels)", min_area_px);
  if (threshold && !(*threshold >= 0 && *threshold <= 1))
    return make_error("--threshold {} must lie in 0..1 (a fraction of full scale)", *threshold);
  if (!(separation_depth_px > 0) || !std::isfinite(separation_depth_px))
    return make_error("--separate-depth {} must be a finite number > 0 (pixels)", separation_depth_px);
  if (pixel_size_mm && (!(*pixel_size_mm > 0) || !std::isfinite(*pixel_size_mm)))
    return make_error("--pixel-size {} must be a finite number > 0 (mm)", *pixel_size_mm);
  return {};
}

std::vector<GrainShape> measure_grains(const LabelImage& labels) {
  const int w = labels.width, h = labels.height;
  const std::size_t n = static_cast<std::size_t>(labels.count) + 1;
  std::vector<double> area(n, 0), sx(n, 0), sy(n, 0);
  std::vector<Pixel> first(n, Pixel{-1, -1});
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const auto l = labels.at(x, y);
      if (!l) continue;
      if (area[l] == 0) first[l] = {x, y};
      area[l] += 1;
      sx[l] += x;
      sy[l] += y;
    }
  }
  std::vector<GrainShape> out;
  out.reserve(labels.count);
  std::vector<Point> pts;
  for (int l = 1; l <= labels.count; ++l) {
    if (area[l] == 0) continue;
    GrainShape g;
    g.id = l;
    g.area_px = area[l];
    g.centroid_x = sx[l] / area[l];
    g.centroid_y = sy[l] / area[l];
    g.d_eq_px = 2.0 * std::sqrt(area[l] / std::numbers::pi);
    g.outline = trace_outline(labels, l, first[l]);
    pts.clear();
    for (const auto& p : g.outline) pts.push_back({double(p.x), double(p.y)});
    // Image rows point down; the geometry works in a y-up frame so that angles come out
    // counter-clockwise as seen on screen. Flip y, measure, flip back.
    for (auto& p : pts) p.y = -p.y;
    const auto outline = pixel_outline_estimate(convex_hull(pts));
    Rectangle r = min_area_rectangle(outline);
    g.hull_area_px = std::abs(polygon_area(outline));
    g.convexity = g.hull_area_px > 0 ? g.area_px / g.hull_area_px : 1.0;
    g.length_major_px = r.length_major;
    g.length_minor_px = r.length_minor;
    g.beta = r.length_minor > 0 ? r.length_major / r.length_minor : 1.0;
    g.orientation_deg = r.angle_major * 180.0 / std::numbers::pi;
    if (g.orientation_deg >= 180.0) g.orientation_deg -= 180.0;
    for (auto& c : r.corners) c.y = -c.y;
    r.centre.y = -r.centre.y;
    g.rectangle = r;
    out.push_back(std::move(g));
  }
  return out;
}

Expected<ImageShapes> analyse_image(const GreyImage& image, const ShapeOptions& options, std::string source) {
  if (auto v = options.validate(); !v) return v.error();
  if (image.width <= 0 || image.height <= 0 || image.pixels.empty())
    return make_error("{}: empty image (zero size)", source);
  ImageShapes out;
  out.source = std::move(source);
  out.width = image.width;
  out.height = image.height;
  out.bit_depth = image.bit_depth;
  BinariseOptions bo;
  bo.threshold = options.threshold;
  bo.invert = options.invert;
  auto bin = binarise(image, bo);
  if (!bin) return make_error("{}: {}", out.source, bin.error().message);
  BinaryImage mask = std::move(bin->grains);
  std::size_t before = 0, after = 0;
  for (auto v : mask.v) before += v;
  fill_holes(mask);
  for (auto v : mask.v) after += v;
  out.holes_filled_px = static_cast<int>(after - before);
  out.phase = std::move(bin.value());
  out.phase.grains = BinaryImage{};
  LabelImage labels = options.separate ? separate_touching(mask, options.separation_depth_px)
                                       : label_components(mask);
  const LabelImage all = labels;  // before dropping: to mark border grains in the overlay
  out.cleaning = drop_small_and_border(labels, options.min_area_px);
  // Border grains (not specks) are kept as a mask so that an overlay can show what was left out.
  out.excluded = BinaryImage(image.width, image.height);
  {
    std::vector<std::int64_t> area(static_cast<std::size_t>(all.count) + 1, 0);
    for (auto l : all.v) ++area[l];
    for (std::size_t i = 0; i < all.v.size(); ++i)
      out.excluded.v[i] = all.v[i] && !labels.v[i] && static_cast<double>(area[all.v[i]]) >= options.min_area_px;
  }
  out.grains = measure_grains(labels);
  return out;
}

ShapeSummary summarise(const std::vector<double>& betas, const std::vector<double>& minor_px) {
  ShapeSummary s;
  s.count = static_cast<int>(betas.size());
  if (betas.empty()) return s;
  std::vector<double> b = betas;
  std::sort(b.begin(), b.end());
  double sum = 0;
  for (double v : b) sum += v;
  s.beta_mean = sum / b.size();
  const std::size_t m = b.size() / 2;
  s.beta_median = b.size() % 2 ? b[m] : 0.5 * (b[m - 1] + b[m]);
  double ss = 0;
  for (double v : b) ss += (v - s.beta_mean) * (v - s.beta_mean);
  s.beta_std = b.size() > 1 ? std::sqrt(ss / (b.size() - 1)) : 0.0;
  s.beta_min = b.front();
  s.beta_max = b.back();
  const auto in_range = std::count_if(b.begin(), b.end(), [](double v) { return v >= 1.0 && v <= 1.4; });
  s.fraction_beta_1_to_1_4 = static_cast<double>(in_range) / b.size();
  s.count_minor_below_30px =
      static_cast<int>(std::count_if(minor_px.begin(), minor_px.end(), [](double v) { return v < 30.0; }));
  return s;
}

BetaHistogram beta_histogram(const std::vector<double>& betas, double bin_width) {
  BetaHistogram h;
  double top = 2.0;
  for (double v : betas) top = std::max(top, v);
  const int nbins = std::max(1, static_cast<int>(std::ceil((top - 1.0) / bin_width - 1e-9)));
  for (int k = 0; k <= nbins; ++k) h.edges.push_back(1.0 + k * bin_width);
  h.counts.assign(nbins, 0);
  for (double v : betas) {
    int k = static_cast<int>(std::floor((v - 1.0) / bin_width + 1e-9));
    k = std::clamp(k, 0, nbins - 1);
    ++h.counts[k];
  }
  const double n = std::max<std::size_t>(betas.size(), 1);
  double cum = 0;
  for (int k = 0; k < nbins; ++k) {
    h.frequency_percent.push_back(100.0 * h.counts[k] / n);
    cum += h.counts[k];
    h.cumulative_percent.push_back(100.0 * cum / n);
  }
  return h;
}

}  // namespace grainlab::shape
