#pragma once
// Rolling resistance between two spheres: an elastic–plastic spring–dashpot moment ("EPSD",
// type C of Ai, Chen, Rotter & Ooi 2011; PFC's `rrlinear`, LAMMPS `rolling sds`, YADE's
// rolling stiffness), a term any normal law carries (LinearSpringCoulomb::rolling,
// HertzMindlin::rolling). docs/dem.md, "Rolling resistance":
//   ω_b = (ω_B − ω_A) − ((ω_B − ω_A)·n)·n        relative rolling (bending) angular velocity
//   k_r = β_r·k_s·R*²                              rolling stiffness, k_s the law's tangential
//                                                  stiffness at the contact (β_r = 1: PFC's rule)
//   M_r ← M_r − k_r·ω_b·Δt                         (incremental; the engine rotates the stored
//                                                  M_r into the current tangent plane first)
//   |M_r| ≤ μ_r·R*·F_n                             (plastic: scaled back onto the limit)
//   M = M_r − η_r·2·sqrt(I_r·k_r)·ω_b              (the dashpot, while the spring is elastic)
//   I_r = 1/(1/(I_A + m_A r_A²) + 1/(I_B + m_B r_B²))   the pair's rolling inertia (Ai et al.)
// M is the moment on body B; A receives −M. Its power on the pair is M·ω_b, the rate at which
// the spring stores ½|M_r|²/k_r (elastic) or the limit dissipates (plastic). No moment at
// walls: a wall is a smooth plane (MaterialDef::wall_law leaves it out, WorldDef::validate
// refuses it). No twisting moment.
#include <cmath>

#include "core/expected.hpp"
#include "core/vec3.hpp"
#include "dem/laws/contact_geometry.hpp"

namespace grainlab::dem {

struct RollingResistance {
  double mu_r = 0.0;              ///< rolling friction coefficient [-] ≥ 0; 0 = no rolling resistance
  double stiffness_factor = 1.0;  ///< β_r: k_r = β_r·k_s·R*² [-] in (0, 10]
  double damping = 0.0;           ///< η_r, critical damping ratio of the rolling dashpot [-] in [0, 1)

  bool on() const { return mu_r > 0.0; }

  Expected<void> validate() const {
    if (!(mu_r >= 0) || !std::isfinite(mu_r)) return make_error("rolling_friction must be >= 0, got {}", mu_r);
    if (!(stiffness_factor > 0 && stiffness_factor <= 10))
      return make_error("rolling_stiffness_factor must be in (0, 10], got {}", stiffness_factor);
    if (!(damping >= 0 && damping < 1))
      return make_error("rolling_damping (critical ratio) must be in [0, 1), got {}", damping);
    return {};
  }

  /// Rolling stiffness of a contact whose tangential stiffness is k_s [N·m/rad].
  double stiffness(double k_s, double r_eff) const { return stiffness_factor * k_s * r_eff * r_eff; }

  /// Advances the rolling spring `m_spring` (already rotated into the tangent plane) by the
  /// bending angular velocity `w_b` over Δt and returns the moment on body B. `fn` is the
  /// contact's normal force, `inertia_r` the pair's rolling inertia (used by the dashpot only).
  /// `at_limit` says whether the spring was capped.
  Vec3 moment(Vec3& m_spring, const Vec3& w_b, double k_s, double r_eff, double fn, double inertia_r, double dt,
              bool& at_limit) const {
    const double k_r = stiffness(k_s, r_eff);
    m_spring -= (k_r * dt) * w_b;
    at_limit = cap_at_coulomb(m_spring, mu_r * r_eff * (fn > 0.0 ? fn : 0.0));
    Vec3 m = m_spring;
    if (!at_limit && damping > 0.0) m -= (2.0 * damping * std::sqrt(inertia_r * k_r)) * w_b;
    return m;
  }

  /// Elastic energy of the rolling spring [J]: ½|M_r|²/k_r.
  double elastic_energy(const Vec3& m_spring, double k_s, double r_eff) const {
    const double k_r = stiffness(k_s, r_eff);
    return k_r > 0 ? 0.5 * norm2(m_spring) / k_r : 0.0;
  }
};

}  // namespace grainlab::dem
