#include "shape/report.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

namespace grainlab::shape {

namespace {
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}
}  // namespace

std::string grains_csv(const std::vector<ImageShapes>& images, std::optional<double> pixel_size_mm) {
  std::string out =
      "image,grain,x_px,y_px,area_px,d_eq_px,L_M_px,L_m_px,beta,orientation_deg,convexity,hull_area_px";
  if (pixel_size_mm) out += ",area_mm2,d_eq_mm,L_M_mm,L_m_mm";
  out += '\n';
  for (const auto& img : images) {
    const std::string name = csv_field(img.source);
    for (const auto& g : img.grains) {
      out += fmt::format("{},{},{:.3f},{:.3f},{:.0f},{:.4f},{:.4f},{:.4f},{:.5f},{:.2f},{:.5f},{:.3f}", name,
                         g.id, g.centroid_x, g.centroid_y, g.area_px, g.d_eq_px, g.length_major_px,
                         g.length_minor_px, g.beta, g.orientation_deg, g.convexity, g.hull_area_px);
      if (pixel_size_mm) {
        const double s = *pixel_size_mm;
        out += fmt::format(",{:.6g},{:.6g},{:.6g},{:.6g}", g.area_px * s * s, g.d_eq_px * s,
                           g.length_major_px * s, g.length_minor_px * s);
      }
      out += '\n';
    }
  }
  return out;
}

std::string histogram_csv(const BetaHistogram& h) {
  std::string out = "beta_from,beta_to,count,frequency_pct,cumulative_pct\n";
  for (std::size_t k = 0; k < h.counts.size(); ++k)
    out += fmt::format("{:.2f},{:.2f},{},{:.3f},{:.3f}\n", h.edges[k], h.edges[k + 1], h.counts[k],
                       h.frequency_percent[k], h.cumulative_percent[k]);
  return out;
}

plot::Figure beta_figure(const BetaHistogram& h, int grain_count) {
  plot::Figure f;
  f.title = fmt::format("Grain shape: β = L_M/L_m ({} grains)", grain_count);
  f.x.label = "β = L_M / L_m";
  f.x.min = h.edges.front();
  f.x.max = h.edges.back();
  f.y.label = "frequency (%)";
  f.y.min = 0.0;
  f.y2 = plot::Axis{};
  f.y2->label = "cumulative frequency (%)";
  f.y2->min = 0.0;
  f.y2->max = 100.0;
  plot::Bars bars;
  bars.name = "frequency";
  bars.edges = h.edges;
  bars.heights = h.frequency_percent;
  bars.color = "#8fb3d9";
  f.bars.push_back(std::move(bars));
  plot::Series cum;
  cum.name = "cumulative";
  cum.style = plot::SeriesStyle::LineMarkers;
  cum.on_secondary_y = true;
  cum.color = "#c0392b";
  cum.x.push_back(h.edges.front());
  cum.y.push_back(0.0);
  for (std::size_t k = 0; k < h.cumulative_percent.size(); ++k) {
    cum.x.push_back(h.edges[k + 1]);
    cum.y.push_back(h.cumulative_percent[k]);
  }
  f.series.push_back(std::move(cum));
  return f;
}

namespace {

struct Canvas {
  RgbImage& img;
  void put(int x, int y, const std::uint8_t c[3]) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    auto* p = img.at(x, y);
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }
  void dot(int x, int y, int t, const std::uint8_t c[3]) {
    const int lo = -(t - 1) / 2, hi = t / 2;
    for (int dy = lo; dy <= hi; ++dy)
      for (int dx = lo; dx <= hi; ++dx) put(x + dx, y + dy, c);
  }
  void line(double x0, double y0, double x1, double y1, int t, const std::uint8_t c[3]) {
    const double len = std::hypot(x1 - x0, y1 - y0);
    const int steps = std::max(1, static_cast<int>(std::ceil(len * 2)));
    for (int i = 0; i <= steps; ++i) {
      const double s = double(i) / steps;
      dot(static_cast<int>(std::lround(x0 + s * (x1 - x0))), static_cast<int>(std::lround(y0 + s * (y1 - y0))), t, c);
    }
  }
};

// 3x5 digits, one row per 3 bits (top first).
constexpr std::uint8_t kDigits[10][5] = {
    {7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7}, {5, 5, 7, 1, 1},
    {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1}, {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7}};

