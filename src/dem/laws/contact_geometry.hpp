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

/// Force on body B (the force on A is its opposite), split into its normal magnitude and
/// tangential vector: F_B = fn·n + fs.
struct ContactForce {
  double fn;  ///< [N], ≥ 0 for a law without tension
  Vec3 fs;    ///< [N], ⟂ n
  bool sliding = false;  ///< the tangential force is at the law's limit (Coulomb: |fs| = μ·F_n)
};

}  // namespace grainlab::dem
