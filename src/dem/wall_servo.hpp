#pragma once
// A stiffness-based servo for the six walls (PFC/YADE style): each wall moves so as to bring the
// normal stress on it to a target. Per step the wall displacement that would remove the stress
// error, if the wall's contacts were springs of stiffness k_n each, is
//     Δx = A·(σ_target − σ_face) / (N_c·k_n),
// and the wall takes `relaxation`·Δx of it per step, capped at `max_speed`. A wall without
// contacts moves inward at `max_speed`. Compression positive; this is generic wall control, the
// triaxial protocols build on it.
#include <algorithm>
#include <array>
#include <cmath>

#include "dem/world.hpp"

namespace grainlab::dem {

struct WallServoDef {
  std::array<double, 3> target_stress{};   ///< target normal stress per axis [Pa], compression > 0
  std::array<bool, 3> active{true, true, true};  ///< axes under stress control (others untouched)
  double relaxation = 0.5;                 ///< fraction of the estimated correction per step [-] in (0, 1]
  double max_speed = 0.5;                  ///< cap on each wall's speed [m/s]
  double contact_stiffness = 3.0e7;        ///< k_n of a wall contact [N/m], for the gain
};

/// Normal stress on a face from the last force evaluation [Pa], compression positive.
inline double face_stress(const WallBox& b, Face f) {
  const int a = axis_of(f);
  const double fn = is_plus(f) ? b.force[static_cast<int>(f)][a] : -b.force[static_cast<int>(f)][a];
  return fn / b.area(f);
}

/// The servo law of one face, as the header says: the inward wall speed that takes `relaxation`
/// of the displacement removing the face's stress error (its contacts as springs of stiffness
/// `kn`) per step of `dt`, capped at ±max_speed; a face without contacts moves inward at
/// max_speed while its stress is below the target. The one place the law is written: WallServo
/// applies it to its axes, the triaxial protocols add an integral term on top.
inline double servo_inward_speed(const WallBox& b, Face f, double target, double relaxation, double max_speed,
                                 double kn, double dt) {
  const int fc = static_cast<int>(f);
  const double err = target - face_stress(b, f);  // > 0: move inward
  double inward;
  if (b.contacts[fc] > 0) inward = relaxation * b.area(f) * err / (b.contacts[fc] * kn * dt);
  else inward = err > 0 ? max_speed : 0.0;
  return std::clamp(inward, -max_speed, max_speed);
}

class WallServo {
 public:
  explicit WallServo(const WallServoDef& def) : def_(def) {}
  const WallServoDef& def() const { return def_; }
  void set_target(int axis, double stress) { def_.target_stress[axis] = stress; }

  /// Face stress from the last force evaluation [Pa], compression positive.
  static double face_stress(const WallBox& b, Face f) { return dem::face_stress(b, f); }

  /// Sets the wall velocities for the next step (call at the end of a step).
  void apply(World& w) const {
    WallBox& b = w.walls();
    const double dt = w.time_step();
    for (int fc = 0; fc < face_count; ++fc) {
      const Face f = static_cast<Face>(fc);
      const int a = axis_of(f);
      if (!def_.active[a]) continue;
      const double inward = servo_inward_speed(b, f, def_.target_stress[a], def_.relaxation, def_.max_speed,
                                               def_.contact_stiffness, dt);
      b.velocity[fc] = is_plus(f) ? -inward : inward;
    }
  }

  /// Largest relative stress error over the active axes (|σ − σ_target| / σ_target).
  double max_relative_error(const WallBox& b) const {
    double e = 0;
    for (int a = 0; a < 3; ++a)
      if (def_.active[a] && def_.target_stress[a] > 0)
        e = std::max(e, std::abs(b.normal_stress(a) - def_.target_stress[a]) / def_.target_stress[a]);
    return e;
  }

 private:
  WallServoDef def_;
};

}  // namespace grainlab::dem
