#pragma once
// From a grey image to labelled grains: binarisation (Otsu or a fixed threshold), choice of the
// grain phase, hole filling, connected-component labelling, removal of specks and of grains cut
// by the image border, and the optional separation of touching grains (distance-transform
// watershed).
//
// Connectivity: grains are 8-connected (pixels sharing an edge or a corner belong to one grain);
// the background is 4-connected. This is the usual dual pair, so every hole in a grain is a closed
// 4-connected background region and outlines never cross.
#include <cstdint>
#include <optional>
#include <vector>

#include "core/expected.hpp"
#include "shape/image.hpp"

namespace grainlab::shape {

/// One byte per pixel, 1 = grain phase, 0 = background.
struct BinaryImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> v;

  BinaryImage() = default;
  BinaryImage(int w, int h) : width(w), height(h), v(static_cast<std::size_t>(w) * h, 0) {}
  std::uint8_t& at(int x, int y) { return v[static_cast<std::size_t>(y) * width + x]; }
  std::uint8_t at(int x, int y) const { return v[static_cast<std::size_t>(y) * width + x]; }
};

/// Labels per pixel: 0 = background, 1..count = grains.
struct LabelImage {
  int width = 0;
  int height = 0;
  int count = 0;
  std::vector<std::int32_t> v;

  std::int32_t at(int x, int y) const { return v[static_cast<std::size_t>(y) * width + x]; }
};

/// Otsu's threshold: the grey level t that maximises the between-class variance of the classes
/// {value <= t} and {value > t}. Fails when the image has a single grey level.
Expected<int> otsu_threshold(const GreyImage& image);

struct BinariseOptions {
  /// Fixed threshold as a fraction of full scale (0..1, the same for 8- and 16-bit images):
  /// a pixel is "bright" when value > threshold * max_value. Empty = Otsu.
  std::optional<double> threshold;
  /// Take the other phase as grains than the automatic choice.
  bool invert = false;
};

struct Binarised {
  BinaryImage grains;          ///< 1 = grain phase
  double threshold_level = 0;  ///< bright = value > threshold_level (grey levels of the input)
  bool otsu = true;            ///< threshold from Otsu (else fixed)
  bool grains_bright = true;   ///< which phase was taken as grains
  double border_bright_fraction = 0;  ///< fraction of border pixels in the bright phase
};

/// Thresholds the image and decides which phase is the grains. Automatic rule: the background
/// surrounds the grains, so the grain phase is the one that covers less of the image border
/// (the outermost row and column of pixels); on an exact tie the phase with fewer pixels is
/// taken. `invert` takes the other phase. Fails on a uniform image (nothing to separate).
Expected<Binarised> binarise(const GreyImage& image, const BinariseOptions& options);

/// Fills holes: background pixels that are not 4-connected to the image border become grain.
void fill_holes(BinaryImage& image);

/// 8-connected component labelling in raster order (labels numbered by their first pixel in
/// row-major order).
LabelImage label_components(const BinaryImage& image);

/// Euclidean distance (pixels) from each grain pixel centre to the nearest background pixel
/// centre (exact, Felzenszwalb & Huttenlocher 2012); 0 on background. Pixels outside the image
/// count as background, so a grain cut by the border gets no extra depth from beyond it.
std::vector<float> distance_transform(const BinaryImage& image);

/// Splits touching grains: a watershed of the distance transform inside each grain, with
/// markers chosen by dynamics (h-maxima): two distance maxima stay separate grains only when the
/// distance falls by at least `min_depth_px` from the lower peak to the saddle (the neck)
/// between them. Two discs of radius R touching over a neck of width w give a depth of
/// R - w/2. Works grain by grain (8-connected components); regions are 8-connected and
/// numbered 1..count, grain after grain.
LabelImage separate_touching(const BinaryImage& grains, double min_depth_px);

struct CleanStats {
  int objects = 0;          ///< components after hole filling (and separation)
  int dropped_small = 0;    ///< below the minimum area
  int dropped_border = 0;   ///< touching the image border (at least min area)
};

/// Removes labels with fewer than `min_area_px` pixels and labels that touch the image border,
/// then renumbers the rest 1..count in raster order. Returns what was removed.
CleanStats drop_small_and_border(LabelImage& labels, double min_area_px);

}  // namespace grainlab::shape
