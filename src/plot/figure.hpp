#pragma once
// Declarative figures rendered to standalone SVG (no plotting library, no subprocess).
// Every figure grainlab writes (grading curves, q–ε_a, stress paths, d²W, histograms, fits)
// is described as data here and rendered by render_svg(), so all figures share one look.
#include <filesystem>
#include <optional>
#include <string>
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

struct Figure {
  std::string title;
  Axis x, y;
  std::optional<Axis> y2;            ///< secondary (right) axis, e.g. cumulative frequency
  std::vector<Bars> bars;            ///< drawn first
  std::vector<Series> series;        ///< drawn over the bars
  int width_px = 640, height_px = 440;
  bool legend = true;
};

/// The figure as a standalone SVG document (UTF-8).
std::string render_svg(const Figure& fig);

/// Writes render_svg(fig) to `path`; an error names the path.
Expected<void> write_svg(const Figure& fig, const std::filesystem::path& path);

}  // namespace grainlab::plot
