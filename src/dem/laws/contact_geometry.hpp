#pragma once
// What a contact law sees of one contact: the geometry and kinematics, computed by the engine
// (YADE's "Ig2" part), kept apart from the law's parameters and its force rule.
#include <cmath>

#include "core/vec3.hpp"

namespace grainlab::dem {

struct ContactGeom {
  double delta;  ///< overlap [m], > 0 in contact
  Vec3 n;        ///< unit normal from body A to body B (particle i → particle j, or → wall)
  double vn;     ///< normal relative velocity of B w.r.t. A at the contact point [m/s], > 0 separating
  Vec3 vt;       ///< tangential relative velocity of B w.r.t. A at the contact point [m/s]
  double m_eff;  ///< effective mass m_A·m_B/(m_A+m_B); the particle's mass for a wall [kg]
  double dt;     ///< time step [s]
  /// Effective radius r_A·r_B/(r_A+r_B), the particle's radius for a wall [m]; computed only for
  /// a law that declares uses_contact_radius (0 otherwise).
  double r_eff = 0;
};

/// The Coulomb cap of a shear spring, shared by the laws: a spring longer than fs_max is scaled
/// back onto the limit (sliding, returns true); the spring is left as it is otherwise.
inline bool cap_at_coulomb(Vec3& fs_spring, double fs_max) {
  const double fs2 = norm2(fs_spring);
  if (!(fs2 > fs_max * fs_max)) return false;
  fs_spring *= fs_max / std::sqrt(fs2);
  return true;
}

/// Rotates a stored spring (the shear force, or the rolling moment) into the current tangent
/// plane (SPEC §3): the twist of the pair about the normal n by the angle spin_n_dt (the mean
/// spin ½(ω_a + ω_b)·n·Δt), and the tilt of the normal itself, by projecting onto the plane ⟂ n;
/// then the magnitude is restored. Both are rotations, so a rigidly rotated scene carries its
/// history with it. (Restoring the magnitude by 1 − ε/2 for the tiny turns of a step, instead of
/// the square root, is 6.6 % faster and equal to round-off, but shelved: docs/performance.md,
/// "The spring rotation".)
inline void rotate_spring(Vec3& fs, const Vec3& n, double spin_n_dt) {
  const double mag2 = norm2(fs);
  if (mag2 == 0.0) return;
  fs += spin_n_dt * cross(n, fs);
  fs -= dot(fs, n) * n;
  const double new2 = norm2(fs);
  if (new2 > 0.0) fs *= std::sqrt(mag2 / new2);
}

/// Force on body B (the force on A is its opposite), split into its normal magnitude and
/// tangential vector: F_B = fn·n + fs.
struct ContactForce {
  double fn;  ///< [N], ≥ 0 for a law without tension
  Vec3 fs;    ///< [N], ⟂ n
  bool sliding = false;  ///< the tangential force is at the law's limit (Coulomb: |fs| = μ·F_n)
};

}  // namespace grainlab::dem
