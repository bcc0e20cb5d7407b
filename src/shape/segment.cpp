#include "shape/segment.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

namespace grainlab::shape {

Expected<int> otsu_threshold(const GreyImage& image) {
  if (image.pixels.empty()) return make_error("empty image: nothing to threshold");
  const int levels = image.max_value + 1;
  std::vector<std::uint64_t> hist(static_cast<std::size_t>(levels), 0);
  for (auto p : image.pixels) ++hist[p];
  const double total = static_cast<double>(image.pixels.size());
  double sum_all = 0;
  int distinct = 0;
  for (int t = 0; t < levels; ++t) {
    sum_all += static_cast<double>(t) * static_cast<double>(hist[t]);
    distinct += hist[t] > 0;
  }
  if (distinct < 2)
    return make_error("the image is uniform (every pixel has grey level {}): no grains to find",
                      image.pixels.front());
  double w0 = 0, sum0 = 0, best = -1;
  int best_t = 0;
  for (int t = 0; t < levels - 1; ++t) {
    w0 += static_cast<double>(hist[t]);
    sum0 += static_cast<double>(t) * static_cast<double>(hist[t]);
    const double w1 = total - w0;
    if (w0 <= 0 || w1 <= 0) continue;
    const double m0 = sum0 / w0, m1 = (sum_all - sum0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      best_t = t;
    }
  }
  return best_t;
}

Expected<Binarised> binarise(const GreyImage& image, const BinariseOptions& options) {
  if (image.width <= 0 || image.height <= 0) return make_error("empty image (zero size)");
  Binarised out;
  if (options.threshold) {
    const double t = *options.threshold;
    if (!(t >= 0.0 && t <= 1.0))
      return make_error("threshold {} is outside 0..1 (a fraction of full scale)", t);
    out.threshold_level = t * image.max_value;
    out.otsu = false;
  } else {
    auto t = otsu_threshold(image);
    if (!t) return t.error();
    out.threshold_level = *t + 0.5;  // bright = value > t
    out.otsu = true;
  }
  const double level = out.threshold_level;
  const int w = image.width, h = image.height;
  BinaryImage bright(w, h);
  std::size_t n_bright = 0;
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    bright.v[i] = image.pixels[i] > level;
    n_bright += bright.v[i];
  }
  if (n_bright == 0 || n_bright == image.pixels.size())
    return make_error("every pixel is on one side of the threshold {:.6g}: no grains to find", level);
  std::size_t border = 0, border_bright = 0;
  auto count = [&](int x, int y) {
    ++border;
    border_bright += bright.at(x, y);
  };
  for (int x = 0; x < w; ++x) {
    count(x, 0);
    if (h > 1) count(x, h - 1);
  }
  for (int y = 1; y + 1 < h; ++y) {
    count(0, y);
    if (w > 1) count(w - 1, y);
  }
  out.border_bright_fraction = static_cast<double>(border_bright) / static_cast<double>(border);
  if (2 * border_bright < border)
    out.grains_bright = true;
  else if (2 * border_bright > border)
    out.grains_bright = false;
  else
    out.grains_bright = 2 * n_bright <= image.pixels.size();
  if (options.invert) out.grains_bright = !out.grains_bright;
  if (!out.grains_bright)
    for (auto& b : bright.v) b = !b;
  out.grains = std::move(bright);
  return out;
}

void fill_holes(BinaryImage& image) {
  const int w = image.width, h = image.height;
  // 0 = unvisited background, 1 = grain, 2 = background reached from the border
  std::vector<std::int32_t> stack;
  auto seed = [&](int x, int y) {
    auto& p = image.at(x, y);
    if (p == 0) {
      p = 2;
      stack.push_back(y * w + x);
    }
  };
  for (int x = 0; x < w; ++x) {
    seed(x, 0);
    seed(x, h - 1);
  }
  for (int y = 0; y < h; ++y) {
    seed(0, y);
    seed(w - 1, y);
  }
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const int x = i % w, y = i / w;
    if (x > 0) seed(x - 1, y);
    if (x + 1 < w) seed(x + 1, y);
    if (y > 0) seed(x, y - 1);
    if (y + 1 < h) seed(x, y + 1);
  }
  for (auto& p : image.v) p = p != 2;  // holes (still 0) and grains become 1
}

namespace {
std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];
    a = parent[a];
  }
  return a;
}
}  // namespace

