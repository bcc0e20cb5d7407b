#pragma once
// Grain shape from an image (SPEC section 10; the study's Figs. 2-3): each grain's
// minimum-area enclosing rectangle, beta = L_M / L_m, and summary statistics.
#include <optional>
#include <string>
#include <vector>

#include "core/expected.hpp"
#include "shape/geometry.hpp"
#include "shape/image.hpp"
#include "shape/segment.hpp"

namespace grainlab::shape {

struct ShapeOptions {
  double min_area_px = 50;               ///< grains (and specks) below this area are dropped [px]
  std::optional<double> threshold;       ///< fixed threshold, fraction of full scale; empty = Otsu
  bool invert = false;                   ///< take the other phase than the automatic choice
  bool separate = false;                 ///< split touching grains (distance-transform watershed)
  double separation_depth_px = 2.0;      ///< minimum neck depth that separates two grains [px]
  std::optional<double> pixel_size_mm;   ///< side of a pixel [mm]; empty = lengths in px only

  Expected<void> validate() const;
};

/// One grain. Coordinates in pixels, x to the right, y downwards, origin at the centre of the
/// top-left pixel.
struct GrainShape {
  int id = 0;                  ///< 1.. in raster order of the grain's first pixel
  double centroid_x = 0, centroid_y = 0;
  double area_px = 0;          ///< pixel count
  double d_eq_px = 0;          ///< equivalent diameter 2 sqrt(area / pi)
  double length_major_px = 0;  ///< L_M, long side of the minimum-area enclosing rectangle
  double length_minor_px = 0;  ///< L_m, short side
  double beta = 0;             ///< L_M / L_m
  double orientation_deg = 0;  ///< direction of the long side, degrees in [0, 180), measured
                               ///< counter-clockwise on screen from the image's +x axis
  double hull_area_px = 0;     ///< area of the estimated convex outline
  double convexity = 0;        ///< area_px / hull_area_px (1 for a convex grain)
  Rectangle rectangle;         ///< the minimum-area rectangle, image coordinates
  std::vector<Pixel> outline;  ///< traced outer boundary pixels
};

struct ImageShapes {
  std::string source;          ///< file name (or a label for in-memory images)
  int width = 0, height = 0, bit_depth = 8;
  Binarised phase;             ///< threshold and phase decision (the mask itself is cleared)
  CleanStats cleaning;
  int holes_filled_px = 0;     ///< pixels turned to grain by hole filling
  std::vector<GrainShape> grains;
  BinaryImage excluded;        ///< pixels of grains dropped for touching the border (for overlays)
};

/// The whole pipeline on one image: binarise, fill holes, label (8-connected), optionally
/// separate touching grains, drop specks and border grains, trace outlines and measure.
Expected<ImageShapes> analyse_image(const GreyImage& image, const ShapeOptions& options,
                                    std::string source = "image");

/// Measures every region of a label image (labels 1..count), in label order.
std::vector<GrainShape> measure_grains(const LabelImage& labels);

struct ShapeSummary {
  int count = 0;
  double beta_mean = 0, beta_median = 0, beta_std = 0, beta_min = 0, beta_max = 0;
  double fraction_beta_1_to_1_4 = 0;  ///< fraction of grains with 1.0 <= beta <= 1.4
  int count_minor_below_30px = 0;     ///< grains with L_m < 30 px (beta less accurate, docs)
};

/// Summary statistics of beta; `betas` must not be empty.
ShapeSummary summarise(const std::vector<double>& betas, const std::vector<double>& minor_px);

struct BetaHistogram {
  std::vector<double> edges;       ///< bin k = [edges[k], edges[k+1]); the last bin is closed
  std::vector<int> counts;
  std::vector<double> frequency_percent;
  std::vector<double> cumulative_percent;  ///< at the right edge of each bin
};

/// Histogram of beta with bins of `bin_width` from 1.0 up to at least 2.0 (like the study's
/// Fig. 3: frequency per bin and cumulative frequency, in percent).
BetaHistogram beta_histogram(const std::vector<double>& betas, double bin_width = 0.1);

}  // namespace grainlab::shape
