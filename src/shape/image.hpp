#pragma once
// Raster images for grain-shape analysis: reading PNG and JPEG (any bit depth, grey or colour,
// converted to grey) and writing PNG (grey 8/16-bit, RGB 8-bit) and JPEG (grey or RGB, 8-bit).
//
// Coordinates: pixel (x, y) has its centre at (x, y), x to the right, y downwards (image rows),
// origin at the centre of the top-left pixel; the pixel covers [x-0.5, x+0.5] x [y-0.5, y+0.5].
#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/expected.hpp"

namespace grainlab::shape {

/// A grey-level image. Values are in [0, max_value]: max_value is 255 for 8-bit input and
/// 65535 for 16-bit input (lower bit depths are scaled up to 8 bits by the reader).
struct GreyImage {
  int width = 0;
  int height = 0;
  int bit_depth = 8;          ///< 8 or 16
  int max_value = 255;        ///< 255 or 65535
  std::vector<std::uint16_t> pixels;  ///< row-major, size width*height

  GreyImage() = default;
  GreyImage(int w, int h, int depth = 8)
      : width(w), height(h), bit_depth(depth), max_value(depth == 16 ? 65535 : 255),
        pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0) {}
  std::uint16_t& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  std::uint16_t at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

/// An 8-bit RGB image (row-major, 3 bytes per pixel), used for overlays and colour test input.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  RgbImage() = default;
  RgbImage(int w, int h)
      : width(w), height(h), rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3, 0) {}
  std::uint8_t* at(int x, int y) { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
  const std::uint8_t* at(int x, int y) const {
    return &rgb[(static_cast<std::size_t>(y) * width + x) * 3];
  }
};

/// The largest image read_image() accepts, in pixels (width × height): 100 Mpixel. The header's
/// dimensions are checked before any pixel memory is allocated, so a file that claims huge
/// dimensions (20000 × 20000 in a few hundred bytes) is refused at once. Within the bound the
/// reader needs at most 2 bytes per pixel for the image (200 MB) plus, while decoding an
/// interlaced PNG, up to 6 bytes per pixel for the decoded rows (600 MB): under 1 GiB in all.
/// docs/shape.md, "Memory".
inline constexpr std::uint64_t max_image_pixels = 100'000'000;

/// Reads a PNG or JPEG file (recognised by its signature, not its name). Colour is converted to
/// grey with the Rec. 601 luma weights (0.299 R + 0.587 G + 0.114 B); alpha is ignored; palette
/// and 1/2/4-bit images are expanded to 8 bits; 16-bit PNG stays 16-bit. Errors name the file and
/// say what was expected (missing, empty, not PNG/JPEG, truncated or corrupt data, zero size, more
/// than max_image_pixels: the message gives the dimensions and the bound).
Expected<GreyImage> read_image(const std::filesystem::path& path);

/// Writes a grey PNG of the image's bit depth (8 or 16).
Expected<void> write_png(const GreyImage& image, const std::filesystem::path& path);
/// Writes an 8-bit RGB PNG.
Expected<void> write_png(const RgbImage& image, const std::filesystem::path& path);
/// Writes an 8-bit grey JPEG (a 16-bit image is scaled to 8 bits); quality 1..100.
Expected<void> write_jpeg(const GreyImage& image, const std::filesystem::path& path, int quality = 95);
/// Writes an 8-bit colour JPEG; quality 1..100.
Expected<void> write_jpeg(const RgbImage& image, const std::filesystem::path& path, int quality = 95);

}  // namespace grainlab::shape
