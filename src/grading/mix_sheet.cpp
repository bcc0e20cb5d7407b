// Laboratory mix sheet: dry mass of a specimen and its split into sieve fractions.
#include "grading/mix_sheet.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace grainlab::grading {

std::vector<double> r10_sieves_m() {
  // R10 preferred numbers, rounded as sieve series are (ISO 3310 / NF X 11-501 sizes).
  static const double mantissa[] = {1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0};
  std::vector<double> s;
  for (int dec = -2; dec <= 1; ++dec)  // 0.01 .. 80 mm
    for (double m : mantissa) {
      const double mm = m * std::pow(10.0, dec);
      if (mm >= 0.02 - 1e-12) s.push_back(mm * 1e-3);
    }
  s.push_back(100e-3);
  return s;
}

Expected<void> MixDef::validate() const {
  if (!(diameter_m > 0) || !std::isfinite(diameter_m))
    return make_error("specimen diameter must be > 0, got {} m", diameter_m);
  if (!(height_m > 0) || !std::isfinite(height_m))
    return make_error("specimen height must be > 0, got {} m", height_m);
  if (!(gs > 0) || !std::isfinite(gs)) return make_error("specific gravity G_s must be > 0, got {}", gs);
  if (!(rho_w_kg_m3 > 0)) return make_error("water density must be > 0, got {}", rho_w_kg_m3);
  if (e && dr) return make_error("give either the void ratio e or the relative density D_r, not both");
  if (!e && !dr) return make_error("give the void ratio e, or D_r with e_max and e_min");
  if (e && (!(*e > 0) || !std::isfinite(*e))) return make_error("void ratio e must be > 0, got {}", *e);
  if (dr) {
    if (!(*dr >= 0 && *dr <= 1))
      return make_error("D_r must be a fraction in [0, 1] (0.42 for 42 %), got {}", *dr);
    if (!e_max || !e_min) return make_error("D_r needs e_max and e_min");
    if (!(*e_min > 0) || !(*e_max > *e_min))
      return make_error("need 0 < e_min < e_max, got e_min = {}, e_max = {}", *e_min, *e_max);
  }
  for (double s : sieves_m)
    if (!(s > 0) || !std::isfinite(s)) return make_error("sieve sizes must be > 0, got {} m", s);
  return {};
}

Expected<MixSheet> make_mix_sheet(const GradingCurve& target, const MixDef& def) {
  if (auto v = def.validate(); !v) return v.error();
  MixSheet m;
  m.volume_m3 = std::numbers::pi / 4.0 * def.diameter_m * def.diameter_m * def.height_m;
  if (def.e) {
    m.void_ratio = *def.e;
  } else {
    m.dr = *def.dr;
    m.void_ratio = *def.e_max - *def.dr * (*def.e_max - *def.e_min);
  }
  m.gs = def.gs;
  m.solid_volume_m3 = m.volume_m3 / (1.0 + m.void_ratio);
  m.dry_mass_kg = def.gs * def.rho_w_kg_m3 * m.solid_volume_m3;

  std::vector<double> sieves = def.sieves_m.empty() ? r10_sieves_m() : def.sieves_m;
  std::sort(sieves.begin(), sieves.end());
  sieves.erase(std::unique(sieves.begin(), sieves.end()), sieves.end());
  const double dmin = target.d_min(), dmax = target.d_max();
  // Edges: the largest sieve ≤ d_min (else d_min: the pan), sieves inside, the smallest ≥ d_max.
  std::vector<double> edges;
  double lo = dmin, hi = dmax;
  for (double s : sieves)
    if (s <= dmin) lo = s;
  for (auto it = sieves.rbegin(); it != sieves.rend(); ++it)
    if (*it >= dmax) hi = *it;
  edges.push_back(lo);
  for (double s : sieves)
    if (s > lo && s < hi) edges.push_back(s);
  edges.push_back(hi);
  double assigned = 0;
  for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
    const double f = target.passing_at(edges[k + 1]) - target.passing_at(edges[k]);
    if (!(f > 0)) continue;
    m.fractions.push_back({edges[k], edges[k + 1], f, f * m.dry_mass_kg});
    assigned += f;
  }
  // P(hi) − P(lo) = 1 exactly for the bracketing edges; guard against rounding anyway.
  if (std::abs(assigned - 1.0) > 1e-9)
    return make_error("mix sheet: sieve fractions sum to {} of the mass, expected 1", assigned);
  return m;
}

}  // namespace grainlab::grading
