#pragma once
// Declarative figures rendered to standalone SVG (no plotting library, no subprocess).
// Every figure grainlab writes (grading curves, q–ε_a, stress paths, d²W, histograms, fits)
// is described as data here and rendered by render_svg(), so all figures share one look.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.hpp"

namespace grainlab::plot {

enum class Scale { Linear, Log10 };

struct Axis {
  std::string label;                 ///< axis title, may contain Unicode (ε, σ, ′)
  Scale scale = Scale::Linear;
  std::optional<double> min, max;    ///< fixed range; automatic (with nice ticks) when empty
  bool reversed = false;             ///< e.g. grading curves drawn with coarse sizes to the left
};

enum class SeriesStyle { Line, Markers, LineMarkers, Steps };

struct Series {
  std::string name;                  ///< legend entry; empty = not in the legend
  std::vector<double> x, y;          ///< same length; non-finite points break the line
  SeriesStyle style = SeriesStyle::Line;
  std::string color;                 ///< CSS colour; empty = next colour of the palette
  double width = 1.5;                ///< stroke width [px]
  bool dashed = false;
  bool on_secondary_y = false;       ///< plot against Figure::y2
};

/// A histogram or bar chart: bar k spans [edges[k], edges[k+1]) with height heights[k].
struct Bars {
  std::string name;
  std::vector<double> edges;         ///< size = heights.size() + 1, increasing
  std::vector<double> heights;
  std::string color;
  bool on_secondary_y = false;
};

/// A text placed at a data point (e.g. the value of a marker), offset by (dx, dy) pixels from it
/// (dy positive downwards), left-aligned there. Drawn over the series; left out when the point is
/// not finite or lies outside the plot area. Labels do not widen the automatic axis ranges.
struct Label {
  double x = 0.0, y = 0.0;           ///< data coordinates (against Figure::y2 if on_secondary_y)
  std::string text;
  std::string color = "#333333";     ///< CSS colour
  double dx = 5.0, dy = -5.0;        ///< offset from the point [px]
  bool on_secondary_y = false;
};

/// Where the legend box goes inside the plot area; Auto picks the corner that covers least data.
enum class LegendCorner { Auto, TopLeft, TopRight, BottomLeft, BottomRight };

struct Figure {
  std::string title;
  Axis x, y;
  std::optional<Axis> y2;            ///< secondary (right) axis, e.g. cumulative frequency
  std::vector<Bars> bars;            ///< drawn first
  std::vector<Series> series;        ///< drawn over the bars
  std::vector<Label> labels;         ///< drawn over the series, under the legend
  int width_px = 640, height_px = 440;
  bool legend = true;
  LegendCorner legend_corner = LegendCorner::Auto;
};

// ---- Layout helpers (used by render_svg; public so that tests and other modules can check them).

struct Tick {
  double value = 0.0;
  std::string label;                 ///< empty for unlabelled minor ticks
  bool major = true;
};

/// The resolved range [lo, hi] of an axis (in data units, lo < hi) and its ticks.
struct AxisLayout {
  double lo = 0.0, hi = 1.0;
  Scale scale = Scale::Linear;
  bool reversed = false;
  std::vector<Tick> ticks;
};

/// "Nice" linear tick positions (multiples of 1, 2 or 5 × 10^k) inside [lo, hi], about `target`
/// intervals. Values are exact multiples of the step (computed as i·step).
std::vector<double> nice_linear_ticks(double lo, double hi, int target = 6);

/// Range and ticks of `axis` for data spanning [data_lo, data_hi] (finite; for Log10 positive).
/// Automatic ends are widened to a tick (linear) or to 1, 2 or 5 × 10^k (log); fixed ends kept.
AxisLayout layout_axis(const Axis& axis, double data_lo, double data_hi);

/// Pixel coordinate of data value v on an axis drawn from pixel p_lo (at layout.lo) to p_hi
/// (at layout.hi); a reversed axis swaps the ends. Log10 maps log10(v) linearly. NaN if v is not
/// finite or (log) not positive.
double to_pixel(const AxisLayout& layout, double v, double p_lo, double p_hi);

/// The plot area (inside the axes) in SVG pixels: x to the right, y downwards.
struct PlotArea {
  double left = 0, top = 0, width = 0, height = 0;
};
PlotArea plot_area(const Figure& fig);

/// The resolved x, y and (if present) y2 layouts render_svg uses for this figure.
struct FigureLayout {
  AxisLayout x, y;
  std::optional<AxisLayout> y2;
  PlotArea area;
};
FigureLayout layout_figure(const Figure& fig);

/// Text for XML content and attribute values: & < > " ' escaped, control characters and invalid
/// UTF-8 replaced by U+FFFD; valid Unicode (ε, σ′, …) kept as UTF-8.
std::string xml_escape(std::string_view text);

/// Tick label for a value, with the decimals the tick step needs ("0.2", "1e-05", "-0" → "0").
std::string format_tick(double value, double step);

/// Colour k of the palette render_svg uses for series without a colour (cycles).
std::string palette_color(std::size_t k);

/// The figure as a standalone SVG document (UTF-8).
std::string render_svg(const Figure& fig);

/// Writes render_svg(fig) to `path`; an error names the path.
Expected<void> write_svg(const Figure& fig, const std::filesystem::path& path);

}  // namespace grainlab::plot
