// Grading curves: interpolation, characteristic sizes, parametric families, sieve CSV, sets.
#include "grading/grading.hpp"

#include "core/text.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include <fmt/core.h>

namespace grainlab::grading {
namespace {

constexpr double kPassTol = 1e-9;

// P on a polyline (d increasing, p non-decreasing), linear in ln d, clamped to [p0, pn].
double interp_passing(const std::vector<double>& d, const std::vector<double>& p, double x) {
  if (!(x > d.front())) return p.front();
  if (x >= d.back()) return p.back();
  const auto it = std::upper_bound(d.begin(), d.end(), x);
  const std::size_t i = static_cast<std::size_t>(it - d.begin());  // d[i-1] <= x < d[i]
  const double t = std::log(x / d[i - 1]) / std::log(d[i] / d[i - 1]);
  return p[i - 1] + t * (p[i] - p[i - 1]);
}

// Smallest d with P(d) = f on the polyline, linear in ln d, clamped to the ends.
double interp_diameter(const std::vector<double>& d, const std::vector<double>& p, double f) {
  if (f <= p.front()) return d.front();
  if (f >= p.back()) {
    // The first point that reaches the top value.
    const auto it = std::lower_bound(p.begin(), p.end(), p.back());
    return d[static_cast<std::size_t>(it - p.begin())];
  }
  const auto it = std::lower_bound(p.begin(), p.end(), f);  // first p[i] >= f, i >= 1
  const std::size_t i = static_cast<std::size_t>(it - p.begin());
  const double t = (f - p[i - 1]) / (p[i] - p[i - 1]);
  return std::exp(std::log(d[i - 1]) + t * std::log(d[i] / d[i - 1]));
}

Characteristics characteristics_of(const std::vector<double>& d, const std::vector<double>& p) {
  Characteristics c;
  c.d10 = interp_diameter(d, p, 0.10);
  c.d30 = interp_diameter(d, p, 0.30);
  c.d50 = interp_diameter(d, p, 0.50);
  c.d60 = interp_diameter(d, p, 0.60);
  c.cu = c.d60 / c.d10;
  c.cc = c.d30 * c.d30 / (c.d10 * c.d60);
  c.d_min = d.front();
  c.d_max = d.back();
  return c;
}

std::string lower(std::string_view s) {
  std::string o(s);
  for (auto& ch : o) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return o;
}

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string printable(std::string_view s, std::size_t max_bytes = 60) { return grainlab::printable(s, max_bytes); }

// The first byte that makes the text binary: a control byte other than tab, LF and CR.
std::optional<std::size_t> find_binary(std::string_view text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F) return i;
  }
  return std::nullopt;
}

bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(v);
}

}  // namespace

// ---- GradingCurve -------------------------------------------------------------------------

Expected<GradingCurve> GradingCurve::from_points(std::vector<double> d, std::vector<double> p,
                                                 std::string description) {
  if (d.size() != p.size())
    return make_error("grading curve: {} sizes but {} passing values", d.size(), p.size());
  if (d.size() < 2) return make_error("grading curve: needs at least 2 points, got {}", d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!std::isfinite(d[i]) || !(d[i] > 0.0))
      return make_error("grading curve: point {}: size must be > 0, got {}", i, d[i]);
    if (!std::isfinite(p[i]) || p[i] < -kPassTol || p[i] > 1.0 + kPassTol)
      return make_error("grading curve: point {}: fraction passing must be in [0, 1], got {}", i, p[i]);
  }
  if (d.front() > d.back()) {
    std::reverse(d.begin(), d.end());
    std::reverse(p.begin(), p.end());
  }
  for (std::size_t i = 1; i < d.size(); ++i) {
    if (!(d[i] > d[i - 1]))
      return make_error("grading curve: point {}: sizes must be strictly monotonic ({} after {})", i,
                        d[i], d[i - 1]);
    if (p[i] < p[i - 1] - kPassTol)
      return make_error("grading curve: point {}: fraction passing decreases with size ({} at d = {} "
                        "after {} at d = {})",
                        i, p[i], d[i], p[i - 1], d[i - 1]);
  }
  if (std::abs(p.front()) > kPassTol)
    return make_error("grading curve: does not reach 0 passing at its finest size (P({}) = {}); "
                      "add the size at which nothing passes",
                      d.front(), p.front());
  if (std::abs(p.back() - 1.0) > kPassTol)
    return make_error("grading curve: does not reach 100 % passing at its coarsest size (P({}) = {}); "
                      "add the size at which everything passes",
                      d.back(), p.back());
  for (auto& v : p) v = std::clamp(v, 0.0, 1.0);
  for (std::size_t i = 1; i < p.size(); ++i) p[i] = std::max(p[i], p[i - 1]);
  p.front() = 0.0;
  p.back() = 1.0;
  GradingCurve c;
  c.d_ = std::move(d);
  c.p_ = std::move(p);
  c.description_ = std::move(description);
  return c;
}

