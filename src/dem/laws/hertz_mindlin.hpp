#pragma once
// Hertz–Mindlin contact without micro-slip (LAMMPS `pair granular` with `hertz/material` and
// `tangential mindlin`; PFC's `hertz` model), for spheres of one elastic material. docs/dem.md:
//   E* = E / (2(1 − ν²)),  G* = G / (2(2 − ν)),  G = E / (2(1 + ν))   (two equal grains; a wall
//                                                                    is taken as the same material)
//   R* = r_a·r_b/(r_a + r_b)  (a wall: R* = r),  a = sqrt(R*·δ)       contact radius
//   F_n = (4/3)·E*·sqrt(R*)·δ^(3/2)                                  (no tension)
//   k_t = 8·G*·a,  F_s ← F_s − k_t·Δu_s                              (incremental, the stiffness of
//                                                                    the current overlap: "mindlin")
//   |F_s| ≤ μ·F_n                                                    (Coulomb, as the linear law)
// Optional viscous damping from a coefficient of restitution e (Tsuji et al. 1992, the form of
// LAMMPS/LIGGGHTS's `hertz` damping): β = ln e / sqrt(ln² e + π²),
//   F_n,d = 2·sqrt(5/6)·β·sqrt(S_n·m*)·v_n,  S_n = 2·E*·a     (β ≤ 0: opposes the motion)
//   F_s,d = 2·sqrt(5/6)·β·sqrt(S_t·m*)·v_t,  S_t = 8·G*·a     (while the contact sticks)
// e = 1: no damping, elastic (energy conserved to the integrator's accuracy).
#include <cmath>
#include <numbers>

#include "core/expected.hpp"
#include "dem/laws/contact_geometry.hpp"
#include "dem/laws/rolling_resistance.hpp"

namespace grainlab::dem {

struct HertzMindlin {
  double youngs_modulus = 63e9;  ///< E of the grains [Pa] > 0 (soda-lime glass: 63–70 GPa)
  double poisson_ratio = 0.23;   ///< ν [-] in [0, 0.5)
  double mu = 0.453;             ///< Coulomb friction coefficient [-] ≥ 0
  double restitution = 1.0;      ///< coefficient of restitution e [-] in (0, 1]; 1 = undamped
  RollingResistance rolling{};   ///< rolling resistance (off by default), k_r = β_r·k_t(δ)·R*²

  /// The force rule needs the contact's effective radius R* (ContactGeom::r_eff).
  static constexpr bool uses_contact_radius = true;

  Expected<void> validate() const {
    if (!(youngs_modulus > 0) || !std::isfinite(youngs_modulus))
      return make_error("youngs_modulus must be > 0 Pa, got {}", youngs_modulus);
    if (!(poisson_ratio >= 0 && poisson_ratio < 0.5))
      return make_error("poisson_ratio must be in [0, 0.5), got {}", poisson_ratio);
    if (!(mu >= 0) || !std::isfinite(mu)) return make_error("mu must be >= 0, got {}", mu);
    if (!(restitution > 0 && restitution <= 1)) return make_error("restitution must be in (0, 1], got {}", restitution);
    return rolling.validate();
  }

  double e_star() const { return youngs_modulus / (2.0 * (1.0 - poisson_ratio * poisson_ratio)); }
  double g_star() const {
    const double g = youngs_modulus / (2.0 * (1.0 + poisson_ratio));
    return g / (2.0 * (2.0 - poisson_ratio));
  }
  /// β of the damping (≤ 0; 0 for e = 1).
  double beta() const {
    if (restitution >= 1.0) return 0.0;
    const double l = std::log(restitution);
    return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
  }

  /// The force rule reads ContactGeom::m_eff (only its damping does, e < 1).
  bool uses_effective_mass() const { return restitution < 1.0; }

