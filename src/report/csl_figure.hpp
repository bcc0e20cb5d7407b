#pragma once
// The critical state line figure: void ratio e against p′ on a log axis, with the path of each
// test, its critical-state point, the fitted line (analysis/critical_state_line.hpp) and, if
// given, the specimens at (p′0, e0) joined to the line by a vertical segment, whose length is
// their state parameter ψ = e0 − e_cs(p′0).
#include <optional>
#include <string>
#include <vector>

#include "analysis/critical_state_line.hpp"
#include "analysis/curve.hpp"
#include "core/expected.hpp"
#include "plot/figure.hpp"

namespace grainlab::report {

/// The path of one test in the e–p′ plane.
struct CslPath {
  std::string label;
  std::vector<double> p;  ///< p′ [Pa]
  std::vector<double> e;  ///< void ratio [-], one per p′
};

/// The e–p′ path of a test: its e series, else e0 − (1 + e0)·ε_v (the rule critical_state()
/// uses). An error naming the test when neither is known.
Expected<CslPath> csl_path(const analysis::TestCurve& c);

/// The figure. x: p′ [kPa], log10; y: e. Paths are lines (palette colours), critical-state points
/// black markers, the fit a dashed black line over the p′ range of the points and specimens
/// widened by a factor 1.25 at each end, named with its fitted values. Each specimen is a marker
/// with a vertical segment to the line (its ψ). A specimen with the label of a path takes the
/// path's colour and its e0, p′0 and ψ become the path's legend entry ("D1: e0 = 0.870, p′0 =
/// 100 kPa, ψ = +0.019"); any other specimen has its own entry. Without a fit (std::nullopt) the
/// line, the segments and ψ are left out.
plot::Figure csl_figure(const std::string& title, const std::vector<CslPath>& paths,
                        const std::vector<analysis::CslPoint>& points, const std::optional<analysis::CslFit>& fit,
                        const std::vector<analysis::CslPoint>& specimens = {});

}  // namespace grainlab::report
