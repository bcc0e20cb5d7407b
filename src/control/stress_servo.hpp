#pragma once
// Boundary control: what the protocols above the engine (preparation, consolidation, shear) do
// to a specimen's boundary, written once for both kinds a World can have: the six walls of a
// WallBox (control/wall_servo.hpp's face servo) and a periodic cell (control/cell_servo.hpp's coupled
// strain-rate servo). The protocols ask for a stress per axis, a length, a hold; they never need
// to know which boundary they drive.
#include <array>
#include <string_view>

#include "core/expected.hpp"
#include "dem/world.hpp"

namespace grainlab::control {

/// The normal stress each axis carries at the last step [Pa], compression positive: the wall
/// box's face-pair mean (WallBox::normal_stress), or the cell's contact stress σ_aa. Cheap (no
/// pass over the contacts): what a servo reads every step.
Vec3 boundary_stress(const dem::World& w);
/// The specimen's length along an axis [m]: the wall box's edge or the cell's width.
double boundary_length(const dem::World& w, int axis);
/// Stops the boundary: the walls at rest, the cell's velocity gradient zero.
void hold_boundary(dem::World& w);

/// Gains of the stress servo (SPEC §7): per step the boundary takes `relaxation` of the
/// correction its stiffness estimate says would remove the stress error, capped at
/// max_wall_speed for a wall (2·max_wall_speed/length as a strain rate for a cell axis); with
/// integral_steps > 0 an integral part v_I ← v_I + v_P/integral_steps is added (0 = off).
struct ServoGains {
  double relaxation = 0.5;
  double max_wall_speed = 0.5;
  double integral_steps = 0;
};

/// One axis: under stress control (target σ_aa) or strain control. A strain-controlled axis of
/// a cell is moved at the compressive rate `rate` (L_aa = −rate); the walls of a
/// strain-controlled axis are left as the caller set them.
struct AxisControl {
  bool stress_controlled = true;
  double target = 0;  ///< [Pa]
  double rate = 0;    ///< [1/s], cell only
};

/// The stress servo of either boundary. Call apply() at the end of every step (it sets the
/// boundary's motion for the next one). Its state (the integral parts) is plain data, so a
/// test that saves it resumes bit-identically.
class StressServo {
 public:
  StressServo() = default;
  StressServo(const std::array<AxisControl, 3>& axes, const ServoGains& gains) : axes_(axes), gains_(gains) {}
  /// The same isotropic target on every axis.
  static StressServo isotropic(double target, const ServoGains& gains) {
    return StressServo({{{true, target}, {true, target}, {true, target}}}, gains);
  }

  void apply(dem::World& w);
  /// Largest |σ_aa − target|/target over the stress-controlled axes, from boundary_stress.
  double max_relative_error(const dem::World& w) const;

  std::array<AxisControl, 3>& axes() { return axes_; }
  const std::array<AxisControl, 3>& axes() const { return axes_; }
  /// Integral parts: per face for walls [m/s] (faces x−, x+, ...), per axis for a cell [1/s].
  std::array<double, 6>& integral() { return integral_; }

 private:
  std::array<AxisControl, 3> axes_{};
  ServoGains gains_{};
  std::array<double, 6> integral_{};
};

}  // namespace grainlab::control
