#pragma once
// The servo law of one wall (PFC/YADE style): each wall moves so as to bring the normal stress
// on it to a target. Per step the wall displacement that would remove the stress
// error, if the wall's contacts were springs of stiffness k_n each, is
//     Δx = A·(σ_target − σ_face) / (N_c·k_n),
// and the wall takes `relaxation`·Δx of it per step, capped at `max_speed`. A wall without
// contacts moves inward at `max_speed`. Compression positive. control::StressServo
// (control/stress_servo.hpp) applies it to the faces of the stress-controlled axes, with an
// optional integral part; the periodic cell's counterpart is control/cell_servo.hpp.
#include <algorithm>
#include <array>
#include <cmath>

#include "dem/world.hpp"

namespace grainlab::control {

/// Normal stress on a face from the last force evaluation [Pa], compression positive.
inline double face_stress(const dem::WallBox& b, dem::Face f) {
  const int a = dem::axis_of(f);
  const double fn = dem::is_plus(f) ? b.force[static_cast<int>(f)][a] : -b.force[static_cast<int>(f)][a];
  return fn / b.area(f);
}

/// The servo law of one face, as the header says: the inward wall speed that takes `relaxation`
/// of the displacement removing the face's stress error (its contacts as springs of stiffness
/// `kn`) per step of `dt`, capped at ±max_speed; a face without contacts moves inward at
/// max_speed while its stress is below the target. The one place the law is written.
inline double servo_inward_speed(const dem::WallBox& b, dem::Face f, double target, double relaxation, double max_speed,
                                 double kn, double dt) {
  const int fc = static_cast<int>(f);
  const double err = target - face_stress(b, f);  // > 0: move inward
  double inward;
  if (b.contacts[fc] > 0) inward = relaxation * b.area(f) * err / (b.contacts[fc] * kn * dt);
  else inward = err > 0 ? max_speed : 0.0;
  return std::clamp(inward, -max_speed, max_speed);
}

}  // namespace grainlab::control
