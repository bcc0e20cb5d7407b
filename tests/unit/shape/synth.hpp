#pragma once
// Synthetic grain images for the shape tests: rectangles and ellipses drawn with 4x4
// supersampling (grey = area coverage), so that edges look like a real (focused) photograph.
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "shape/image.hpp"

namespace grainlab::shape::test {

struct SynthGrain {
  bool ellipse = false;
  double cx = 0, cy = 0;   ///< centre [px], image coordinates (y down)
  double major = 0;        ///< L_M [px] (full side or full axis)
  double minor = 0;        ///< L_m [px]
  double angle = 0;        ///< long axis, radians, counter-clockwise on screen from +x
  bool hole = false;       ///< punch an elliptical hole of a third of the size in the middle
};

inline bool synth_inside(const SynthGrain& g, double x, double y) {
  const double dx = x - g.cx, dy = -(y - g.cy);  // y up for the angle convention
  const double c = std::cos(g.angle), s = std::sin(g.angle);
  const double u = dx * c + dy * s, v = -dx * s + dy * c;
  const double a = 0.5 * g.major, b = 0.5 * g.minor;
  bool in = g.ellipse ? (u * u) / (a * a) + (v * v) / (b * b) <= 1.0 : std::abs(u) <= a && std::abs(v) <= b;
  if (in && g.hole) {
    const double ha = a / 3, hb = b / 3;
    if ((u * u) / (ha * ha) + (v * v) / (hb * hb) <= 1.0) in = false;
  }
  return in;
}

/// Renders grains (bright on a dark background unless `dark_grains`) into a w x h image.
inline GreyImage render(int w, int h, const std::vector<SynthGrain>& grains, int depth = 8,
                        bool dark_grains = false) {
  GreyImage img(w, h, depth);
  const double lo = 0.15 * img.max_value, hi = 0.85 * img.max_value;
  std::vector<float> cover(static_cast<std::size_t>(w) * h, 0.0f);
  constexpr int ss = 4;
  for (const auto& g : grains) {
    const double r = 0.5 * g.major + 2;
    const int x0 = std::max(0, int(std::floor(g.cx - r))), x1 = std::min(w - 1, int(std::ceil(g.cx + r)));
    const int y0 = std::max(0, int(std::floor(g.cy - r))), y1 = std::min(h - 1, int(std::ceil(g.cy + r)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        int n = 0;
        for (int j = 0; j < ss; ++j)
          for (int i = 0; i < ss; ++i)
            n += synth_inside(g, x - 0.5 + (i + 0.5) / ss, y - 0.5 + (j + 0.5) / ss);
        auto& c = cover[static_cast<std::size_t>(y) * w + x];
        c = std::min(1.0f, c + float(n) / (ss * ss));
      }
  }
  for (std::size_t i = 0; i < cover.size(); ++i) {
    const double f = dark_grains ? 1.0 - cover[i] : cover[i];
    img.pixels[i] = static_cast<std::uint16_t>(std::lround(lo + f * (hi - lo)));
  }
  return img;
}

/// Grains on a regular grid of cells (one per cell, random angle and sub-pixel position), far
/// enough apart never to touch.
inline std::vector<SynthGrain> grid_of_grains(int cols, int rows, double cell, double major, double minor,
                                              bool ellipse, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<SynthGrain> out;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      SynthGrain g;
      g.ellipse = ellipse;
      g.major = major;
      g.minor = minor;
      g.angle = U(rng) * 3.141592653589793;
      g.cx = (c + 0.5) * cell + U(rng) - 0.5;
      g.cy = (r + 0.5) * cell + U(rng) - 0.5;
      out.push_back(g);
    }
  return out;
}


}  // namespace grainlab::shape::test