double GradingCurve::passing_at(double d) const { return interp_passing(d_, p_, d); }

double GradingCurve::diameter_at(double f) const { return interp_diameter(d_, p_, f); }

Characteristics GradingCurve::characteristics() const { return characteristics_of(d_, p_); }

GradingCurve GradingCurve::with_points_at(const std::vector<double>& sizes) const {
  std::vector<std::pair<double, double>> pts;
  for (std::size_t i = 0; i < d_.size(); ++i) pts.emplace_back(d_[i], p_[i]);
  for (double s : sizes)
    if (s > d_.front() * (1 + 1e-9) && s < d_.back() * (1 - 1e-9)) pts.emplace_back(s, passing_at(s));
  std::sort(pts.begin(), pts.end());
  GradingCurve c;
  for (const auto& [d, p] : pts) {
    if (!c.d_.empty() && !(d > c.d_.back() * (1 + 1e-9))) continue;  // an existing node
    c.d_.push_back(d);
    c.p_.push_back(p);
  }
  c.description_ = description_;
  return c;
}

// ---- Normal distribution ------------------------------------------------------------------

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

double normal_quantile(double p) {
  if (!(p > 0.0)) return -std::numeric_limits<double>::infinity();
  if (!(p < 1.0)) return std::numeric_limits<double>::infinity();
  // Acklam's rational approximation, then two Halley steps on erfc.
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double plow = 0.02425;
  double x;
  if (p < plow) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - plow) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  for (int it = 0; it < 2; ++it) {
    const double e = normal_cdf(x) - p;
    const double u = e * std::sqrt(2 * M_PI) * std::exp(x * x / 2);
    x = x - u / (1 + x * u / 2);
  }
  return x;
}

// ---- Families -----------------------------------------------------------------------------

Expected<Family> parse_family(std::string_view name) {
  const std::string n = lower(name);
  if (n == "log-linear" || n == "loglinear" || n == "log_linear") return Family::LogLinear;
  if (n == "lognormal" || n == "log-normal" || n == "log_normal") return Family::Lognormal;
  return make_error("unknown grading family '{}': expected 'log-linear' or 'lognormal'", name);
}

std::string_view family_name(Family f) { return f == Family::LogLinear ? "log-linear" : "lognormal"; }

Expected<void> FamilyDef::validate() const {
  if (!std::isfinite(d50_m) || !(d50_m > 0)) return make_error("d50 must be > 0, got {} m", d50_m);
  if (!std::isfinite(cu) || !(cu >= 1.0)) return make_error("Cu must be >= 1, got {}", cu);
  if (points < 11 || points > 100000) return make_error("points must be in [11, 100000], got {}", points);
  if (family == Family::LogLinear && (d_min_m || d_max_m))
    return make_error("truncation sizes apply to the lognormal family only: the log-linear family "
                      "is bounded by d50/Cu and d50*Cu");
  if (d_min_m && (!std::isfinite(*d_min_m) || !(*d_min_m > 0) || !(*d_min_m < d50_m)))
    return make_error("truncation d_min must be in (0, d50), got {} m", *d_min_m);
  if (d_max_m && (!std::isfinite(*d_max_m) || !(*d_max_m > d50_m)))
    return make_error("truncation d_max must be > d50, got {} m", *d_max_m);
  return {};
}

