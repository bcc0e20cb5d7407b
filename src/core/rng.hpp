#pragma once
// Seeded random numbers. std::mt19937_64 is specified bit-for-bit by the standard; the
// distributions of <random> are not, so grainlab draws uniforms itself to stay reproducible
// across standard libraries.
#include <cstdint>
#include <random>

namespace grainlab {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box–Muller, deterministic given the stream).
  double normal();
  std::uint64_t next_u64() { return gen_(); }

 private:
  std::mt19937_64 gen_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace grainlab
