#pragma once
// Linear spring–Coulomb contact (Cundall & Strack 1979; PFC3D's "linear model", the study's
// "linear springs + limiting friction"). SPEC §3; equations in docs/dem.md:
//   F_n = k_n·δ                                    (no tension: F_n ≥ 0)
//   F_s ← F_s − k_s·Δu_s,  Δu_s = v_t·Δt           (incremental; the engine has already rotated
//                                                   the stored F_s into the current tangent plane)
//   |F_s| ≤ μ·F_n                                  (sliding: scaled back onto the Coulomb limit)
// Optional viscous dashpots given as critical damping ratios ζ: c = 2ζ·sqrt(m*·k). As in PFC's
// default dashpot mode the normal dashpot may make the total normal force tensile
// (DashpotMode::Full); DashpotMode::NoTension clamps the total at zero. The shear dashpot acts
// only while the contact sticks.
#include <algorithm>
#include <cmath>

#include "core/expected.hpp"
#include "dem/laws/contact_geometry.hpp"
#include "dem/laws/rolling_resistance.hpp"

namespace grainlab::dem {

enum class DashpotMode { Full, NoTension };

struct LinearSpringCoulomb {
  double k_n = 3.0e7;           ///< normal contact stiffness [N/m], > 0 (the study: 3.0e7)
  double k_s = 1.0e7;           ///< tangential contact stiffness [N/m], > 0 (the study: 1.0e7)
  double mu = 0.453;            ///< Coulomb friction coefficient [-], ≥ 0 (the study: 0.453)
  double damping_normal = 0.0;  ///< normal dashpot, critical damping ratio ζ_n [-] in [0, 1)
  double damping_shear = 0.0;   ///< shear dashpot, critical damping ratio ζ_s [-] in [0, 1)
  DashpotMode dashpot_mode = DashpotMode::Full;
  RollingResistance rolling{};  ///< rolling resistance (off by default), k_r = β_r·k_s·R*²

  Expected<void> validate() const {
    if (!(k_n > 0) || !std::isfinite(k_n)) return make_error("k_n must be > 0 N/m, got {}", k_n);
    if (!(k_s > 0) || !std::isfinite(k_s)) return make_error("k_s must be > 0 N/m, got {}", k_s);
    if (!(mu >= 0) || !std::isfinite(mu)) return make_error("mu must be >= 0, got {}", mu);
    if (!(damping_normal >= 0 && damping_normal < 1))
      return make_error("damping_normal (critical ratio) must be in [0, 1), got {}", damping_normal);
    if (!(damping_shear >= 0 && damping_shear < 1))
      return make_error("damping_shear (critical ratio) must be in [0, 1), got {}", damping_shear);
    return rolling.validate();
  }

  /// The force rule does not need the contact's effective radius (ContactGeom::r_eff).
  static constexpr bool uses_contact_radius = false;
  /// The force rule reads ContactGeom::m_eff (only its dashpots do); without them the engine
  /// skips the division that makes it.
  bool uses_effective_mass() const { return damping_normal > 0.0 || damping_shear > 0.0; }

  /// Tangent normal stiffness [N/m] (constant), and the overlap that carries a force f [m].
  double normal_stiffness(double /*delta*/, double /*r_eff*/) const { return k_n; }
  double overlap_at_force(double f, double /*r_eff*/) const { return f / k_n; }
  /// Tangential stiffness [N/m] (constant): the rolling stiffness is built on it.
  double tangential_stiffness(double /*delta*/, double /*r_eff*/) const { return k_s; }
  /// Normal dashpot coefficient c = 2ζ_n·sqrt(m*·k_n) [N·s/m] (0 without the dashpot).
  double normal_viscosity(double /*delta*/, double /*r_eff*/, double m_eff) const {
    return damping_normal > 0.0 ? 2.0 * damping_normal * std::sqrt(m_eff * k_n) : 0.0;
  }
  /// Two-body bound of the time step of a sphere of mass m, moment of inertia I and radius r
  /// (SPEC §4): min(sqrt(m/(2k_n)), sqrt(I/(2k_s r²))) [s]. A rolling spring stiffer than
  /// k_s·r² (β_r > 1; R* < r) adds its own rotational bound sqrt(I/(2β_r·k_s·r²)).
  double critical_time_step(double m, double inertia, double r) const {
    const double t = std::min(std::sqrt(m / (2.0 * k_n)), std::sqrt(inertia / (2.0 * k_s * r * r)));
    if (!(rolling.on() && rolling.stiffness_factor > 1.0)) return t;
    return std::min(t, std::sqrt(inertia / (2.0 * rolling.stiffness(k_s, r))));
  }

  /// Advances the shear spring `fs_spring` (already rotated) and returns the contact force.
  ContactForce force(const ContactGeom& g, Vec3& fs_spring) const {
    const double fn_spring = k_n * g.delta;
    double fn = fn_spring;
    if (damping_normal > 0.0) {
      fn -= 2.0 * damping_normal * std::sqrt(g.m_eff * k_n) * g.vn;
      if (dashpot_mode == DashpotMode::NoTension && fn < 0.0) fn = 0.0;
    }
    fs_spring -= (k_s * g.dt) * g.vt;
    const bool sliding = cap_at_coulomb(fs_spring, mu * fn_spring);  // sliding: back onto the Coulomb limit
    Vec3 fs = fs_spring;
    if (!sliding && damping_shear > 0.0) {
      fs -= (2.0 * damping_shear * std::sqrt(g.m_eff * k_s)) * g.vt;
    }
    return {fn, fs, sliding};
  }

  /// Elastic energy stored in a contact [J]: ½k_nδ² + ½|F_s|²/k_s.
  double elastic_energy(double delta, double /*r_eff*/, const Vec3& fs_spring) const {
    return 0.5 * k_n * delta * delta + 0.5 * norm2(fs_spring) / k_s;
  }
};

}  // namespace grainlab::dem
