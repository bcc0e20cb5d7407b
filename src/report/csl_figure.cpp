#include "report/csl_figure.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace grainlab::report {

namespace {

constexpr const char* kBlack = "#000000";
constexpr double kWiden = 1.25;   // the fitted line extends this factor beyond the data in p′
constexpr int kLineSamples = 120; // log-spaced intervals of the fitted line

}  // namespace

Expected<CslPath> csl_path(const analysis::TestCurve& c) {
  CslPath r;
  r.label = c.name;
  r.p = c.p;
  if (!c.e.empty()) {
    if (c.e.size() != c.p.size())
      return make_error("{}: {} void ratios for {} readings of p′", c.name, c.e.size(), c.p.size());
    r.e = c.e;
  } else if (std::isfinite(c.e0) && c.eps_v.size() == c.p.size()) {
    for (double ev : c.eps_v) r.e.push_back(c.e0 - (1.0 + c.e0) * ev);
  } else {
    return make_error("{}: void ratio unknown (no e series and no e0), so no e–p′ path", c.name);
  }
  return r;
}

plot::Figure csl_figure(const std::string& title, const std::vector<CslPath>& paths,
                        const std::vector<analysis::CslPoint>& points, const std::optional<analysis::CslFit>& fit,
                        const std::vector<analysis::CslPoint>& specimens) {
  plot::Figure f;
  f.title = title;
  f.width_px = 760;  // room for a legend of one row per test
  f.height_px = 520;
  f.x.label = "mean effective stress p′ [kPa] (log scale)";
  f.x.scale = plot::Scale::Log10;
  f.y.label = "void ratio e";

  // A specimen with the label of a path is that test's start: its e0, p′0 and ψ go into the
  // path's legend entry (one row per test), and its marker takes the path's colour.
  auto path_of = [&](const analysis::CslPoint& sp) -> std::optional<std::size_t> {
    if (sp.label.empty()) return std::nullopt;
    for (std::size_t j = 0; j < paths.size(); ++j)
      if (paths[j].label == sp.label) return j;
    return std::nullopt;
  };
  auto specimen_text = [&](const analysis::CslPoint& sp) {
    std::string t = fmt::format("{}{}e0 = {:.3f}, p′0 = {:.4g} kPa", sp.label, sp.label.empty() ? "" : ": ", sp.e,
                                sp.p / 1e3);
    if (fit && std::isfinite(fit->state_parameter(sp.e, sp.p)))
      t += fmt::format(", ψ = {:+.3f}", fit->state_parameter(sp.e, sp.p));
    return t;
  };

  for (std::size_t k = 0; k < paths.size(); ++k) {
    plot::Series s;
    s.name = paths[k].label;
    for (const auto& sp : specimens)
      if (path_of(sp) == k) s.name = specimen_text(sp);
    s.color = plot::palette_color(k);
    const std::size_t n = std::min(paths[k].p.size(), paths[k].e.size());
    for (std::size_t i = 0; i < n; ++i) {
      s.x.push_back(paths[k].p[i] / 1e3);
      s.y.push_back(paths[k].e[i]);
    }
    f.series.push_back(std::move(s));
  }

  if (!points.empty()) {
    plot::Series s;
    s.name = fmt::format("critical states ({})", points.size());
    s.style = plot::SeriesStyle::Markers;
    s.color = kBlack;
    for (const auto& q : points) {
      s.x.push_back(q.p / 1e3);
      s.y.push_back(q.e);
    }
    f.series.push_back(std::move(s));
  }

  if (fit) {
    // The range of the points and specimens (else of the paths), widened.
    std::vector<double> ps;
    for (const auto* v : {&points, &specimens})
      for (const auto& q : *v)
        if (std::isfinite(q.p) && q.p > 0) ps.push_back(q.p);
    if (ps.empty())
      for (const auto& path : paths)
        for (double p : path.p)
          if (std::isfinite(p) && p > 0) ps.push_back(p);
    if (!ps.empty()) {
      const auto [lo_it, hi_it] = std::minmax_element(ps.begin(), ps.end());
      const double lo = *lo_it / kWiden, hi = *hi_it * kWiden;
      plot::Series s;
      s.name = fmt::format("CSL e_cs = {:.4f} − {:.4g}·(p′/{:g} kPa)^{:.3f}{}, R² = {:.4f}", fit->e_gamma,
                           fit->lambda, fit->p_ref / 1e3, fit->xi, fit->xi_fixed ? " (ξ fixed)" : "", fit->r2);
      s.dashed = true;
      s.color = kBlack;
      for (int k = 0; k <= kLineSamples; ++k) {
        const double p = lo * std::pow(hi / lo, k / static_cast<double>(kLineSamples));
        s.x.push_back(p / 1e3);
        s.y.push_back((*fit)(p));
      }
      f.series.push_back(std::move(s));
    }
  }

  std::size_t unmatched = 0;
  for (const auto& sp : specimens) {
    const auto j = path_of(sp);
    const std::string color = plot::palette_color(j ? *j : paths.size() + unmatched++);
    if (fit && std::isfinite(fit->state_parameter(sp.e, sp.p))) {
      plot::Series seg;  // ψ as the vertical distance to the line
      seg.x = {sp.p / 1e3, sp.p / 1e3};
      seg.y = {sp.e, (*fit)(sp.p)};
      seg.color = color;
      seg.width = 1.0;
      f.series.push_back(std::move(seg));
    }
    plot::Series m;
    if (!j) m.name = specimen_text(sp);
    m.style = plot::SeriesStyle::Markers;
    m.color = color;
    m.x = {sp.p / 1e3};
    m.y = {sp.e};
    f.series.push_back(std::move(m));
  }
  return f;
}

}  // namespace grainlab::report