LabelImage label_components(const BinaryImage& image) {
  const int w = image.width, h = image.height;
  LabelImage out;
  out.width = w;
  out.height = h;
  out.v.assign(image.v.size(), 0);
  std::vector<std::int32_t> parent{0};
  auto unite = [&](std::int32_t a, std::int32_t b) {
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a == b) return a;
    if (a < b) std::swap(a, b);
    parent[a] = b;  // the smaller (earlier) label is the root
    return b;
  };
  for (int y = 0; y < h; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      if (!image.v[row + x]) continue;
      std::int32_t lab = 0;
      auto look = [&](int nx, int ny) {
        if (nx < 0 || nx >= w || ny < 0) return;
        const std::int32_t n = out.v[static_cast<std::size_t>(ny) * w + nx];
        if (n) lab = lab ? unite(lab, n) : n;
      };
      look(x - 1, y);
      look(x - 1, y - 1);
      look(x, y - 1);
      look(x + 1, y - 1);
      if (!lab) {
        lab = static_cast<std::int32_t>(parent.size());
        parent.push_back(lab);
      }
      out.v[row + x] = lab;
    }
  }
  // Resolve and number in raster order of first pixel (roots are the smallest provisional label,
  // and provisional labels are created in raster order).
  std::vector<std::int32_t> final_id(parent.size(), 0);
  int next = 0;
  for (std::size_t l = 1; l < parent.size(); ++l) {
    const auto r = find_root(parent, static_cast<std::int32_t>(l));
    if (r == static_cast<std::int32_t>(l)) final_id[l] = ++next;
  }
  for (std::size_t l = 1; l < parent.size(); ++l) final_id[l] = final_id[find_root(parent, static_cast<std::int32_t>(l))];
  for (auto& p : out.v) p = final_id[p];
  out.count = next;
  return out;
}

