#pragma once
// What `grainlab shape` writes: the per-grain table, the beta histogram (table and figure like
// the study's Fig. 3) and an overlay image for checking the detection by eye.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plot/figure.hpp"
#include "shape/analysis.hpp"

namespace grainlab::shape {

/// One row per grain of every image. Columns: image, grain, x_px, y_px, area_px, d_eq_px,
/// L_M_px, L_m_px, beta, orientation_deg, convexity, hull_area_px and, with a pixel size,
/// area_mm2, d_eq_mm, L_M_mm, L_m_mm. Numbers are written with enough digits to round-trip.
std::string grains_csv(const std::vector<ImageShapes>& images, std::optional<double> pixel_size_mm);

/// One grain as summary.json's "grains" lists it (lengths in px; with a pixel size also in mm).
nlohmann::json grain_json(const GrainShape& g, std::optional<double> pixel_size_mm);
/// summary.json's "summary" (count, beta statistics) and "histogram" (edges, counts, percents).
nlohmann::json summary_json(const ShapeSummary& s);
nlohmann::json histogram_json(const BetaHistogram& h);

/// Columns: beta_from, beta_to, count, frequency_pct, cumulative_pct.
std::string histogram_csv(const BetaHistogram& h);

/// Bars of frequency (%) per beta bin and the cumulative frequency (%) on the right axis.
plot::Figure beta_figure(const BetaHistogram& h, int grain_count);

/// The input (grey) with each measured grain's traced outline (green, its boundary pixels), its
/// minimum-area rectangle (red, drawn under the outline) and its number (yellow, as in the CSV); grains dropped because they touch the
/// border are tinted blue.
RgbImage overlay_image(const GreyImage& image, const ImageShapes& shapes);

}  // namespace grainlab::shape
