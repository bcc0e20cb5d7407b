// SVG rendering of plot::Figure (see figure.hpp). Plain string building: no plotting library.
//
// Geometry: a fixed frame of margins around the plot area (left/bottom for tick labels and axis
// titles, right for a secondary axis), data mapped linearly (or linearly in log10) into it, and
// everything drawn inside the area clipped to it. Non-finite points (and non-positive ones on a
// log axis) break lines. Colours not given come from one palette, bars first, then series.
#include "plot/figure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include <fmt/core.h>

#include "core/hash.hpp"
#include "core/output_dir.hpp"

namespace grainlab::plot {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Tableau-10: distinguishable, prints reasonably in grey.
constexpr std::array<const char*, 10> kPalette = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                                  "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                                                  "#bcbd22", "#17becf"};

constexpr double kMarginLeft = 74, kMarginRightPlain = 24, kMarginRightY2 = 74;
constexpr double kMarginTopPlain = 20, kMarginTopTitle = 42, kMarginBottom = 58;
constexpr double kFontSize = 12, kTickFontSize = 11, kTitleFontSize = 14;

bool valid_on(Scale s, double v) { return std::isfinite(v) && (s == Scale::Linear || v > 0.0); }

double fwd(Scale s, double v) { return s == Scale::Log10 ? std::log10(v) : v; }

// Step of about `target` intervals over [lo, hi]: 1, 2 or 5 × 10^k.
double nice_step(double lo, double hi, int target) {
  const double span = hi - lo;
  if (!(span > 0.0) || !std::isfinite(span)) return 1.0;
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double m = norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0;
  return m * mag;
}

std::vector<double> ticks_with_step(double lo, double hi, double step) {
  std::vector<double> out;
  const double eps = 1e-9;
  const double i0 = std::ceil(lo / step - eps), i1 = std::floor(hi / step + eps);
  if (!(i1 - i0 < 1000.0)) return out;
  for (double i = i0; i <= i1; i += 1.0) out.push_back(i * step == 0.0 ? 0.0 : i * step);
  return out;
}

// Largest (down) or smallest (up) value of the 1-2-5 sequence bounding v > 0.
double snap125(double v, bool down) {
  const double k = std::floor(std::log10(v));
  const double candidates[] = {1, 2, 5, 10, 20};
  double best = down ? std::pow(10.0, k - 1) * 5.0 : std::pow(10.0, k + 1) * 2.0;
  for (double m : candidates) {
    for (double kk : {k - 1, k, k + 1}) {
      const double c = m * std::pow(10.0, kk);
      const double tol = 1e-12 * v;
      if (down && c <= v + tol && c > best) best = c;
      if (!down && c >= v - tol && c < best) best = c;
    }
  }
  return best;
}

std::string format_log_label(double v) {
  std::string s = fmt::format("{:.6g}", v);
  return s;
}

std::vector<Tick> log_ticks(double lo, double hi) {
  std::vector<Tick> out;
  const double span = std::log10(hi / lo);
  const int k0 = static_cast<int>(std::floor(std::log10(lo))) - 1;
  const int k1 = static_cast<int>(std::ceil(std::log10(hi))) + 1;
  std::vector<int> major_m, minor_m;
  int stride = 1;
  if (span <= 1.3) {
    major_m = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  } else if (span <= 3.2) {
    major_m = {1, 2, 5};
    minor_m = {3, 4, 6, 7, 8, 9};
  } else {
    major_m = {1};
    if (span <= 8.0) minor_m = {2, 3, 4, 5, 6, 7, 8, 9};
    stride = std::max(1, static_cast<int>(std::ceil(span / 8.0)));
  }
  const double tol = 1e-9;
  auto inside = [&](double v) { return v >= lo * (1 - tol) && v <= hi * (1 + tol); };
  for (int k = k0; k <= k1; ++k) {
    const double dec = std::pow(10.0, k);
    for (int m : major_m) {
      const double v = m * dec;
      if (!inside(v)) continue;
      const bool labelled = (m != 1) || (k % stride == 0);
      out.push_back({v, labelled ? format_log_label(v) : std::string{}, labelled});
    }
    for (int m : minor_m) {
      const double v = m * dec;
      if (inside(v)) out.push_back({v, {}, false});
    }
  }
  std::sort(out.begin(), out.end(), [](const Tick& a, const Tick& b) { return a.value < b.value; });
  return out;
}

std::string px(double v) { return fmt::format("{:.2f}", v); }

// Number of Unicode code points (for a rough text width).
std::size_t text_length(std::string_view s) {
  std::size_t n = 0;
  for (unsigned char c : s)
    if ((c & 0xC0) != 0x80) ++n;
  return n;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

bool uses_y2(const Figure& fig, bool on_secondary) { return on_secondary && fig.y2.has_value(); }

}  // namespace

std::vector<double> nice_linear_ticks(double lo, double hi, int target) {
  if (!(lo < hi) || !std::isfinite(lo) || !std::isfinite(hi)) return {};
  return ticks_with_step(lo, hi, nice_step(lo, hi, target));
}

std::string format_tick(double value, double step) {
  step = std::abs(step);
  if (!std::isfinite(value)) return "NaN";
  if (step > 0.0 && std::abs(value) < step * 1e-9) return "0";
  if (std::abs(value) >= 1e6 || (step > 0.0 && step < 1e-4)) {
    std::string s = fmt::format("{:.6g}", value);
    return s == "-0" ? "0" : s;
  }
  int decimals = 0;
  if (step > 0.0 && step < 1.0) decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::string s = fmt::format("{:.{}f}", value, decimals);
  if (s.find_first_not_of("-0.") == std::string::npos) return "0";
  return s;
}

AxisLayout layout_axis(const Axis& axis, double data_lo, double data_hi) {
  AxisLayout L;
  L.scale = axis.scale;
  L.reversed = axis.reversed;
  const bool log = axis.scale == Scale::Log10;
  std::optional<double> fmin = axis.min, fmax = axis.max;
  if (fmin && !valid_on(axis.scale, *fmin)) fmin.reset();
  if (fmax && !valid_on(axis.scale, *fmax)) fmax.reset();
  double lo = data_lo, hi = data_hi;
  const bool have_data = valid_on(axis.scale, lo) && valid_on(axis.scale, hi) && lo <= hi;
  if (!have_data) {
    lo = log ? 1.0 : 0.0;
    hi = log ? 10.0 : 1.0;
  }
  if (fmin) lo = *fmin;
  if (fmax) hi = *fmax;
  if (fmin && !fmax && hi <= lo) hi = log ? lo * 10.0 : lo + 1.0;
  if (fmax && !fmin && lo >= hi) lo = log ? hi / 10.0 : hi - 1.0;
  if (lo > hi) std::swap(lo, hi);
  if (lo == hi) {
    if (log) {
      lo /= 2.0;
      hi *= 2.0;
    } else {
      const double d = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
      lo -= d;
      hi += d;
    }
  }
  if (log) {
    if (!fmin) lo = snap125(lo, true);
    if (!fmax) hi = snap125(hi, false);
    L.lo = lo;
    L.hi = hi;
    L.ticks = log_ticks(lo, hi);
  } else {
    const double step = nice_step(lo, hi, 6);
    if (!fmin) lo = std::floor(lo / step + 1e-9) * step;
    if (!fmax) hi = std::ceil(hi / step - 1e-9) * step;
    if (lo == 0.0) lo = 0.0;  // no -0
    L.lo = lo;
    L.hi = hi;
    const double tstep = nice_step(lo, hi, 6);
    for (double v : ticks_with_step(lo, hi, tstep)) L.ticks.push_back({v, format_tick(v, tstep), true});
  }
  return L;
}

double to_pixel(const AxisLayout& L, double v, double p_lo, double p_hi) {
  if (!valid_on(L.scale, v)) return kNaN;
  const double a = fwd(L.scale, L.lo), b = fwd(L.scale, L.hi);
  double t = (fwd(L.scale, v) - a) / (b - a);
  if (L.reversed) t = 1.0 - t;
  return p_lo + t * (p_hi - p_lo);
}

PlotArea plot_area(const Figure& fig) {
  PlotArea a;
  a.left = kMarginLeft;
  a.top = fig.title.empty() ? kMarginTopPlain : kMarginTopTitle;
  const double right = fig.y2 ? kMarginRightY2 : kMarginRightPlain;
  a.width = std::max(10.0, fig.width_px - a.left - right);
  a.height = std::max(10.0, fig.height_px - a.top - kMarginBottom);
  return a;
}

FigureLayout layout_figure(const Figure& fig) {
  Range rx, ry, ry2;
  const Scale sx = fig.x.scale, sy = fig.y.scale;
  const Scale sy2 = fig.y2 ? fig.y2->scale : Scale::Linear;
  for (const auto& b : fig.bars) {
    const bool second = uses_y2(fig, b.on_secondary_y);
    const Scale ys = second ? sy2 : sy;
    Range& r = second ? ry2 : ry;
    bool any = false;
    for (std::size_t k = 0; k + 1 < b.edges.size() && k < b.heights.size(); ++k) {
      if (!valid_on(sx, b.edges[k]) || !valid_on(sx, b.edges[k + 1]) || !valid_on(ys, b.heights[k]))
        continue;
      rx.add(b.edges[k]);
      rx.add(b.edges[k + 1]);
      r.add(b.heights[k]);
      any = true;
    }
    if (any && ys == Scale::Linear) r.add(0.0);  // bars stand on zero
  }
  for (const auto& s : fig.series) {
    const bool second = uses_y2(fig, s.on_secondary_y);
    const Scale ys = second ? sy2 : sy;
    Range& r = second ? ry2 : ry;
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!valid_on(sx, s.x[i]) || !valid_on(ys, s.y[i])) continue;
      rx.add(s.x[i]);
      r.add(s.y[i]);
    }
  }
  FigureLayout out;
  out.area = plot_area(fig);
  out.x = layout_axis(fig.x, rx.lo, rx.hi);
  out.y = layout_axis(fig.y, ry.lo, ry.hi);
  if (fig.y2) out.y2 = layout_axis(*fig.y2, ry2.lo, ry2.hi);
  return out;
}

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  const char* replacement = "\xEF\xBF\xBD";  // U+FFFD
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = p[i];
    if (c < 0x80) {
      switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        case '\'': out += "&apos;"; break;
        default:
          if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') out += replacement;
          else if (c == 0x7F) out += replacement;
          else out += static_cast<char>(c);
      }
      ++i;
      continue;
    }
    // Multi-byte UTF-8: validate length, continuation bytes, overlongs, surrogates, range.
    int len = 0;
    std::uint32_t cp = 0;
    if (c >= 0xC2 && c <= 0xDF) { len = 2; cp = c & 0x1F; }
    else if (c >= 0xE0 && c <= 0xEF) { len = 3; cp = c & 0x0F; }
    else if (c >= 0xF0 && c <= 0xF4) { len = 4; cp = c & 0x07; }
    bool ok = len > 0 && i + static_cast<std::size_t>(len) <= n;
    for (int k = 1; ok && k < len; ++k) {
      const unsigned char cc = p[i + static_cast<std::size_t>(k)];
      if ((cc & 0xC0) != 0x80) ok = false;
      cp = (cp << 6) | (cc & 0x3F);
    }
    if (ok) {
      if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) ||
          (cp >= 0xD800 && cp <= 0xDFFF) || cp == 0xFFFE || cp == 0xFFFF)
        ok = false;
    }
    if (ok) {
      out.append(text.substr(i, static_cast<std::size_t>(len)));
      i += static_cast<std::size_t>(len);
    } else {
      out += replacement;
      ++i;
    }
  }
  return out;
}