namespace {
// 1-D squared distance transform of sampled function f (Felzenszwalb & Huttenlocher).
void edt_1d(const double* f, double* d, int n, std::vector<int>& v, std::vector<double>& z) {
  v.resize(n);
  z.resize(n + 1);
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  auto meet = [&](int q, int p) { return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p)); };
  for (int q = 1; q < n; ++q) {
    double s = meet(q, v[k]);
    while (s <= z[k]) {
      --k;
      s = meet(q, v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}
}  // namespace

std::vector<float> distance_transform(const BinaryImage& image) {
  const int w = image.width, h = image.height;
  // Pad by one background pixel all round: outside the image is background.
  const int W = w + 2, H = h + 2;
  const double inf = 1e20;
  std::vector<double> g(static_cast<std::size_t>(W) * H, 0.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (image.at(x, y)) g[static_cast<std::size_t>(y + 1) * W + x + 1] = inf;
  std::vector<int> v;
  std::vector<double> z, f(std::max(W, H)), d(std::max(W, H));
  for (int x = 0; x < W; ++x) {  // columns
    for (int y = 0; y < H; ++y) f[y] = g[static_cast<std::size_t>(y) * W + x];
    edt_1d(f.data(), d.data(), H, v, z);
    for (int y = 0; y < H; ++y) g[static_cast<std::size_t>(y) * W + x] = d[y];
  }
  std::vector<float> out(static_cast<std::size_t>(w) * h, 0.0f);
  for (int y = 1; y <= h; ++y) {  // rows
    double* row = &g[static_cast<std::size_t>(y) * W];
    edt_1d(row, d.data(), W, v, z);
    for (int x = 1; x <= w; ++x)
      out[static_cast<std::size_t>(y - 1) * w + x - 1] = static_cast<float>(std::sqrt(d[x]));
  }
  return out;
}

namespace {

// Watershed of one grain's distance transform, flooded from the highest distance down with
// union-find; regions merge unless both are at least min_depth deep. Writes region ids
// (first_id, first_id+1, ...) into `out` at the grain's pixels; returns the number of regions.
int flood_one(const BinaryImage& grain, double min_depth_px, int first_id, LabelImage& out, int ox, int oy) {
  const int w = grain.width, h = grain.height;
  const auto dist = distance_transform(grain);
  // Highest distance first; ties in raster order so that the result is deterministic. Squared
  // Euclidean distances between pixel centres are integers, so a counting sort does it in O(n).
  std::vector<std::int32_t> key(grain.v.size(), -1);
  std::int32_t kmax = 0;
  for (std::size_t i = 0; i < grain.v.size(); ++i)
    if (grain.v[i]) {
      key[i] = static_cast<std::int32_t>(std::lround(double(dist[i]) * dist[i]));
      kmax = std::max(kmax, key[i]);
    }
  std::vector<std::int32_t> start(static_cast<std::size_t>(kmax) + 2, 0);
  for (auto k : key)
    if (k >= 0) ++start[kmax - k + 1];
  for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  std::vector<std::int32_t> order(static_cast<std::size_t>(start.back()));
  for (std::size_t i = 0; i < key.size(); ++i)
    if (key[i] >= 0) order[start[kmax - key[i]]++] = static_cast<std::int32_t>(i);

  std::vector<std::int32_t> parent(grain.v.size(), -1);  // -1 = not yet flooded
  std::vector<float> peak(grain.v.size(), 0.0f);         // valid at roots
  static constexpr int dx[8] = {-1, 0, 1, -1, 1, -1, 0, 1}, dy[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
  std::array<std::int32_t, 8> roots{};
  for (const std::int32_t p : order) {
    const int x = p % w, y = p / w;
    const float level = dist[p];
    int nroots = 0;
    std::int32_t best = -1;  // the flooded neighbour that lies highest (steepest ascent)
    float best_d = -1;
    for (int k = 0; k < 8; ++k) {
      const int nx = x + dx[k], ny = y + dy[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      const std::int32_t q = ny * w + nx;
      if (parent[q] < 0) continue;
      if (dist[q] > best_d) {
        best_d = dist[q];
        best = q;
      }
      const std::int32_t r = find_root(parent, q);
      bool seen = false;
      for (int j = 0; j < nroots; ++j) seen |= roots[j] == r;
      if (!seen) roots[nroots++] = r;
    }
    if (nroots == 0) {  // a new regional maximum
      parent[p] = p;
      peak[p] = level;
      continue;
    }
    // The region with the highest peak absorbs the shallow ones (depth below min_depth_px).
    int top = 0;
    for (int k = 1; k < nroots; ++k)
      if (peak[roots[k]] > peak[roots[top]] || (peak[roots[k]] == peak[roots[top]] && roots[k] < roots[top])) top = k;
    const std::int32_t main = roots[top];
    for (int k = 0; k < nroots; ++k)
      if (k != top && peak[roots[k]] - level < min_depth_px) parent[roots[k]] = main;
    parent[p] = find_root(parent, best);
  }
  std::vector<std::int32_t> id(grain.v.size(), 0);
  int next = 0;
  for (std::size_t i = 0; i < grain.v.size(); ++i) {
    if (parent[i] < 0) continue;
    const auto r = find_root(parent, static_cast<std::int32_t>(i));
    if (!id[r]) id[r] = first_id + next++;
    const int x = static_cast<int>(i % w) + ox, y = static_cast<int>(i / w) + oy;
    out.v[static_cast<std::size_t>(y) * out.width + x] = id[r];
  }
  return next;
}

}  // namespace

LabelImage separate_touching(const BinaryImage& grains, double min_depth_px) {
  // Grain by grain (8-connected components), each in its own bounding box: the distance
  // transform and the flooding then stay in cache, and other grains count as background.
  const LabelImage comp = label_components(grains);
  const int w = grains.width, h = grains.height;
  struct Box {
    int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  };
  std::vector<Box> box(static_cast<std::size_t>(comp.count) + 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto l = comp.at(x, y);
      if (!l) continue;
      auto& b = box[l];
      b.x0 = std::min(b.x0, x);
      b.x1 = std::max(b.x1, x);
      b.y0 = std::min(b.y0, y);
      b.y1 = std::max(b.y1, y);
    }
  LabelImage out;
  out.width = w;
  out.height = h;
  out.v.assign(grains.v.size(), 0);
  int next = 1;
  for (int l = 1; l <= comp.count; ++l) {
    const auto& b = box[l];
    BinaryImage local(b.x1 - b.x0 + 1, b.y1 - b.y0 + 1);
    for (int y = b.y0; y <= b.y1; ++y)
      for (int x = b.x0; x <= b.x1; ++x) local.at(x - b.x0, y - b.y0) = comp.at(x, y) == l;
    next += flood_one(local, min_depth_px, next, out, b.x0, b.y0);
  }
  out.count = next - 1;
  return out;
}

CleanStats drop_small_and_border(LabelImage& labels, double min_area_px) {
  const int w = labels.width, h = labels.height;
  std::vector<std::int64_t> area(static_cast<std::size_t>(labels.count) + 1, 0);
  std::vector<std::uint8_t> border(static_cast<std::size_t>(labels.count) + 1, 0);
  for (auto l : labels.v) ++area[l];
  for (int x = 0; x < w; ++x) {
    border[labels.at(x, 0)] = 1;
    border[labels.at(x, h - 1)] = 1;
  }
  for (int y = 0; y < h; ++y) {
    border[labels.at(0, y)] = 1;
    border[labels.at(w - 1, y)] = 1;
  }
  CleanStats s;
  s.objects = labels.count;
  std::vector<std::int32_t> remap(static_cast<std::size_t>(labels.count) + 1, 0);
  int next = 0;
  for (int l = 1; l <= labels.count; ++l) {
    if (static_cast<double>(area[l]) < min_area_px) {
      ++s.dropped_small;
      remap[l] = 0;
    } else if (border[l]) {
      ++s.dropped_border;
      remap[l] = 0;
    } else {
      remap[l] = -1;  // kept; numbered below in raster order
    }
  }
  for (auto& p : labels.v) {
    if (!p) continue;
    if (remap[p] == -1) remap[p] = ++next;
    p = remap[p];
  }
  labels.count = next;
  return s;
}

}  // namespace grainlab::shape
