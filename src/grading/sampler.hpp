#pragma once
// Drawing a specimen's diameters BY NUMBER so that its MASS-based curve reproduces a target
// grading (SPEC §2).
//
// With mass density per unit log(d) equal to dP/dln d, the number density is that divided by
// d³ (mass ∝ d³). On each segment of the target (P linear in ln d, slope s) the number CDF has
// a closed-form inverse, so diameters are drawn by inverse transform of the number CDF F_n:
//   Random:       u_k = U_k, independent draws (the baseline);
//   Stratified:   u_k = (k + U_k)/N, one draw per number stratum (seeded jitter U_k);
//   MassBalanced (default): starts from Stratified, then moves every sphere to the target size
//                 at the middle of the mass interval it occupies in the set's own cumulative
//                 mass, d_k = Q_m(C_{k−1} + w_k·(C_k − C_{k−1})), w_k = 1/2 (± jitter/2,
//                 seeded), iterated (damped) to a fixed point. Then every jump of the set's mass
//                 curve straddles the target, so max |P_set − P_target| ≈ half the mass fraction
//                 of the coarsest sphere (a single sphere's jump cannot be split). If the
//                 iteration does not converge (very wide gradings, few spheres), the stratified
//                 start is kept when it is closer to the target.
// Number stratification removes most of the noise of the fine part; the coarse tail, where few
// spheres carry much of the mass, is what MassBalanced fixes. The result is shuffled (seeded),
// so the order carries no size information.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "core/expected.hpp"
#include "core/rng.hpp"
#include "grading/grading.hpp"

namespace grainlab::grading {

enum class SamplingMethod { MassBalanced, Stratified, Random };

/// "mass-balanced", "stratified", "random"
Expected<SamplingMethod> parse_sampling_method(std::string_view name);
std::string_view sampling_method_name(SamplingMethod m);

/// Number-based CDF F_n(d) of the target (fraction of spheres with diameter ≤ d).
double number_passing_at(const GradingCurve& target, double d_m);

/// Inverse of F_n: the diameter [m] below which a fraction u ∈ [0, 1] of the spheres lies.
double number_quantile(const GradingCurve& target, double u);

struct SamplerOptions {
  SamplingMethod method = SamplingMethod::MassBalanced;
  /// MassBalanced only: spread of the in-interval position w_k around 1/2, in [0, 1]. 0 gives
  /// sizes that depend on N and the target only (the seed then only orders them).
  double jitter = 0.0;
};

/// N diameters [m], reproducible from the Rng state. N = 0 gives an empty vector.
std::vector<double> sample_diameters(const GradingCurve& target, std::size_t n, Rng& rng,
                                     SamplerOptions options = {});

struct SampleReport {
  std::vector<double> diameters_m;
  Characteristics realised;
  double max_passing_error = 0.0;  ///< max |P_set − P_target| (fraction)
};

/// Draws with a fresh Rng(seed) and reports the realised grading and its error.
SampleReport sample_specimen(const GradingCurve& target, std::size_t n, std::uint64_t seed,
                             SamplerOptions options = {});

}  // namespace grainlab::grading