std::string palette_color(std::size_t k) { return kPalette[k % kPalette.size()]; }

namespace {

// One SVG being drawn: the figure's layout, the output text, and what the legend needs (its
// entries, and pixel samples of what is drawn, to choose the emptiest corner). render_svg()
// calls its parts in drawing order.
struct SvgRenderer {
  const Figure& fig;
  const FigureLayout FL;
  const PlotArea& A;
  const double x0, x1, yb, yt;
  std::string clip;  // a clip-path id unique to this figure's content
  std::string o;
  struct LegendEntry {
    std::string name, color;
    bool bar = false, line = true, markers = false, dashed = false;
    double width = 1.5;
  };
  std::vector<LegendEntry> legend;
  // Pixel samples of what is drawn, to choose the emptiest corner for the legend.
  std::vector<std::pair<double, double>> samples;
  std::size_t palette_next = 0;

  explicit SvgRenderer(const Figure& f)
      : fig(f), FL(layout_figure(f)), A(FL.area), x0(A.left), x1(A.left + A.width), yb(A.top + A.height), yt(A.top) {
    o.reserve(8192);
  }
  double X(double v) const { return to_pixel(FL.x, v, x0, x1); }
  double Y(double v, bool second) const {
    return second && FL.y2 ? to_pixel(*FL.y2, v, yb, yt) : to_pixel(FL.y, v, yb, yt);
  }
  std::string pick(const std::string& c) {
    if (!c.empty()) return c;
    return std::string(kPalette[palette_next++ % kPalette.size()]);
  }

