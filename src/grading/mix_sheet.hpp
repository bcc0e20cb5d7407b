#pragma once
// Laboratory mix sheet (the study's §2.2): the dry mass of a specimen at a target void ratio,
// split into sieve fractions according to a target grading.
//   V = π/4 · D² · H (cylinder),  e = e_max − D_r·(e_max − e_min) when D_r is given,
//   M_dry = G_s · ρ_w · V / (1 + e),  M_k = (P(d_hi,k) − P(d_lo,k)) · M_dry.
#include <optional>
#include <string>
#include <vector>

#include "core/expected.hpp"
#include "grading/grading.hpp"

namespace grainlab::grading {

/// The R10 preferred-number sieve series (NF/ISO style: …, 0.08, 0.1, 0.125, 0.16, 0.2, …) [m],
/// from 0.02 mm to 100 mm.
std::vector<double> r10_sieves_m();

struct MixDef {
  double diameter_m = 0.100;  ///< specimen diameter [m] (the study: 100 mm)
  double height_m = 0.200;    ///< specimen height [m] (the study: 200 mm)
  std::optional<double> e;    ///< target void ratio, or:
  std::optional<double> dr;   ///< target relative density as a fraction (0.42), with:
  std::optional<double> e_max, e_min;
  double gs = 2.65;             ///< specific gravity of the solids
  double rho_w_kg_m3 = 1000.0;  ///< density of water [kg/m³]
  /// Sieve sizes [m]; empty = the R10 series. Only sieves bracketing the curve are used.
  std::vector<double> sieves_m;
  [[nodiscard]] Expected<void> validate() const;
};

struct MixFraction {
  double d_lo_m = 0, d_hi_m = 0;  ///< retained on d_lo, passing d_hi [m]
  double mass_fraction = 0;
  double mass_kg = 0;
};

struct MixSheet {
  double volume_m3 = 0, void_ratio = 0, gs = 0;
  std::optional<double> dr;  ///< echoed when D_r was given
  double solid_volume_m3 = 0;
  double dry_mass_kg = 0;
  std::vector<MixFraction> fractions;  ///< fine to coarse, zero-mass fractions left out
};

Expected<MixSheet> make_mix_sheet(const GradingCurve& target, const MixDef& def);

}  // namespace grainlab::grading