namespace {

struct LognormalFit {
  double mu = 0, sigma = 0, zl = -3, zh = 3;
};

// Quantile z of the normal truncated to [zl, zh] at renormalised fraction x.
double trunc_z(double zl, double zh, double x) {
  const double a = normal_cdf(zl), b = normal_cdf(zh);
  return normal_quantile(a + x * (b - a));
}

Expected<LognormalFit> fit_lognormal(const FamilyDef& def) {
  constexpr double kTail = 3.0;
  const double ld50 = std::log(def.d50_m), lcu = std::log(def.cu);
  LognormalFit f;
  f.mu = ld50;
  if (def.cu == 1.0) return make_error("the lognormal family needs Cu > 1 (Cu = 1 is monodisperse)");
  if (!def.d_min_m && !def.d_max_m) {
    // Symmetric truncation at ±3σ: the quantiles in z do not depend on σ.
    f.zl = -kTail;
    f.zh = kTail;
    f.sigma = lcu / (trunc_z(f.zl, f.zh, 0.6) - trunc_z(f.zl, f.zh, 0.1));
    f.mu = ld50 - f.sigma * trunc_z(f.zl, f.zh, 0.5);
    return f;
  }
  if (def.d_min_m && def.d_max_m) {
    // With both ends fixed the widest curve (σ → ∞) is log-uniform: Cu_max = sqrt(dmax/dmin).
    const double cu_max = std::sqrt(*def.d_max_m / *def.d_min_m);
    if (def.cu >= cu_max * (1 - 1e-6))
      return make_error("lognormal truncated to [{} m, {} m] cannot reach Cu = {} (at most {:.4g})",
                        *def.d_min_m, *def.d_max_m, def.cu, cu_max);
  }
  // Fixed point on (μ, σ): σ from the Cu condition, μ from the d50 condition, each with the
  // truncation bounds of the current iterate.
  f.sigma = lcu / (normal_quantile(0.6) - normal_quantile(0.1));
  for (int it = 0; it < 2000; ++it) {
    f.zl = def.d_min_m ? std::max(-kTail, (std::log(*def.d_min_m) - f.mu) / f.sigma) : -kTail;
    f.zh = def.d_max_m ? std::min(kTail, (std::log(*def.d_max_m) - f.mu) / f.sigma) : kTail;
    if (!(f.zh > f.zl)) break;
    const double s_new = lcu / (trunc_z(f.zl, f.zh, 0.6) - trunc_z(f.zl, f.zh, 0.1));
    const double m_new = ld50 - s_new * trunc_z(f.zl, f.zh, 0.5);
    const double change = std::abs(s_new - f.sigma) + std::abs(m_new - f.mu);
    // Damped update: the plain iteration can oscillate near the Cu limit.
    f.sigma = 0.5 * (f.sigma + s_new);
    f.mu = 0.5 * (f.mu + m_new);
    if (change < 1e-13) {
      f.zl = def.d_min_m ? std::max(-kTail, (std::log(*def.d_min_m) - f.mu) / f.sigma) : -kTail;
      f.zh = def.d_max_m ? std::min(kTail, (std::log(*def.d_max_m) - f.mu) / f.sigma) : kTail;
      return f;
    }
  }
  return make_error("lognormal: no parameters found for d50 = {} m, Cu = {} with the truncation "
                    "given (try wider truncation sizes)",
                    def.d50_m, def.cu);
}

}  // namespace

