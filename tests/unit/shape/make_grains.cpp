// shape_make_grains: writes a synthetic grain photograph for trying `grainlab shape` and for its
// timing (docs/shape.md): N rectangles and ellipses with L_m and beta drawn at random, one per
// cell of a grid (never touching), at random angles.
//   shape_make_grains OUT.png|OUT.jpg WIDTH HEIGHT N [SEED] [--16bit] [--dark] [--touching]
// --touching adds, in every tenth cell, a second disc overlapping the first (for --separate).
#include <cstdio>
#include <cstring>
#include <string>

#include "synth.hpp"

using namespace grainlab::shape;
using namespace grainlab::shape::test;

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s OUT.png|OUT.jpg WIDTH HEIGHT N [SEED] [--16bit] [--dark] [--touching]\n", argv[0]);
    return 2;
  }
  const std::string out = argv[1];
  const int w = std::atoi(argv[2]), h = std::atoi(argv[3]), n = std::atoi(argv[4]);
  unsigned seed = 1;
  bool depth16 = false, dark = false, touching = false;
  for (int i = 5; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--16bit")) depth16 = true;
    else if (!std::strcmp(argv[i], "--dark")) dark = true;
    else if (!std::strcmp(argv[i], "--touching")) touching = true;
    else seed = static_cast<unsigned>(std::atoi(argv[i]));
  }
  if (w <= 0 || h <= 0 || n <= 0) return 2;
  // Square cells, as many as needed for n grains.
  double cell = std::sqrt(double(w) * h / n);
  int cols = int(w / cell), rows = int(h / cell);
  while (cols * rows < n) {
    cell *= 0.99;
    cols = int(w / cell);
    rows = int(h / cell);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<SynthGrain> grains;
  for (int k = 0; k < n; ++k) {
    const int c = k % cols, r = k / cols;
    SynthGrain g;
    g.ellipse = U(rng) < 0.5;
    g.angle = U(rng) * 3.141592653589793;
    const double beta = 1.0 + 0.8 * U(rng) * U(rng);  // mostly 1.0-1.4, like Hostun sand
    g.major = (cell - 6) * (0.35 + 0.65 * U(rng));
    g.minor = g.major / beta;
    if (!g.ellipse) {  // the rectangle's diagonal must fit in the cell
      const double diag = std::hypot(g.major, g.minor);
      if (diag > cell - 6) {
        g.major *= (cell - 6) / diag;
        g.minor *= (cell - 6) / diag;
      }
    }
    g.cx = (c + 0.5) * cell + U(rng) - 0.5;
    g.cy = (r + 0.5) * cell + U(rng) - 0.5;
    if (touching && k % 10 == 0) {
      g.ellipse = true;
      g.major = g.minor = 0.3 * cell;
      g.angle = 0;
      SynthGrain d = g;
      g.cx -= 0.135 * cell;
      d.cx += 0.135 * cell;
      grains.push_back(d);
    }
    grains.push_back(g);
  }
  auto img = render(w, h, grains, depth16 ? 16 : 8, dark);
  const bool jpeg = out.size() > 4 && (out.ends_with(".jpg") || out.ends_with(".jpeg"));
  auto r = jpeg ? write_jpeg(img, out, 92) : write_png(img, out);
  if (!r) {
    std::fprintf(stderr, "%s\n", r.error().message.c_str());
    return 1;
  }
  std::fprintf(stderr, "%s: %dx%d, %zu grains, cell %.1f px\n", out.c_str(), w, h, grains.size(), cell);
  return 0;
}