  ContactForce force(const ContactGeom& g, Vec3& fs_spring) const {
    const double es = e_star();
    const double a = std::sqrt(g.r_eff * g.delta);
    const double sn = 2.0 * es * a;                 // dF_n/dδ
    const double fn_spring = (2.0 / 3.0) * sn * g.delta;  // = (4/3)·E*·sqrt(R*)·δ^(3/2)
    const double st = 8.0 * g_star() * a;
    const double b = beta();
    double fn = fn_spring;
    if (b < 0.0) {
      fn += 2.0 * std::sqrt(5.0 / 6.0) * b * std::sqrt(sn * g.m_eff) * g.vn;
      if (fn < 0.0) fn = 0.0;  // a dashpot that would pull the grains together is clamped
    }
    fs_spring -= (st * g.dt) * g.vt;
    const bool sliding = cap_at_coulomb(fs_spring, mu * fn_spring);
    Vec3 fs = fs_spring;
    if (!sliding && b < 0.0) {
      fs += (2.0 * std::sqrt(5.0 / 6.0) * b * std::sqrt(st * g.m_eff)) * g.vt;
    }
    return {fn, fs, sliding};
  }

  /// Elastic energy [J]: (8/15)·E*·sqrt(R*)·δ^(5/2) + ½|F_s|²/k_t.
  double elastic_energy(double delta, double r_eff, const Vec3& fs_spring) const {
    const double a = std::sqrt(r_eff * delta);
    const double st = 8.0 * g_star() * a;
    return (8.0 / 15.0) * e_star() * std::sqrt(r_eff) * delta * delta * std::sqrt(delta) +
           (st > 0 ? 0.5 * norm2(fs_spring) / st : 0.0);
  }

  /// Normal dashpot coefficient −2·sqrt(5/6)·β·sqrt(S_n·m*) [N·s/m] (0 for e = 1).
  double normal_viscosity(double delta, double r_eff, double m_eff) const {
    const double b = beta();
    return b < 0.0 ? -2.0 * std::sqrt(5.0 / 6.0) * b * std::sqrt(normal_stiffness(delta, r_eff) * m_eff) : 0.0;
  }
  /// Tangent normal stiffness dF_n/dδ = 2·E*·sqrt(R*·δ) [N/m].
  double normal_stiffness(double delta, double r_eff) const { return 2.0 * e_star() * std::sqrt(r_eff * delta); }
  /// Tangential (Mindlin) stiffness k_t = 8·G*·sqrt(R*·δ) [N/m]: the rolling stiffness is built on it.
  double tangential_stiffness(double delta, double r_eff) const { return 8.0 * g_star() * std::sqrt(r_eff * delta); }
  /// The overlap that carries a normal force f [m]: δ = (3f/(4E*·sqrt(R*)))^(2/3).
  double overlap_at_force(double f, double r_eff) const {
    return std::cbrt(std::pow(3.0 * f / (4.0 * e_star() * std::sqrt(r_eff)), 2.0));
  }
  /// Time step bound of a sphere of mass m and radius r [s]: 0.3 of its Rayleigh time
  /// t_R = π·r·sqrt(ρ/G)/(0.1631·ν + 0.8766), the bound of Hertzian DEM codes (LIGGGHTS warns
  /// above 0.2 t_R: with the default time_step_safety 0.6 the step is 0.18 t_R). A stiffness
  /// bound does not exist: the Hertz stiffness grows without limit with the overlap. A rolling
  /// spring stiffer than k_t·r² (β_r > 1) shortens it by sqrt(β_r).
  double critical_time_step(double m, double /*inertia*/, double r) const {
    const double rho = m / (4.0 / 3.0 * std::numbers::pi * r * r * r);
    const double g = youngs_modulus / (2.0 * (1.0 + poisson_ratio));
    const double t_r = std::numbers::pi * r * std::sqrt(rho / g) / (0.1631 * poisson_ratio + 0.8766);
    const double beta_r = rolling.on() ? rolling.stiffness_factor : 1.0;
    return 0.3 * t_r / (beta_r > 1.0 ? std::sqrt(beta_r) : 1.0);
  }
};

}  // namespace grainlab::dem