Expected<GradingCurve> make_grading(const FamilyDef& def) {
  if (auto v = def.validate(); !v) return v.error();
  const std::string desc = fmt::format("{} d50 = {:.4g} mm, Cu = {:.4g}", family_name(def.family),
                                       def.d50_m * 1e3, def.cu);
  if (def.family == Family::LogLinear) {
    if (def.cu == 1.0) {
      // Monodisperse limit: a vanishing log-width around d50.
      const double w = 1e-9;
      return GradingCurve::from_points({def.d50_m * (1 - w), def.d50_m * (1 + w)}, {0.0, 1.0}, desc);
    }
    // P = ln(d/dmin)/ln(dmax/dmin): d60/d10 = (dmax/dmin)^0.5 = Cu, d50 = sqrt(dmin·dmax).
    return GradingCurve::from_points({def.d50_m / def.cu, def.d50_m * def.cu}, {0.0, 1.0}, desc);
  }
  auto fit = fit_lognormal(def);
  if (!fit) return fit.error();
  const auto& F = *fit;
  std::vector<double> zs;
  for (int i = 0; i < def.points; ++i)
    zs.push_back(F.zl + (F.zh - F.zl) * static_cast<double>(i) / (def.points - 1));
  for (double x : {0.1, 0.3, 0.5, 0.6}) zs.push_back(trunc_z(F.zl, F.zh, x));
  std::sort(zs.begin(), zs.end());
  const double a = normal_cdf(F.zl), b = normal_cdf(F.zh);
  std::vector<double> d, p;
  for (double z : zs) {
    const double dd = std::exp(F.mu + F.sigma * z);
    if (!d.empty() && !(dd > d.back() * (1 + 1e-12))) continue;  // merged node
    d.push_back(dd);
    p.push_back(std::clamp((normal_cdf(z) - a) / (b - a), 0.0, 1.0));
  }
  p.front() = 0.0;
  p.back() = 1.0;
  // The exact d_x nodes: set their P exactly (normal_cdf∘quantile round trip is ~1e-16 off).
  for (double x : {0.1, 0.3, 0.5, 0.6}) {
    const double dx = std::exp(F.mu + F.sigma * trunc_z(F.zl, F.zh, x));
    auto it = std::min_element(d.begin(), d.end(), [&](double u, double v) {
      return std::abs(std::log(u / dx)) < std::abs(std::log(v / dx));
    });
    p[static_cast<std::size_t>(it - d.begin())] = x;
  }
  auto curve = GradingCurve::from_points(std::move(d), std::move(p),
                                         desc + fmt::format(" (sigma_ln = {:.4g}, z in [{:.3g}, {:.3g}])",
                                                            F.sigma, F.zl, F.zh));
  return curve;
}

// ---- CSV ----------------------------------------------------------------------------------