void draw_number(Canvas& cv, int number, int cx, int cy, int scale, const std::uint8_t fg[3],
                 const std::uint8_t bg[3]) {
  const std::string s = std::to_string(number);
  const int cw = 4 * scale, width = static_cast<int>(s.size()) * cw - scale, height = 5 * scale;
  const int x0 = cx - width / 2, y0 = cy - height / 2;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto& d = kDigits[s[i] - '0'];
      for (int r = 0; r < 5; ++r)
        for (int c = 0; c < 3; ++c) {
          if (!(d[r] & (4 >> c))) continue;
          for (int yy = 0; yy < scale; ++yy)
            for (int xx = 0; xx < scale; ++xx) {
              const int px = x0 + static_cast<int>(i) * cw + c * scale + xx, py = y0 + r * scale + yy;
              if (pass == 0) {  // dark halo for legibility on any background
                for (int oy = -1; oy <= 1; ++oy)
                  for (int ox = -1; ox <= 1; ++ox) cv.put(px + ox, py + oy, bg);
              } else {
                cv.put(px, py, fg);
              }
            }
        }
    }
  }
}

}  // namespace

RgbImage overlay_image(const GreyImage& image, const ImageShapes& shapes) {
  RgbImage out(image.width, image.height);
  const bool mark_excluded = shapes.excluded.v.size() == image.pixels.size();
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const auto g = static_cast<std::uint8_t>(image.bit_depth == 16 ? (image.pixels[i] + 128u) / 257u : image.pixels[i]);
    std::uint8_t* p = &out.rgb[3 * i];
    if (mark_excluded && shapes.excluded.v[i]) {
      p[0] = static_cast<std::uint8_t>(g / 2);
      p[1] = static_cast<std::uint8_t>(g / 2);
      p[2] = static_cast<std::uint8_t>(std::min(255, g / 2 + 110));
    } else {
      p[0] = p[1] = p[2] = g;
    }
  }
  Canvas cv{out};
  const int t = std::max(1, static_cast<int>(std::lround(std::min(image.width, image.height) / 1500.0)));
  const std::uint8_t green[3] = {40, 220, 60}, red[3] = {235, 40, 40}, yellow[3] = {255, 230, 0},
                     black[3] = {0, 0, 0};
  // Rectangles first, outlines over them: on a rectangular grain the two coincide, and the
  // outline (the grain's own pixels) stays visible.
  for (const auto& g : shapes.grains) {
    const auto& c = g.rectangle.corners;
    for (int k = 0; k < 4; ++k) cv.line(c[k].x, c[k].y, c[(k + 1) % 4].x, c[(k + 1) % 4].y, t, red);
  }
  for (const auto& g : shapes.grains)
    for (const auto& p : g.outline) cv.put(p.x, p.y, green);
  for (const auto& g : shapes.grains) {
    const int scale = std::clamp(static_cast<int>(g.length_minor_px / 12.0), 1, 4 * t);
    draw_number(cv, g.id, static_cast<int>(std::lround(g.centroid_x)), static_cast<int>(std::lround(g.centroid_y)),
                scale, yellow, black);
  }
  return out;
}

nlohmann::json grain_json(const GrainShape& g, std::optional<double> px_mm) {
  nlohmann::json j = {{"grain", g.id},
                      {"x_px", g.centroid_x},
                      {"y_px", g.centroid_y},
                      {"area_px", g.area_px},
                      {"d_eq_px", g.d_eq_px},
                      {"L_M_px", g.length_major_px},
                      {"L_m_px", g.length_minor_px},
                      {"beta", g.beta},
                      {"orientation_deg", g.orientation_deg},
                      {"convexity", g.convexity},
                      {"hull_area_px", g.hull_area_px}};
  if (px_mm) {
    j["area_mm2"] = g.area_px * *px_mm * *px_mm;
    j["d_eq_mm"] = g.d_eq_px * *px_mm;
    j["L_M_mm"] = g.length_major_px * *px_mm;
    j["L_m_mm"] = g.length_minor_px * *px_mm;
  }
  return j;
}

nlohmann::json summary_json(const ShapeSummary& s) {
  return {{"count", s.count},
          {"beta_mean", s.beta_mean},
          {"beta_median", s.beta_median},
          {"beta_std", s.beta_std},
          {"beta_min", s.beta_min},
          {"beta_max", s.beta_max},
          {"fraction_beta_1_to_1_4", s.fraction_beta_1_to_1_4},
          {"count_minor_below_30px", s.count_minor_below_30px}};
}

nlohmann::json histogram_json(const BetaHistogram& h) {
  return {{"edges", h.edges}, {"counts", h.counts}, {"frequency_pct", h.frequency_percent},
          {"cumulative_pct", h.cumulative_percent}};
}

}  // namespace grainlab::shape
