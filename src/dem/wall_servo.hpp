#pragma once
// A stiffness-based servo for the six walls (PFC/YADE style): each wall moves so as to bring the
// normal stress on it to a target. Per step the wall displacement that would remove the stress
// error, if the wall's contacts were springs of stiffness k_n each, is
//     Δx = A·(σ_target − σ_face) / (N_c·k_n),
// and the wall takes `relaxation`·Δx of it per step, capped at `max_speed`. A wall without
// contacts moves inward at `max_speed`. Compression positive; this is generic wall control, the
// triaxial protocols build on it.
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

class WallServo {
 public:
  explicit WallServo(const WallServoDef& def) : def_(def) {}
  const WallServoDef& def() const { return def_; }
  void set_target(int axis, double stress) { def_.target_stress[axis] = stress; }

  /// Face stress from the last force evaluation [Pa], compression positive.
  static double face_stress(const WallBox& b, Face f) {
    const int a = axis_of(f);
    const double fn = is_plus(f) ? b.force[static_cast<int>(f)][a] : -b.force[static_cast<int>(f)][a];
    return fn / b.area(f);
  }

  /// Sets the wall velocities for the next step (call at the end of a step).
  void apply(World& w) const {
    WallBox& b = w.walls();
    const double dt = w.time_step();
    for (int fc = 0; fc < face_count; ++fc) {
      const Face f = static_cast<Face>(fc);
      const int a = axis_of(f);
      if (!def_.active[a]) continue;
      const double err = def_.target_stress[a] - face_stress(b, f);  // > 0: move inward
      double inward;
      if (b.contacts[fc] > 0) {
        const double k = b.contacts[fc] * def_.contact_stiffness;
        inward = def_.relaxation * b.area(f) * err / (k * dt);
      } else {
        inward = err > 0 ? def_.max_speed : 0.0;
      }
      inward = std::clamp(inward, -def_.max_speed, def_.max_speed);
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