Expected<GradingCurve> parse_sieve_csv(std::string_view text, std::string_view src) {
  std::vector<double> d, p;
  int size_col = -1, pass_col = -1;
  double size_scale = 0.0, pass_scale = 0.0;
  std::string size_name, pass_name;
  std::vector<std::size_t> lines;
  std::size_t line_no = 0, pos = 0;
  bool header_done = false;
  constexpr const char* kExpected =
      "expected a text CSV sieve table (a header such as size_mm,percent_passing, "
      "then one row per sieve)";
  if (text.substr(0, 2) == "\xFF\xFE" || text.substr(0, 2) == "\xFE\xFF")
    return make_error("{}: UTF-16 text (byte-order mark at byte 1): {}, in UTF-8 or ASCII; save the file as UTF-8", src,
                      kExpected);
  if (auto b = find_binary(text))
    return make_error("{}: binary data at byte {} (0x{:02X}): {}", src, *b + 1, static_cast<unsigned char>(text[*b]),
                      kExpected);
  if (text.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;  // UTF-8 BOM
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view raw = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    const auto fields = split_csv_line(line);
    if (!header_done) {
      for (std::size_t c = 0; c < fields.size(); ++c) {
        std::string name = lower(fields[c]);
        if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
        const auto us = name.rfind('_');
        if (us == std::string::npos) continue;
        const std::string stem = name.substr(0, us), unit = name.substr(us + 1);
        const bool size_stem = stem == "d" || stem == "diameter" || stem == "size" || stem == "sieve" ||
                               stem == "sieve_size" || stem == "grain_size" || stem == "particle_size";
        if (size_stem) {
          double scale = 0;
          if (unit == "m") scale = 1.0;
          else if (unit == "mm") scale = 1e-3;
          else if (unit == "um" || unit == "\xC2\xB5m" || unit == "micron") scale = 1e-6;
          else
            return make_error("{}:{}: column {} ('{}'): unknown size unit '{}': expected _m, _mm or _um", src, line_no,
                              c + 1, printable(fields[c]), printable(unit));
          if (size_col >= 0)
            return make_error("{}:{}: column {} ('{}'): a second size column (the first is column {} '{}')", src,
                              line_no, c + 1, printable(fields[c]), size_col + 1, size_name);
          size_col = static_cast<int>(c);
          size_scale = scale;
          size_name = printable(fields[c]);
          continue;
        }
        double scale = 0;
        if (name == "fraction_passing" || name == "passing_fraction" || name == "fraction_finer" ||
            name == "finer_fraction")
          scale = 1.0;
        else if (name == "percent_passing" || name == "passing_percent" || name == "percent_finer" ||
                 name == "finer_percent" || name == "passing_pct" || name == "pct_passing")
          scale = 0.01;
        if (scale > 0) {
          if (pass_col >= 0)
            return make_error("{}:{}: column {} ('{}'): a second passing column (the first is column {} '{}')", src,
                              line_no, c + 1, printable(fields[c]), pass_col + 1, pass_name);
          pass_col = static_cast<int>(c);
          pass_scale = scale;
          pass_name = printable(fields[c]);
        }
      }
      if (size_col < 0 || pass_col < 0)
        return make_error(
            "{}:{}: bad header '{}': expected a size column (e.g. diameter_m, size_mm) "
            "and a passing column (fraction_passing or percent_passing)",
            src, line_no, printable(line, 80));
      header_done = true;
      continue;
    }
    const std::size_t need = static_cast<std::size_t>(std::max(size_col, pass_col)) + 1;
    if (fields.size() < need)
      return make_error("{}:{}: expected at least {} columns, got {}", src, line_no, need, fields.size());
    double dv = 0, pv = 0;
    if (!parse_double(fields[static_cast<std::size_t>(size_col)], dv))
      return make_error("{}:{}: column {} ({}): expected a number, got '{}'", src, line_no, size_col + 1, size_name,
                        printable(fields[static_cast<std::size_t>(size_col)], 40));
    if (!parse_double(fields[static_cast<std::size_t>(pass_col)], pv))
      return make_error("{}:{}: column {} ({}): expected a number, got '{}'", src, line_no, pass_col + 1, pass_name,
                        printable(fields[static_cast<std::size_t>(pass_col)], 40));
    if (!(dv > 0))
      return make_error("{}:{}: column {} ({}): size must be > 0, got {}", src, line_no, size_col + 1,
                        size_name, fields[static_cast<std::size_t>(size_col)]);
    const double upper = pass_scale == 1.0 ? 1.0 : 100.0;
    if (pv < -kPassTol * upper || pv > upper * (1 + kPassTol))
      return make_error("{}:{}: column {} ({}): passing must be in [0, {}], got {}", src, line_no,
                        pass_col + 1, pass_name, upper, fields[static_cast<std::size_t>(pass_col)]);
    d.push_back(dv * size_scale);
    p.push_back(pv * pass_scale);
    lines.push_back(line_no);
  }
  if (!header_done) return make_error("{}: empty file: expected a header line and sieve rows", src);
  if (d.size() < 2) return make_error("{}: needs at least 2 sieve rows, got {}", src, d.size());
  // Order and monotonicity, with the offending line.
  const bool descending = d.front() > d.back();
  auto at = [&](std::size_t k) { return descending ? d.size() - 1 - k : k; };
  for (std::size_t k = 1; k < d.size(); ++k) {
    const std::size_t i = at(k), j = at(k - 1);
    if (!(d[i] > d[j]))
      return make_error("{}:{}: column {} ({}): sizes must be strictly monotonic (rows go {}), but line {} "
                        "follows line {}",
                        src, lines[i], size_col + 1, size_name, descending ? "coarse to fine" : "fine to coarse",
                        lines[i], lines[j]);
    if (p[i] < p[j] - kPassTol)
      return make_error("{}:{}: column {} ({}): passing decreases as size grows ({} at {} {} against {} at "
                        "line {}): not a grading curve",
                        src, lines[i], pass_col + 1, pass_name, p[i] / pass_scale, d[i] / size_scale,
                        size_name, p[j] / pass_scale, lines[j]);
  }
  const std::size_t fine = at(0), coarse = at(d.size() - 1);
  if (std::abs(p[fine]) > kPassTol)
    return make_error("{}:{}: column {} ({}): the curve does not reach 0 at its finest size (got {}); "
                      "add a row with the size at which nothing passes",
                      src, lines[fine], pass_col + 1, pass_name, p[fine] / pass_scale);
  if (std::abs(p[coarse] - 1.0) > kPassTol)
    return make_error("{}:{}: column {} ({}): the curve does not reach {} at its coarsest size (got {}); "
                      "add a row with the size at which everything passes",
                      src, lines[coarse], pass_col + 1, pass_name, pass_scale == 1.0 ? "1" : "100",
                      p[coarse] / pass_scale);
  auto curve = GradingCurve::from_points(std::move(d), std::move(p), std::string(src));
  if (!curve) return make_error("{}: {}", src, curve.error().message);
  return curve;
}