  void clip_id() {
    // A clip-path id unique to this figure's content, so several inline SVGs in one HTML page
    // do not share (and misuse) each other's clip rectangles.
    StateHasher h;
    h.add_value(fig.width_px);
    h.add_value(fig.height_px);
    h.add_bytes(fig.title.data(), fig.title.size());
    for (const auto& s : fig.series) {
      h.add(std::span<const double>(s.x));
      h.add(std::span<const double>(s.y));
    }
    for (const auto& b : fig.bars) h.add(std::span<const double>(b.heights));
    clip = fmt::format("grainlab-clip-{:016x}", h.value());
  }
  void header() {
    o += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    o += fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
        "font-family=\"DejaVu Sans, Liberation Sans, Arial, sans-serif\" font-size=\"{2}\">\n",
        fig.width_px, fig.height_px, kFontSize);
    if (!fig.title.empty()) o += fmt::format("<title>{}</title>\n", xml_escape(fig.title));
    o += "<rect x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    o += fmt::format("<defs><clipPath id=\"{}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath></defs>\n",
                     clip, px(x0), px(yt), px(A.width), px(A.height));
  }
  void grid() {
    // Grid at major ticks.
    o += "<g stroke=\"#e3e3e3\" stroke-width=\"1\">\n";
    for (const auto& t : FL.x.ticks) {
      if (!t.major) continue;
      const double p = X(t.value);
      o += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>\n", px(p), px(yt), px(yb));
    }
    for (const auto& t : FL.y.ticks) {
      if (!t.major) continue;
      const double p = to_pixel(FL.y, t.value, yb, yt);
      o += fmt::format("<line x1=\"{1}\" y1=\"{0}\" x2=\"{2}\" y2=\"{0}\"/>\n", px(p), px(x0), px(x1));
    }
    o += "</g>\n";
  }
  // Bars, then series, inside the plot area's clip group (opened here, closed by series()).
  void bars() {
    o += fmt::format("<g clip-path=\"url(#{})\">\n", clip);
    for (const auto& b : fig.bars) {
      const std::string color = pick(b.color);
      const bool second = uses_y2(fig, b.on_secondary_y);
      const AxisLayout& ly = second ? *FL.y2 : FL.y;
      const double base_v = ly.scale == Scale::Log10 ? ly.lo : std::clamp(0.0, ly.lo, ly.hi);
      const double base = to_pixel(ly, base_v, yb, yt);
      o += fmt::format("<g fill=\"{}\" fill-opacity=\"0.55\" stroke=\"{}\" stroke-width=\"0.8\">\n",
                       xml_escape(color), xml_escape(color));
      for (std::size_t k = 0; k + 1 < b.edges.size() && k < b.heights.size(); ++k) {
        const double xa = X(b.edges[k]), xb = X(b.edges[k + 1]);
        const double yv = Y(b.heights[k], second);
        if (!std::isfinite(xa) || !std::isfinite(xb) || !std::isfinite(yv)) continue;
        const double left = std::min(xa, xb), w = std::abs(xb - xa);
        const double top = std::min(yv, base), hgt = std::abs(base - yv);
        o += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>\n", px(left), px(top),
                         px(w), px(hgt));
        for (int i = 0; i <= 4; ++i)
          for (int j = 0; j <= 4; ++j) samples.emplace_back(left + w * i / 4.0, top + hgt * j / 4.0);
      }
      o += "</g>\n";
      if (!b.name.empty()) legend.push_back({b.name, color, true, false, false, false, 1.0});
    }
  }
  void series() {
    for (const auto& s : fig.series) {
      const std::string color = pick(s.color);
      const bool second = uses_y2(fig, s.on_secondary_y);
      const std::size_t n = std::min(s.x.size(), s.y.size());
      std::vector<double> qx(n), qy(n);
      for (std::size_t i = 0; i < n; ++i) {
        qx[i] = X(s.x[i]);
        qy[i] = Y(s.y[i], second);
      }
      auto ok = [&](std::size_t i) { return std::isfinite(qx[i]) && std::isfinite(qy[i]); };
      const bool draw_line = s.style == SeriesStyle::Line || s.style == SeriesStyle::LineMarkers ||
                             s.style == SeriesStyle::Steps;
      const bool draw_markers = s.style == SeriesStyle::Markers || s.style == SeriesStyle::LineMarkers;
      if (draw_line) {
        std::string d;
        bool pen_down = false;
        for (std::size_t i = 0; i < n; ++i) {
          if (!ok(i)) {
            pen_down = false;
            continue;
          }
          if (!pen_down) {
            d += fmt::format("M{},{}", px(qx[i]), px(qy[i]));
            pen_down = true;
          } else if (s.style != SeriesStyle::Steps && i + 1 < n && ok(i + 1) &&
                     std::round(qx[i] * 100) == std::round(qx[i - 1] * 100) &&
                     std::round(qy[i] * 100) == std::round(qy[i - 1] * 100)) {
            continue;  // the same pixel position as the previous point (dense data)
          } else if (s.style == SeriesStyle::Steps) {
            // Post step: hold y until the next x, then jump.
            d += fmt::format("L{},{}L{},{}", px(qx[i]), px(qy[i - 1]), px(qx[i]), px(qy[i]));
          } else {
            d += fmt::format("L{},{}", px(qx[i]), px(qy[i]));
          }
          if (i > 0 && ok(i - 1)) {
            // Points along the segment, about one per 6 px (none for sub-pixel segments).
            const double len = std::hypot(qx[i] - qx[i - 1], qy[i] - qy[i - 1]);
            const int parts = static_cast<int>(std::min(8.0, std::floor(len / 6.0)));
            for (int k = 1; k < parts; ++k) {
              const double t = k / static_cast<double>(parts);
              samples.emplace_back(qx[i - 1] + t * (qx[i] - qx[i - 1]),
                                   qy[i - 1] + t * (qy[i] - qy[i - 1]));
            }
          }
          samples.emplace_back(qx[i], qy[i]);
        }
        if (!d.empty()) {
          o += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" "
                           "stroke-linejoin=\"round\" stroke-linecap=\"round\"{}/>\n",
                           d, xml_escape(color), s.width, s.dashed ? " stroke-dasharray=\"6 4\"" : "");
        }
      }
      if (draw_markers) {
        o += fmt::format("<g fill=\"{}\">\n", xml_escape(color));
        for (std::size_t i = 0; i < n; ++i) {
          if (!ok(i)) continue;
          o += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"3\"/>\n", px(qx[i]), px(qy[i]));
          samples.emplace_back(qx[i], qy[i]);
        }
        o += "</g>\n";
      }
      if (!s.name.empty())
        legend.push_back({s.name, color, false, draw_line, draw_markers, s.dashed, s.width});
    }
    o += "</g>\n";
  }
  void point_labels() {
    // Point labels: outside the clip group (a label near the frame may run past it), but only for
    // points inside the plot area.
    if (!fig.labels.empty()) {
      o += fmt::format("<g class=\"labels\" font-size=\"{}\">\n", kTickFontSize);
      // A label that would overlap one already placed (points close together, e.g. seeds at one
      // state) moves down a line at a time, up to 8 lines, so that each stays readable.
      struct Box {
        double x0, x1, y0, y1;
      };
      std::vector<Box> placed;
      const double line_h = kTickFontSize + 2;
      for (const auto& l : fig.labels) {
        const double lx = X(l.x), ly = Y(l.y, uses_y2(fig, l.on_secondary_y));
        if (!std::isfinite(lx) || !std::isfinite(ly) || lx < x0 - 0.5 || lx > x1 + 0.5 || ly < yt - 0.5 || ly > yb + 0.5)
          continue;
        const double tx = lx + l.dx, width = 6.2 * static_cast<double>(text_length(l.text));
        double ty = ly + l.dy;
        auto collides = [&](double y) {
          for (const Box& b : placed)
            if (tx < b.x1 && tx + width > b.x0 && y - line_h + 2 < b.y1 && y + 2 > b.y0) return true;
          return false;
        };
        for (int k = 0; k < 8 && collides(ty); ++k) ty += line_h;
        placed.push_back({tx, tx + width, ty - line_h + 2, ty + 2});
        o += fmt::format("<text x=\"{}\" y=\"{}\" fill=\"{}\">{}</text>\n", px(tx), px(ty), xml_escape(l.color),
                         xml_escape(l.text));
        // The text's extent counts as drawn for the legend's choice of corner.
        const double w = 6.2 * static_cast<double>(text_length(l.text));
        for (int k = 0; k <= 4; ++k) samples.emplace_back(tx + w * k / 4.0, ty - 4);
      }
      o += "</g>\n";
    }
  }
  void frame_and_ticks() {
    // Frame, ticks, tick labels.
    o += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\" stroke-width=\"1\"/>\n",
                     px(x0), px(yt), px(A.width), px(A.height));
    o += "<g stroke=\"black\" stroke-width=\"1\">\n";
    for (const auto& t : FL.x.ticks) {
      const double p = X(t.value);
      o += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>\n", px(p), px(yb),
                       px(yb + (t.major ? 5 : 3)));
    }
    for (const auto& t : FL.y.ticks) {
      const double p = to_pixel(FL.y, t.value, yb, yt);
      o += fmt::format("<line x1=\"{1}\" y1=\"{0}\" x2=\"{2}\" y2=\"{0}\"/>\n", px(p), px(x0 - (t.major ? 5 : 3)), px(x0));
    }
    if (FL.y2) {
      for (const auto& t : FL.y2->ticks) {
        const double p = to_pixel(*FL.y2, t.value, yb, yt);
        o += fmt::format("<line x1=\"{1}\" y1=\"{0}\" x2=\"{2}\" y2=\"{0}\"/>\n", px(p), px(x1), px(x1 + (t.major ? 5 : 3)));
      }
    }
    o += "</g>\n";
    o += fmt::format("<g font-size=\"{}\" fill=\"black\">\n", kTickFontSize);
    for (const auto& t : FL.x.ticks) {
      if (t.label.empty()) continue;
      o += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", px(X(t.value)),
                       px(yb + 18), xml_escape(t.label));
    }
    for (const auto& t : FL.y.ticks) {
      if (t.label.empty()) continue;
      o += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\n", px(x0 - 8),
                       px(to_pixel(FL.y, t.value, yb, yt) + 4), xml_escape(t.label));
    }
    if (FL.y2) {
      for (const auto& t : FL.y2->ticks) {
        if (t.label.empty()) continue;
        o += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"start\">{}</text>\n", px(x1 + 8),
                         px(to_pixel(*FL.y2, t.value, yb, yt) + 4), xml_escape(t.label));
      }
    }
    o += "</g>\n";
  }
  void titles() {
    // Axis titles and figure title.
    if (!fig.x.label.empty())
      o += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", px(x0 + A.width / 2),
                       px(yb + 42), xml_escape(fig.x.label));
    if (!fig.y.label.empty()) {
      const double cx = 18, cy = yt + A.height / 2;
      o += fmt::format("<text x=\"{0}\" y=\"{1}\" text-anchor=\"middle\" transform=\"rotate(-90 {0} {1})\">{2}</text>\n",
                       px(cx), px(cy), xml_escape(fig.y.label));
    }
    if (fig.y2 && !fig.y2->label.empty()) {
      const double cx = fig.width_px - 16.0, cy = yt + A.height / 2;
      o += fmt::format("<text x=\"{0}\" y=\"{1}\" text-anchor=\"middle\" transform=\"rotate(90 {0} {1})\">{2}</text>\n",
                       px(cx), px(cy), xml_escape(fig.y2->label));
    }
    if (!fig.title.empty())
      o += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"{}\" font-weight=\"bold\">{}</text>\n",
                       px(fig.width_px / 2.0), px(26), kTitleFontSize, xml_escape(fig.title));
  }
  void legend_box() {
    // Legend.
    if (fig.legend && !legend.empty()) {
      std::size_t maxlen = 0;
      for (const auto& e : legend) maxlen = std::max(maxlen, text_length(e.name));
      const double row = 18, pad = 6;
      const double bw = std::min(A.width - 16, 38 + 6.8 * static_cast<double>(maxlen) + pad);
      const double bh = pad * 2 + row * static_cast<double>(legend.size());
      struct Corner { double x, y; };
      const Corner corners[4] = {{x0 + 8, yt + 8}, {x1 - 8 - bw, yt + 8},
                                 {x1 - 8 - bw, yb - 8 - bh}, {x0 + 8, yb - 8 - bh}};
      int pickc = 0;
      switch (fig.legend_corner) {
        case LegendCorner::TopLeft: pickc = 0; break;
        case LegendCorner::TopRight: pickc = 1; break;
        case LegendCorner::BottomRight: pickc = 2; break;
        case LegendCorner::BottomLeft: pickc = 3; break;
        case LegendCorner::Auto: {
          std::size_t best = std::numeric_limits<std::size_t>::max();
          for (int c = 0; c < 4; ++c) {
            std::size_t cnt = 0;
            for (const auto& [sx, sy] : samples)
              if (sx >= corners[c].x - 4 && sx <= corners[c].x + bw + 4 && sy >= corners[c].y - 4 &&
                  sy <= corners[c].y + bh + 4)
                ++cnt;
            if (cnt < best) {
              best = cnt;
              pickc = c;
            }
          }
          break;
        }
      }
      const double lx = corners[pickc].x, ly = corners[pickc].y;
      o += "<g class=\"legend\">\n";
      o += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"white\" fill-opacity=\"0.9\" stroke=\"#999999\" stroke-width=\"0.8\"/>\n",
                       px(lx), px(ly), px(bw), px(bh));
      for (std::size_t i = 0; i < legend.size(); ++i) {
        const auto& e = legend[i];
        const double cy = ly + pad + row * (static_cast<double>(i) + 0.5);
        const std::string col = xml_escape(e.color);
        if (e.bar) {
          o += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"22\" height=\"10\" fill=\"{}\" fill-opacity=\"0.55\" stroke=\"{}\"/>\n",
                           px(lx + 6), px(cy - 5), col, col);
        }
        if (e.line) {
          o += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"{}\"{}/>\n",
                           px(lx + 6), px(cy), px(lx + 28), px(cy), col, e.width,
                           e.dashed ? " stroke-dasharray=\"6 4\"" : "");
        }
        if (e.markers)
          o += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"3\" fill=\"{}\"/>\n", px(lx + 17), px(cy), col);
        o += fmt::format("<text x=\"{}\" y=\"{}\">{}</text>\n", px(lx + 34), px(cy + 4), xml_escape(e.name));
      }
      o += "</g>\n";
    }
  }
};

}  // namespace

std::string render_svg(const Figure& fig) {
  SvgRenderer r(fig);
  r.clip_id();
  r.header();
  r.grid();
  r.bars();
  r.series();
  r.point_labels();
  r.frame_and_ticks();
  r.titles();
  r.legend_box();
  r.o += "</svg>\n";
  return r.o;
}

Expected<void> write_svg(const Figure& fig, const std::filesystem::path& path) {
  auto r = write_text_file_atomic(path, render_svg(fig));
  if (!r) return make_error("cannot write figure {}: {}", path.string(), r.error().message);
  return {};
}

}  // namespace grainlab::plot
