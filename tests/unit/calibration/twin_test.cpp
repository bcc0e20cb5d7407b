// CI twin test (about a minute on 2 cores): μ alone is fitted (k_n, k_s at the truth), 1-D.
// Tolerance 10 % (the issue's): on this 200-sphere specimen the misfit near the truth has a
// noise floor J ≈ 2e-3 (μ changed by 1e-8 gives J = 1.7e-3: the trajectory diverges slightly),
// while J(μ ± 0.01) ≈ 3e-3 and J(μ ± 0.05) ≈ 1e-2, so μ is resolvable to about ±0.01 (3 %);
// measured: 0.348 for 0.35 (docs/calibration.md).
#include "twin.hpp"

namespace grainlab::calibration {
namespace {

TEST(Twin, RecoversFrictionFromDrainedAndUndrainedCurves) {
  const auto out = testing::run_twin("twin-mu", {{"mu", 0.35}}, "[parameters.mu]\nlo = 0.2\nhi = 0.8\n", 16);
  ASSERT_EQ(out.result.best_x.size(), 1u);
  EXPECT_NEAR(out.result.best_x[0], 0.35, 0.1 * 0.35);
  EXPECT_LE(out.result.evaluations, 16u);
  EXPECT_EQ(out.dem_calls_on_replay, 0);  // the resumed run recomputes nothing
}

}  // namespace
}  // namespace grainlab::calibration
