// Full twin test (label long, a few minutes): μ and k_n fitted together (BOBYQA, k_n on a log
// scale), recovered within 10 %. A 3 × 3 initial grid comes first: from the middle of the box
// (μ = 0.5, k_n = 1.6e7) BOBYQA alone followed the μ–k_n valley (a softer network with more
// friction gives similar curves) and stopped in the noise at μ = 0.50, k_n = 2.3e7.
#include "twin.hpp"

namespace grainlab::calibration {
namespace {

TEST(TwinLong, RecoversFrictionAndNormalStiffness) {
  const auto out = testing::run_twin("twin-mu-kn", {{"mu", 0.35}, {"kn_N_per_m", 3.0e7}},
                                     "initial_grid = 3\n"  // (in [optimiser])
                                     "[parameters.mu]\nlo = 0.2\nhi = 0.8\n"
                                     "[parameters.kn_N_per_m]\nlo = 5e6\nhi = 5e7\nlog = true\n",
                                     40);
  ASSERT_EQ(out.result.best_x.size(), 2u);
  EXPECT_NEAR(out.result.best_x[0], 0.35, 0.1 * 0.35);
  EXPECT_NEAR(out.result.best_x[1], 3.0e7, 0.1 * 3.0e7);
  EXPECT_EQ(out.dem_calls_on_replay, 0);
}

}  // namespace
}  // namespace grainlab::calibration