Expected<GradingCurve> read_sieve_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error("{}: cannot open grading file", path.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_sieve_csv(ss.str(), path.string());
}

std::string curve_to_csv(const GradingCurve& c) {
  std::string o = "diameter_mm,passing_percent\n";
  for (std::size_t i = 0; i < c.diameters().size(); ++i)
    o += fmt::format("{:.9g},{:.9g}\n", c.diameters()[i] * 1e3, c.passing()[i] * 100.0);
  return o;
}

// ---- Sets ---------------------------------------------------------------------------------

RealisedCurve realised_curve(std::span<const double> diameters) {
  RealisedCurve r;
  std::vector<double> d(diameters.begin(), diameters.end());
  d.erase(std::remove_if(d.begin(), d.end(), [](double x) { return !std::isfinite(x) || !(x > 0); }), d.end());
  if (d.empty()) return r;
  std::sort(d.begin(), d.end());
  double total = 0;
  for (double x : d) total += x * x * x;
  double cum = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    cum += d[i] * d[i] * d[i];
    if (i + 1 < d.size() && d[i + 1] == d[i]) continue;
    r.d_m.push_back(d[i]);
    r.passing.push_back(cum / total);
  }
  r.passing.back() = 1.0;
  return r;
}

Characteristics realised_characteristics(std::span<const double> diameters) {
  const RealisedCurve r = realised_curve(diameters);
  if (r.d_m.empty()) return {};
  if (r.d_m.size() == 1) {
    Characteristics c;
    c.d10 = c.d30 = c.d50 = c.d60 = c.d_min = c.d_max = r.d_m[0];
    c.cu = c.cc = 1.0;
    return c;
  }
  std::vector<double> mid(r.passing.size());
  for (std::size_t i = 0; i < mid.size(); ++i)
    mid[i] = 0.5 * ((i == 0 ? 0.0 : r.passing[i - 1]) + r.passing[i]);
  return characteristics_of(r.d_m, mid);
}

double max_passing_difference(const GradingCurve& target, std::span<const double> diameters) {
  const RealisedCurve r = realised_curve(diameters);
  if (r.d_m.empty()) return 1.0;
  double worst = 0, before = 0;
  for (std::size_t i = 0; i < r.d_m.size(); ++i) {
    const double pt = target.passing_at(r.d_m[i]);
    worst = std::max({worst, std::abs(before - pt), std::abs(r.passing[i] - pt)});
    before = r.passing[i];
  }
  // Below the finest sphere the set passes 0 and the target reaches P(d_1⁻) ≤ P(d_1): covered.
  // Above the coarsest the set passes 1: the target's shortfall is largest just above d_N.
  worst = std::max(worst, 1.0 - target.passing_at(r.d_m.back()));
  return worst;
}

nlohmann::json to_json(const Characteristics& c) {
  return {{"d10_mm", c.d10 * 1e3}, {"d30_mm", c.d30 * 1e3}, {"d50_mm", c.d50 * 1e3},
          {"d60_mm", c.d60 * 1e3}, {"cu", c.cu},           {"cc", c.cc},
          {"d_min_mm", c.d_min * 1e3}, {"d_max_mm", c.d_max * 1e3}};
}

}  // namespace grainlab::grading
